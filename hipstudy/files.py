"""Output files written whole or not at all: a temporary file beside the target, renamed over it.

A report's ``index.html``, a squeak WAV and the probe's schema cache are read by people and
by other processes; an interruption or a full disk mid-write must leave the previous file
(or none), never a truncated one.
"""

from __future__ import annotations

import os
import secrets
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def written_whole(path: str | Path) -> Iterator[Path]:
    """Yield the path to write ``path``'s new content to; rename it over ``path`` on success.

    The temporary file, ``.NAME.<random>.partial`` in ``path``'s folder, is created by the
    caller's writer with the usual permissions (the umask's) and removed if the block
    fails. A ``path`` that exists as anything but a plain file (a symlink, which must keep
    pointing where it points, ``/dev/stdout``, a FIFO) is yielded itself: written in place.

    Parameters
    ----------
    path : str or pathlib.Path
        The file to write; its folder must exist.

    Yields
    ------
    pathlib.Path
        Where to write.

    Examples
    --------
    >>> with written_whole("report/index.html") as out:  # doctest: +SKIP
    ...     out.write_text(html, encoding="utf-8")
    """
    target = Path(path)
    if target.is_symlink() or (target.exists() and not target.is_file()):
        yield target
        return
    temporary = target.with_name(f".{target.name}.{secrets.token_hex(4)}.partial")
    try:
        yield temporary
        os.replace(temporary, target)
    finally:
        temporary.unlink(missing_ok=True)
