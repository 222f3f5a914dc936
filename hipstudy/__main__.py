"""The ``hipstudy`` command (console script and ``python -m hipstudy``).

A tiny first module: a Ctrl-C while the command is still importing (numpy alone takes
~0.1 s) or parsing its arguments ends in the one line every other Ctrl-C gets, not in
Python's traceback of an import.
"""

import sys

EXIT_INTERRUPTED = 130
INTERRUPTED_EARLY = "hipstudy: interrupted; nothing was done."


def main() -> int:
    """Entry point of the ``hipstudy`` console script; returns the exit code."""
    try:
        from hipstudy.cli import main as cli_main

        return cli_main()
    except KeyboardInterrupt:  # before cli.main's own handling (imports, argument parsing)
        print(INTERRUPTED_EARLY, file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
