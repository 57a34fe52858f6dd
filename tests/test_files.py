"""Atomic writes: a failing write keeps the old file, a link at the target is replaced."""

from __future__ import annotations

import os
import stat
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from moro._io.files import write_atomically
from moro.errors import InvalidValueError


def test_writes_text_and_bytes(tmp_path):
    target = tmp_path / "a.txt"
    assert write_atomically(target, "héllo") == target
    assert target.read_text(encoding="utf-8") == "héllo"
    write_atomically(target, b"\x00\x01")
    assert target.read_bytes() == b"\x00\x01"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt"]


def test_a_link_at_the_target_is_replaced_not_written_through(tmp_path):
    victim = tmp_path / "victim.txt"
    victim.write_text("keep me")
    link = tmp_path / "out.urdf"
    link.symlink_to(victim)
    write_atomically(link, "<robot/>")
    assert not link.is_symlink() and link.read_text() == "<robot/>"
    assert victim.read_text() == "keep me"
    dangling = tmp_path / "dangling.urdf"
    dangling.symlink_to(tmp_path / "nowhere" / "x")
    write_atomically(dangling, "x")
    assert not dangling.is_symlink() and not (tmp_path / "nowhere").exists()


def test_a_missing_folder_is_refused(tmp_path):
    with pytest.raises(InvalidValueError, match="does not exist"):
        write_atomically(tmp_path / "missing" / "a.txt", "x")


@pytest.mark.skipif(sys.platform == "win32", reason="RLIMIT_FSIZE is POSIX")
def test_a_failing_write_leaves_the_old_file_intact(tmp_path):
    target = tmp_path / "old.urdf"
    old = "<robot name='old'/>\n" * 10
    target.write_text(old)
    script = textwrap.dedent(
        f"""
        import resource, signal
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))
        from moro._io.files import write_atomically
        try:
            write_atomically({str(target)!r}, "x" * 100_000)
        except OSError as error:
            print("refused", error.errno)
        """
    )
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("refused")
    assert target.read_text() == old
    assert sorted(p.name for p in tmp_path.iterdir()) == ["old.urdf"]


def test_new_files_get_the_usual_permissions(tmp_path):
    target = tmp_path / "new.txt"
    write_atomically(target, "x")
    mask = os.umask(0)
    os.umask(mask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~mask


def test_a_device_or_pipe_is_written_into_not_replaced(tmp_path):
    write_atomically("/dev/null", "discarded")
    assert Path("/dev/null").is_char_device()
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    reader = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)
    try:
        write_atomically(fifo, "through the pipe")
        assert os.read(reader, 100) == b"through the pipe"
        assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    finally:
        os.close(reader)
