"""``python -m hipstudy``: the ``hipstudy`` command."""

import sys

from hipstudy.cli import main

if __name__ == "__main__":
    sys.exit(main())
