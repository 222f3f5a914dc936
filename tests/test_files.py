"""``written_whole``: a file is replaced whole or left as it was, with the usual permissions;
a symlink keeps pointing where it points."""

from __future__ import annotations

import os
import stat

import pytest

from hipstudy.files import written_whole


def test_an_interrupted_write_leaves_the_old_file_and_no_partial(tmp_path):
    path = tmp_path / "index.html"
    path.write_text("old")
    with pytest.raises(KeyboardInterrupt), written_whole(path) as partial:
        partial.write_text("half of the new")
        raise KeyboardInterrupt
    assert path.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["index.html"]


def test_the_new_file_has_the_permissions_of_a_plain_write(tmp_path):
    # Not mkstemp's 0600: a report folder served by a web server must stay readable.
    plain = tmp_path / "plain.txt"
    plain.write_text("x")
    with written_whole(tmp_path / "whole.txt") as partial:
        partial.write_text("x")
    assert stat.S_IMODE((tmp_path / "whole.txt").stat().st_mode) == \
        stat.S_IMODE(plain.stat().st_mode)


def test_a_symlink_is_written_through_not_replaced(tmp_path):
    target = tmp_path / "real.wav"
    target.write_text("old")
    link = tmp_path / "link.wav"
    link.symlink_to(target)
    with written_whole(link) as out:
        out.write_text("new")
    assert link.is_symlink() and os.readlink(link) == str(target)
    assert target.read_text() == "new"
