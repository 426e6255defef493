"""Atomic outputs: a failed write leaves the previous file intact, says so, and leaves no
temporary file behind."""

import errno
import json
import math
import os
import shutil
import subprocess
import sys

import pytest

from seatrig import SeatrigError, files


def test_write_replaces_atomically_with_usual_permissions(tmp_path):
    target = tmp_path / "r.json"
    files.write_json(target, {"a": 1})
    files.write_json(target, {"a": 2, "nan": float("nan")})
    assert json.loads(target.read_text()) == {"a": 2, "nan": None}  # never a NaN in JSON
    mask = os.umask(0)
    os.umask(mask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~mask
    assert [p.name for p in tmp_path.iterdir()] == ["r.json"]


def test_a_failing_figure_writer_leaves_nothing(tmp_path):
    target = tmp_path / "fig.png"
    target.write_bytes(b"old")
    with pytest.raises(RuntimeError):
        with files.atomic_path(target) as tmp:
            tmp.write_bytes(b"half")
            raise RuntimeError("renderer crashed")
    assert target.read_bytes() == b"old" and len(list(tmp_path.iterdir())) == 1


def test_unwritable_folder_is_one_line(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(SeatrigError, match="cannot be written|cannot write"):
        files.ensure_writable_folder(blocker / "sub")


# --- disk full and read-only, by fault injection at the write call (runs everywhere) ----------
# The real-filesystem versions below need mount namespaces; these raise what the OS raises on
# a full disk (ENOSPC) or a read-only one (EROFS) at each call that can meet it: creating the
# temporary file, writing the data, flushing it to disk, renaming it over the target.

ENOSPC = OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
EROFS = OSError(errno.EROFS, os.strerror(errno.EROFS))


class _FullDisk:
    """A file whose write stores half the data, then fails as a full disk does."""

    def __init__(self, fh):
        self._fh = fh

    def write(self, data):
        self._fh.write(data[: len(data) // 2])
        self._fh.flush()
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    def __getattr__(self, name):
        return getattr(self._fh, name)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self._fh.close()


def _inject(monkeypatch, where):
    """Make one step of seatrig.files' atomic write fail."""
    def fail(error):
        def raiser(*args, **kwargs):
            raise error
        return raiser
    if where == "write":  # the disk fills while the data goes out
        real_open = open
        monkeypatch.setattr(files, "open", lambda *a, **k: _FullDisk(real_open(*a, **k)), raising=False)
    elif where == "fsync":
        monkeypatch.setattr(files.os, "fsync", fail(ENOSPC))
    elif where == "create":  # a read-only folder refuses the temporary file
        monkeypatch.setattr(files.tempfile, "mkstemp", fail(EROFS))
    elif where == "replace":  # ... or the rename over the target
        monkeypatch.setattr(files.os, "replace", fail(EROFS))
    return os.strerror(errno.EROFS if where in ("create", "replace") else errno.ENOSPC)


WHERE = ["write", "fsync", "create", "replace"]


def _only(folder, name):
    assert sorted(p.name for p in folder.iterdir()) == [name], "a temporary file was left behind"


@pytest.mark.parametrize("where", WHERE)
def test_a_full_or_read_only_disk_keeps_the_previous_json_whole(tmp_path, monkeypatch, where):
    target = tmp_path / "result.json"
    files.write_json(target, {"tfe": 0.9, "travel": 0.012})
    before = target.read_bytes()
    reason = _inject(monkeypatch, where)
    with pytest.raises(SeatrigError) as exc:
        files.write_json(target, {"tfe": 1.1, "travel": 0.02, "padding": list(range(1000))})
    message = str(exc.value)
    assert "\n" not in message and str(target) in message and reason in message
    if where != "create":  # the temporary existed and is gone; the target was never touched
        assert "previous file" in message and "unchanged" in message
    assert target.read_bytes() == before
    _only(tmp_path, "result.json")


@pytest.mark.parametrize("where", WHERE)
def test_a_full_or_read_only_disk_keeps_the_previous_time_histories(tmp_path, monkeypatch, where):
    from seatrig import Parameters, simulate
    from seatrig import excitation as ex
    r = simulate(Parameters.nominal(), ex.band_limited_noise(duration=2.5, fade=0.5))
    target = tmp_path / "run.csv"
    target.write_text("t,floor_x\n0,0\n")
    reason = _inject(monkeypatch, where)
    with pytest.raises(SeatrigError, match=reason):
        r.to_csv(target)
    assert target.read_text() == "t,floor_x\n0,0\n"
    _only(tmp_path, "run.csv")


@pytest.mark.parametrize("where", WHERE)
def test_the_cli_reports_a_full_or_read_only_disk_in_one_line(tmp_path, monkeypatch, capsys, where):
    from seatrig import cli
    floor = tmp_path / "floor.csv"
    floor.write_text("t,a\n" + "\n".join(f"{i / 1000:.3f},{math.sin(i / 50):.6f}" for i in range(3001)))
    out = tmp_path / "out.json"
    out.write_text('{"tfe": 0.9}\n')
    reason = _inject(monkeypatch, where)
    status = cli.main(["simulate", "--excitation", str(floor), "--json", str(out)])
    err = capsys.readouterr().err
    assert status == 2
    assert err.count("\n") == 1 and err.startswith("seatrig: error: ") and reason in err, err
    assert "Traceback" not in err
    assert out.read_text() == '{"tfe": 0.9}\n'
    assert sorted(p.name for p in tmp_path.iterdir()) == ["floor.csv", "out.json"]


def _unshare_works() -> bool:
    if not shutil.which("unshare"):
        return False
    r = subprocess.run(["unshare", "-m", "true"], capture_output=True)
    return r.returncode == 0


@pytest.mark.subprocess
@pytest.mark.skipif(not _unshare_works(), reason="a real full filesystem needs a mount namespace (unshare -m), "
                    "which this machine does not allow; the fault-injection tests above cover the same paths")
def test_a_really_full_disk_keeps_the_previous_result(tmp_path):
    """A 64 KiB tmpfs: a small result fits; overwriting it with the ~1 MB time histories
    cannot; the small one must stay whole and no temporary file may be left."""
    script = f"""
import json, sys
from seatrig import Parameters, simulate, SeatrigError
from seatrig import excitation as ex
r = simulate(Parameters.nominal(), ex.band_limited_noise(duration=4.0, fade=1.0))
from seatrig import files
files.write_text("{tmp_path}/disk/result.json", json.dumps({{"tfe": r.tfe}}))
try:
    r.to_csv("{tmp_path}/disk/result.json")
except SeatrigError as exc:
    print("ERROR", exc)
    sys.exit(2)
"""
    (tmp_path / "disk").mkdir()
    cmd = f"mount -t tmpfs -o size=64k tmpfs {tmp_path}/disk && {sys.executable} -c '{script}'; rc=$?; " \
          f"cat {tmp_path}/disk/result.json; ls -a {tmp_path}/disk; exit $rc"
    r = subprocess.run(["unshare", "-m", "sh", "-c", cmd], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2, r.stderr
    assert "No space left on device" in r.stdout and "previous file" in r.stdout
    assert '{"tfe":' in r.stdout  # the previous result.json is whole
    assert ".tmp" not in r.stdout  # no temporary file left


# --- targets that are not regular files: written through (a link) or refused ---------------

def test_a_symlink_is_written_through_to_its_target_and_stays_a_link(tmp_path):
    (tmp_path / "results").mkdir()
    (tmp_path / "links").mkdir()
    real = tmp_path / "results" / "r.json"
    real.write_text("old")
    link = tmp_path / "links" / "r.json"
    link.symlink_to(real)
    files.write_json(link, {"a": 1})
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert json.loads(real.read_text()) == {"a": 1}
    # the temporary file went beside the real target, and none is left anywhere
    assert [p.name for p in (tmp_path / "results").iterdir()] == ["r.json"]
    assert [p.name for p in (tmp_path / "links").iterdir()] == ["r.json"]


def test_a_dangling_symlink_creates_the_file_it_names(tmp_path):
    link = tmp_path / "r.json"
    link.symlink_to(tmp_path / "new.json")
    files.write_json(link, {"a": 2})
    assert link.is_symlink() and json.loads((tmp_path / "new.json").read_text()) == {"a": 2}


def test_a_fifo_is_refused_in_one_line_and_stays_a_fifo(tmp_path):
    import stat
    fifo = tmp_path / "out.json"
    os.mkfifo(fifo)
    with pytest.raises(SeatrigError) as exc:
        files.write_json(fifo, {"a": 1})  # (writing into it would hang without a reader)
    message = str(exc.value)
    assert "\n" not in message and str(fifo) in message and "FIFO" in message and "not a regular file" in message
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert [p.name for p in tmp_path.iterdir()] == ["out.json"]


@pytest.mark.parametrize("node", ["/dev/null", "/dev/stdout"])
def test_a_device_or_the_standard_output_is_refused_and_left_alone(node):
    import stat
    before = os.lstat(node)
    # the check first: a seatrig without it fails here, before its write (run as root, that
    # write would rename a regular file over the system's node)
    with pytest.raises(SeatrigError, match="not a regular file"):
        files.check_output_file(node)
    with pytest.raises(SeatrigError, match=f"cannot write {node}: .*not a regular file"):
        files.write_text(node, "x")
    after = os.lstat(node)
    assert (after.st_mode, after.st_ino) == (before.st_mode, before.st_ino)
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)


def test_a_folder_where_a_file_should_go_is_refused(tmp_path):
    with pytest.raises(SeatrigError, match="it is a folder, not a regular file"):
        files.write_json(tmp_path, {})


def test_output_checks_create_nothing(tmp_path):
    assert files.check_output_folder(tmp_path / "a" / "b") == tmp_path / "a" / "b"
    assert files.check_output_file(tmp_path / "c" / "r.json") == tmp_path / "c" / "r.json"
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(SeatrigError, match="is a file, not a folder"):
        files.check_output_folder(blocker)
    with pytest.raises(SeatrigError, match="it is a folder"):
        files.check_output_file(tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]
