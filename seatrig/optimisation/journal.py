"""The evaluation journal: every finished evaluation of a run, appended and fsynced as it
completes, so an interrupted generation loses nothing (a resume reuses those results for the
samples the search proposes again instead of simulating them twice); a torn last line (a
kill in the middle of a write) or a damaged one is recognised by its checksum and ignored.
"""

from __future__ import annotations

import concurrent.futures
import hashlib
import json
import os
import sys
import threading
from pathlib import Path

from .. import files
from ..errors import SeatrigError
from .interrupts import interrupts_deferred

JOURNAL_SCHEMA = "seatrig-evaluation-journal/1"
JOURNAL_NAME = "journal.jsonl"
#: The command that makes a journal of each run kind (the settings' "kind"), for the refusals.
RUN_COMMANDS = {"optimize": "optimize", "pareto": "pareto", "body": "identify --fit"}


def note(message: str) -> None:
    """A one-line remark for the user (on stderr): what a resume found and did about it."""
    print(f"seatrig: note: {message}", file=sys.stderr, flush=True)


def json_round(value):
    return json.loads(json.dumps(files._clean(value)))


def digest(value) -> str:
    return hashlib.sha256(json.dumps(value, sort_keys=True, separators=(",", ":"), default=_plain).encode("utf-8")).hexdigest()


def _plain(value):
    """numpy scalars and arrays as plain Python numbers for the journal."""
    if hasattr(value, "tolist"):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} cannot be journaled")


def _shown(value, limit: int = 80) -> str:
    """A setting's value for a one-line message (long ones cut)."""
    text = repr(value)
    return text if len(text) <= limit else text[:limit - 3] + "..."


def journal_key(kind: str, point: int | None, values) -> str:
    """The journal's key of one evaluation: what it is (`kind`: "candidate" with pycma's
    exact unit-space sample x, or "nominal", "corner", "final" with the design in SI units)
    and the Pareto point it belongs to. Floats keep every bit through JSON."""
    return json.dumps({"kind": kind, "point": point, "values": [float(v) for v in values]}, separators=(",", ":"))


def resumable(folder) -> bool:
    """Whether `folder` holds a run (an optimisation, a Pareto study, a body fit) that
    `resume=True` can continue: its journal."""
    return (Path(folder) / JOURNAL_NAME).is_file()


def run_folder(out_dir, resume: bool, what: str = "run"):
    """(the run's folder, what a fresh run creates there) for `out_dir` (None: (None, None),
    nothing is written): a resume needs the folder of the interrupted `what` ("run", "study")
    with its journal, checked before anything is made."""
    from ..files import NewOutputs, ensure_writable_folder
    if out_dir is None:
        if resume:
            raise SeatrigError(f"--resume needs the output folder of the interrupted {what} (--out DIR)")
        return None, None
    if resume and not (Path(out_dir) / JOURNAL_NAME).is_file():
        why = "the folder does not exist" if not Path(out_dir).is_dir() else f"it holds no {JOURNAL_NAME}"
        raise SeatrigError(f"--resume: nothing to resume in {out_dir}: {why} (start without --resume)")
    new_outputs = None if resume else NewOutputs(out_dir)
    return ensure_writable_folder(out_dir), new_outputs


class Journal:
    """Every finished evaluation of a run, one self-checking JSON line each, in `path`.

    The first line names the schema, the run's settings and their SHA-256; each following
    line is {"key", "record", "sha256"} where sha256 covers key and record, so a line torn
    by a kill or damaged on disk is recognised and ignored (its evaluation is simply done
    again). Lines are appended with one write and fsynced as each evaluation completes
    (`record`, safe to call from an executor's callback thread); `get(key)` gives a
    journaled record back, exactly as the evaluation returned it (JSON keeps every bit of a
    float). The header also names the run's kind (settings["kind"]: "optimize", "pareto",
    "body"), so a resume can say whose journal it found. A journal made with other settings
    (another command, or the same with other options) is refused on a resume, never replaced:
    it is another run's work.
    """

    def __init__(self, path: Path, settings: dict):
        self.path = Path(path)
        self.settings = json_round(settings)
        self.settings_sha256 = digest(self.settings)
        self.kind = settings.get("kind") if isinstance(settings, dict) else None
        self.entries: dict[str, dict] = {}
        self.failure: str | None = None
        self._lock = threading.Lock()

    def _header(self) -> bytes:
        head = {"schema": JOURNAL_SCHEMA, "settings_sha256": self.settings_sha256}
        if self.kind is not None:
            head["kind"] = self.kind
        head["settings"] = self.settings  # so that a refused resume can name what differs
        return (json.dumps({**head, "sha256": digest(head)}, separators=(",", ":")) + "\n").encode("utf-8")

    def _refuse_other_run(self, head: dict) -> None:
        """SeatrigError (the file untouched) when the journal's header is another run's."""
        if head.get("settings_sha256") == self.settings_sha256 or self._is_from_before_models(head.get("settings")):
            return
        theirs = head.get("kind")
        if theirs is not None and self.kind is not None and theirs != self.kind:
            command = lambda kind: f"seatrig {RUN_COMMANDS.get(kind, kind)}"  # noqa: E731
            whose = (f"is the journal of a '{command(theirs)}' run, not of this '{command(self.kind)}' one: "
                     f"resume it with '{command(theirs)}'")
        else:
            whose = "was made with other settings"
            theirs = head.get("settings")
            if isinstance(theirs, dict) and isinstance(self.settings, dict):
                different = [k for k in self.settings if theirs.get(k) != self.settings[k]]
                if different:
                    k = different[0]
                    whose += f" ({k} = {_shown(theirs.get(k))}, now {_shown(self.settings[k])})"
            whose += ": resume it with the options that made it"
        raise SeatrigError(f"--resume: {self.path} {whose}, or start this run in another --out "
                           "(nothing in the folder was changed)")

    def _is_from_before_models(self, theirs) -> bool:
        """A journal from before the seat model was a choice (its settings have no "model"):
        the horizontal seat's, and these settings' if they are the same but for the model."""
        ours = self.settings
        if not (isinstance(theirs, dict) and isinstance(ours, dict)) or "model" in theirs:
            return False
        model = ours.get("model")
        return (isinstance(model, dict) and model.get("name") == "horizontal"
                and theirs == {k: v for k, v in ours.items() if k != "model"})

    @classmethod
    def opened(cls, path: Path, settings: dict, resume: bool) -> "Journal":
        """The journal of a run: the interrupted run's, loaded (`resume`), else a new one."""
        journal = cls(path, settings)
        return journal.load() if resume else journal.start()

    def start(self) -> "Journal":
        """A new, empty journal (replacing any old one), written atomically."""
        self.entries = {}
        files.write_bytes(self.path, self._header())
        return self

    def load(self) -> "Journal":
        """The journaled evaluations of an interrupted run: a torn last line is cut off, damaged
        lines are skipped, each with a note; a missing journal, or one without a valid header,
        starts a new one. A journal of another run (other settings) or one that cannot be read
        is refused (SeatrigError), and the file is left as it is."""
        self.entries = {}
        try:
            data = self.path.read_bytes()
        except FileNotFoundError:
            return self.start()
        except OSError as exc:
            raise SeatrigError(f"--resume: the journal {self.path} cannot be read ({exc.strerror or exc}); "
                               "nothing in the folder was changed") from None
        lines = data.split(b"\n")
        torn = lines.pop()  # after the last newline: empty unless a write was cut off
        try:
            head = json.loads(lines[0]) if lines else None
            ok = isinstance(head, dict) and head.get("sha256") == digest({k: v for k, v in head.items() if k != "sha256"}) \
                and head.get("schema") == JOURNAL_SCHEMA
        except ValueError:
            ok = False
        if not ok:
            note(f"{self.path} has no valid header; its evaluations are not used (starting a new journal)")
            return self.start()
        self._refuse_other_run(head)  # before anything is repaired: another run's file stays as it is
        if torn:
            try:
                os.truncate(self.path, len(data) - len(torn))
            except OSError as exc:
                raise SeatrigError(f"cannot repair the journal {self.path}: {exc.strerror or exc}") from None
            note(f"{self.path.name}: ignored a torn last line ({len(torn)} bytes, an evaluation cut off by a kill); "
                  "it is simulated again")
        damaged = 0
        for line in lines[1:]:
            try:
                entry = json.loads(line)
                key, record = entry["key"], entry["record"]
                if not isinstance(key, str) or not isinstance(record, dict) \
                        or entry["sha256"] != digest({"key": key, "record": record}):
                    raise ValueError("checksum mismatch")
            except (ValueError, KeyError, TypeError):
                damaged += 1
                continue
            self.entries.setdefault(key, record)
        if damaged:
            note(f"{self.path.name}: ignored {damaged} damaged line{'s' if damaged > 1 else ''} (checksum mismatch); "
                  "those evaluations are simulated again")
        return self

    def get(self, key: str) -> dict | None:
        """A copy of the journaled record of `key`, or None."""
        with self._lock:
            record = self.entries.get(key)
        return None if record is None else json.loads(json.dumps(record))

    def record(self, key: str, record: dict) -> None:
        """Append one finished evaluation (once per key) and fsync it. An I/O error is kept in
        `failure` (the run stops with it at the end of the batch) rather than raised here,
        where it may be an executor's thread."""
        try:
            body = {"key": key, "record": json.loads(json.dumps(record, default=_plain))}
            line = (json.dumps({**body, "sha256": digest(body)}, separators=(",", ":")) + "\n").encode("utf-8")
        except (TypeError, ValueError) as exc:
            self.failure = self.failure or f"an evaluation record cannot be journaled ({exc})"
            return
        with interrupts_deferred(), self._lock:
            if key in self.entries:
                return
            try:
                fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o666)
                try:
                    if os.fstat(fd).st_size == 0:  # the file was removed under us: a header first
                        line = self._header() + line
                    view = memoryview(line)
                    while view:
                        view = view[os.write(fd, view):]
                    os.fsync(fd)
                finally:
                    os.close(fd)
            except OSError as exc:
                self.failure = self.failure or f"cannot write the journal {self.path}: {exc.strerror or exc}"
                return
            self.entries[key] = body["record"]

    def record_future(self, key: str, future: concurrent.futures.Future) -> None:
        """`record` the result of a finished future (cancelled or failed ones are not journaled:
        a worker that died is no result, and a design that raised is simply tried again)."""
        if not future.done() or future.cancelled() or future.exception() is not None:
            return
        self.record(key, future.result())

    def check(self) -> None:
        if self.failure:
            raise SeatrigError(f"{self.failure}; the run can be continued with --resume once that is fixed")
