"""Atomic file output: every file seatrig writes goes to a temporary name in the same
folder and is renamed over the target only when complete, so a crash, a full disk or a
permission error never leaves a half-written result (the previous file stays intact).

Only regular files are written: a symbolic link is written through, to its target (the
temporary file beside the real target, so the link stays a link); a FIFO, a device, a
socket or a folder where a file should go is refused (renaming over it would replace the
node, and a FIFO's reader would hang). `check_output_file` and `check_output_folder` say
before a run whether its outputs can be written, without creating anything.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import stat
import tempfile
from pathlib import Path
from typing import Any, Iterator

from .errors import SeatrigError


@contextlib.contextmanager
def atomic_path(target: str | os.PathLike, suffix: str | None = None) -> Iterator[Path]:
    """Yield a temporary path beside `target`; rename it onto `target` if the block succeeds.

    A symbolic link is written through (the temporary file goes beside the file it names);
    anything else that is not a regular file is refused (`regular_target`). `suffix`
    (default: the target's) keeps writers that infer the format from the name (matplotlib,
    imageio) working on the temporary file.
    """
    given = Path(target)
    target = regular_target(given)
    folder = target.parent if str(target.parent) else Path(".")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.tmp-",
                                        suffix=suffix if suffix is not None else given.suffix, dir=folder)
        os.close(fd)
    except OSError as exc:
        raise SeatrigError(f"cannot write {given}: {exc.strerror or exc}") from None
    tmp = Path(tmp_name)
    try:
        yield tmp
        if tmp.is_file():  # mkstemp creates 0600; give the file the usual umask permissions
            os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, target)
    except OSError as exc:
        raise SeatrigError(f"cannot write {given}: {exc.strerror or exc} (the previous file, if any, is unchanged)") from None
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()


#: What a path that is not a regular file is, by its stat mode, for the refusals.
_NODE_KINDS = ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
               (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
               (stat.S_ISSOCK, "a socket"))


def _node_kind(mode: int) -> str:
    return next((kind for test, kind in _NODE_KINDS if test(mode)), "not a regular file")


def _descriptor_link(target: Path) -> Path | None:
    """The first link of `target`'s chain of symbolic links that names an open file
    descriptor (/dev/stdout -> /proc/self/fd/1), or None."""
    hop = Path(os.path.abspath(target))
    for _ in range(40):  # (a longer chain is a loop: the OS refuses it below)
        if hop.parts[:2] == ("/", "proc") or hop.parts[:3] == ("/", "dev", "fd") \
                or hop.as_posix() in ("/dev/stdin", "/dev/stdout", "/dev/stderr"):
            return hop
        if not hop.is_symlink():
            return None
        hop = Path(os.path.normpath(hop.parent / os.readlink(hop)))
    return None


def regular_target(target: str | os.PathLike) -> Path:
    """The file a write to `target` really replaces: `target` itself, or the end of its chain
    of symbolic links (a dangling link: the file it names, created). SeatrigError naming the
    path when that is something other than a regular file (a folder, FIFO, device, socket)
    or reaches one through a process's file descriptor (/dev/stdout: replacing what it names
    would replace the file or pipe the output is redirected to)."""
    target = Path(target)
    descriptor = _descriptor_link(target)
    if descriptor is not None:
        via = f" (through {descriptor})" if descriptor != Path(os.path.abspath(target)) else ""
        raise SeatrigError(f"cannot write {target}: it is an open file descriptor{via}, not a regular file "
                           "(seatrig writes only regular files; give a file name)")
    try:
        mode = os.stat(target).st_mode  # follows links
    except (FileNotFoundError, NotADirectoryError):  # a new path (its folder is checked where it is made)
        mode = None
    except OSError as exc:
        raise SeatrigError(f"cannot write {target}: {exc.strerror or exc}") from None
    if mode is not None and not stat.S_ISREG(mode):
        raise SeatrigError(f"cannot write {target}: it is {_node_kind(mode)}, not a regular file "
                           "(seatrig writes only regular files; give a file name)")
    return Path(os.path.realpath(target)) if target.is_symlink() else target


def check_output_file(target: str | os.PathLike) -> Path:
    """Check, before a run, that `target` can be written (a regular file or a new path in a
    folder that exists or can be made); nothing is created. SeatrigError otherwise."""
    real = regular_target(target)
    folder = real.parent if str(real.parent) else Path(".")
    _check_creatable_folder(folder, f"cannot write {target}: its folder {folder} cannot be written")
    return Path(target)


def check_output_folder(folder: str | os.PathLike) -> Path:
    """Check, before a run, that files can be written in `folder` (an existing writable
    folder, or one that can be made); nothing is created. SeatrigError otherwise."""
    _check_creatable_folder(Path(folder), f"output folder {folder} cannot be written")
    return Path(folder)


def _check_creatable_folder(folder: Path, refusal: str) -> None:
    """`folder`, or the nearest of its ancestors that exists, is a folder this process may
    write into (the run makes the rest when it writes)."""
    probe = folder
    while True:
        try:
            mode = os.stat(probe).st_mode
            break
        except (FileNotFoundError, NotADirectoryError):  # (a file above it is named below)
            if probe.parent == probe:
                raise SeatrigError(f"{refusal}: no part of its path exists") from None
            probe = probe.parent
        except OSError as exc:
            raise SeatrigError(f"{refusal}: {exc.strerror or exc}") from None
    if not stat.S_ISDIR(mode):
        kind = "a file" if stat.S_ISREG(mode) else _node_kind(mode)
        raise SeatrigError(f"{refusal}: {probe} is {kind}, not a folder")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise SeatrigError(f"{refusal}: {probe} is not writable (permission denied)")


def read_input_text(path: str | os.PathLike, what: str, hint: str = "") -> str:
    """The text of a file the user gave (UTF-8, a byte-order mark allowed), or a one-line
    SeatrigError naming `what` it is ("parameters file") and why it cannot be read; `hint`
    ends the message of a file that is not UTF-8 text (what to save it as)."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise SeatrigError(f"{what} {path} does not exist") from None
    except OSError as exc:
        raise SeatrigError(f"{what} {path} cannot be read: {exc.strerror or exc}") from None
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise SeatrigError(f"{what} {path} is not UTF-8 text (byte {exc.start}){hint}") from None


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_bytes(target: str | os.PathLike, data: bytes) -> None:
    with atomic_path(target) as tmp:
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())


def write_text(target: str | os.PathLike, text: str) -> None:
    write_bytes(target, text.encode("utf-8"))


def _clean(value: Any) -> Any:
    """JSON cannot hold NaN/inf; seatrig never writes them as numbers (None instead)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    if hasattr(value, "tolist"):
        return _clean(value.tolist())
    return value


def write_json(target: str | os.PathLike, data: Any) -> None:
    write_text(target, json.dumps(_clean(data), indent=2, allow_nan=False) + "\n")


class NewOutputs:
    """What a run is about to create in `folder` (the folder itself, if it does not exist yet),
    so that a run refused before it produced anything can take it back (`discard`): a refused
    run leaves no new folder and no new file. Files that were there before are never touched."""

    def __init__(self, folder: str | os.PathLike):
        self.folder = Path(folder)
        self.existed = self.folder.is_dir()
        self.before = set(self._entries()) if self.existed else set()

    #: How deep a run writes (DIR/points/01/journal.jsonl); deeper entries are never looked at,
    #: so a run given a big existing folder (--out .) does not walk all of it.
    DEPTH = 3

    def _entries(self) -> list[Path]:
        found = []
        for root, dirs, names in os.walk(self.folder):
            depth = len(Path(root).relative_to(self.folder).parts) + 1
            found += [Path(root) / name for name in dirs + names]
            if depth >= self.DEPTH:
                dirs.clear()
        return found

    def discard(self) -> None:
        """Remove what was created since: new files, then the new folders (deepest first), then
        the folder itself if this run made it and it is empty."""
        if not self.folder.is_dir():
            return
        new = [path for path in self._entries() if path not in self.before]
        for path in new:
            if path.is_symlink() or not path.is_dir():
                with contextlib.suppress(OSError):
                    path.unlink()
        for path in sorted((p for p in new if p.is_dir() and not p.is_symlink()), key=lambda p: len(p.parts),
                           reverse=True):
            with contextlib.suppress(OSError):
                path.rmdir()
        if not self.existed:
            with contextlib.suppress(OSError):
                self.folder.rmdir()


def ensure_writable_folder(folder: str | os.PathLike) -> Path:
    """Create `folder` if needed and check that files can be created in it."""
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".write-test-"):
            pass
    except OSError as exc:
        raise SeatrigError(f"output folder {folder} cannot be written: {exc.strerror or exc}") from None
    return folder
