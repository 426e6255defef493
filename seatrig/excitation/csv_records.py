"""CSV records: the reader of uniformly sampled columns (`read_record`) that floor records and
laboratory records share, with their units, magnitude bounds and the --columns/--units choices."""

from __future__ import annotations

import csv
import dataclasses
from pathlib import Path

import numpy as np

from ..errors import SeatrigError
from ..files import read_input_text
from .motion import MIN_DURATION_S

#: Allowed deviation of a CSV's sampling intervals from their median (relative).
UNIFORM_TOLERANCE = 0.01

#: Standard gravity (m/s^2), for accelerations given in g.
STANDARD_GRAVITY = 9.80665


@dataclasses.dataclass(frozen=True)
class Quantities:
    """What a kind of CSV record holds, for `read_record`: the quantities by their header name
    (t first), the units each may be given in with their factor to SI (the SI unit first), the
    physically possible magnitudes (SI; larger values are unit or logger faults), and the texts
    the reader's messages use.

    `record` names the kind ("floor record"); `header_hint` says what the header row holds,
    `empty_hint` and `plain_header` what a plain file's header looks like; `columns_hint` and
    `units_hint` are the --columns and --units examples. `require_all`: every quantity is needed (else t and at least one).
    `min_duration_s`: the shortest record allowed (None: any with a sampling interval).
    """

    record: str
    units: dict
    max_abs_si: dict
    header_hint: str
    empty_hint: str
    plain_header: str
    columns_hint: str
    units_hint: str
    require_all: bool = False
    min_duration_s: float | None = None

    @property
    def names(self) -> tuple:
        return tuple(self.units)

    def si_unit(self, quantity: str) -> str:
        return next(iter(self.units[quantity]))


#: A floor record: t and any of x, v, a. Physically possible magnitudes (checked after the
#: unit): the record is the vibration of a vehicle floor or a rig platform. 1000 m/s^2 (about
#: 100 g) is above any whole-body shock a seat is exposed to (whole-body accelerometers span
#: about +/-50 g); 10 m and 20 m/s are far past any rig's stroke and any floor's vibration
#: displacement and velocity (a band-limited record at 30 m/s^2 RMS reaches about 1.2 m and
#: 8 m/s). Larger values are unit or logger faults, or overflowed numbers.
FLOOR_RECORD = Quantities(
    record="floor record",
    units={
        "t": {"s": 1.0, "ms": 1e-3},
        "x": {"m": 1.0, "mm": 1e-3},
        "v": {"m/s": 1.0, "mm/s": 1e-3},
        "a": {"m/s^2": 1.0, "m/s²": 1.0, "m/s2": 1.0, "mm/s^2": 1e-3, "mm/s²": 1e-3, "mm/s2": 1e-3,
              "g": STANDARD_GRAVITY},
    },
    max_abs_si={"x": 10.0, "v": 20.0, "a": 1000.0},
    header_hint="t and any of x (m), v (m/s), a (m/s^2)",
    empty_hint="t and any of x, v, a",
    plain_header="t,x,v,a",
    columns_hint="t=NAME,a=NAME",
    units_hint="a=g",
    min_duration_s=MIN_DURATION_S,
)
#: What `seatrig assess` reads: a floor record's quantities (a: one fore-aft axis, as before)
#: and the seat surface's three translational axes ax, ay, az (m/s^2; the same units and
#: magnitude bound as a). x and v are accepted and not used, as for a floor record.
_A_UNITS = FLOOR_RECORD.units["a"]
ASSESS_RECORD = dataclasses.replace(
    FLOOR_RECORD,
    units={**FLOOR_RECORD.units, "ax": _A_UNITS, "ay": _A_UNITS, "az": _A_UNITS},
    max_abs_si={**FLOOR_RECORD.max_abs_si, "ax": 1000.0, "ay": 1000.0, "az": 1000.0},
    header_hint="t and a (m/s^2), or t and any of ax, ay, az (m/s^2)",
    empty_hint="t and a, or t and any of ax, ay, az",
    plain_header="t,a or t,ax,ay,az",
    columns_hint="t=NAME,a=NAME or t=NAME,ax=NAME,ay=NAME,az=NAME",
    units_hint="a=g or ax=g,ay=g,az=g",
)
#: A laboratory record of the suspension (seatrig.identification.records): t, the imposed
#: deflection u and the measured force F, all needed. Physically possible magnitudes: a
#: fore-aft seat suspension travels some tens of mm (docs/model.md: buffer from 8 mm) and a
#: seat test rig's actuator strokes are well under 1 m, so |u| <= 1 m; its forces are hundreds
#: of N, a few kN hard on the end-stop buffer, and seat rigs' load cells span up to some tens
#: of kN, so |F| <= 100 kN. Larger values are unit faults (mm or kN read as m or N) or
#: overflowed numbers.
LAB_RECORD = Quantities(
    record="laboratory record",
    units={"t": {"s": 1.0, "ms": 1e-3}, "u": {"m": 1.0, "mm": 1e-3}, "F": {"N": 1.0, "kN": 1e3}},
    max_abs_si={"u": 1.0, "F": 1e5},
    header_hint="t (s), u (m), F (N)",
    empty_hint="t,u,F",
    plain_header="t,u,F",
    columns_hint="t=NAME,u=NAME,F=NAME",
    units_hint="u=mm,F=kN",
    require_all=True,
)
#: Rows searched for the header below a logger's preamble (preambles are a few lines).
MAX_PREAMBLE_ROWS = 200


@dataclasses.dataclass(frozen=True, eq=False)
class CsvRecord:
    """The columns of a CSV file that were asked for, in SI units, uniformly sampled.

    `values` maps the quantities read ("x", "v", "a" of a floor record, "u", "F" of a
    laboratory record: those present) to arrays; `t_start` is the file's first
    time (s); `taken` is the one line saying what was read (columns, units, rate).
    """

    path: Path
    values: dict
    sample_rate: float
    t_start: float
    n: int
    taken: str
    notes: tuple = ()
    #: the file's times (s), as read
    t: np.ndarray | None = None
    #: the text of the file's '#' comment lines, '#' and surrounding blanks removed
    comments: tuple = ()

    @property
    def duration(self) -> float:
        return (self.n - 1) / self.sample_rate

    @property
    def t_end(self) -> float:
        return self.t_start + self.duration


def parse_column_choice(text: str | None, quantities: Quantities = FLOOR_RECORD, option: str = "--columns") -> dict:
    """`t=NAME,a=NAME` (the --columns option, or `option` in its messages) as {"t": "NAME", "a": "NAME"}."""
    return _pairs(text, option, quantities,
                  f"{quantities.columns_hint} (quantities {', '.join(quantities.names)}; names as in the header row)")


def parse_unit_choice(text: str | None, quantities: Quantities = FLOOR_RECORD, option: str = "--units") -> dict:
    """`a=g,t=ms` (the --units option, or `option` in its messages) as {"a": "g", "t": "ms"},
    each unit checked."""
    pairs = _pairs(text, option, quantities, f"{quantities.units_hint} (quantities {', '.join(quantities.names)})")
    for q, unit in pairs.items():
        _unit_factor(q, unit, option, quantities)
    return pairs


def _pairs(text, option, quantities, allowed) -> dict:
    by_lower = {q.lower(): q for q in quantities.names}  # "f=kN" means F
    out = {}
    for part in (text or "").split(","):
        if not part.strip():
            continue
        q, sep, name = part.partition("=")
        q, name = by_lower.get(q.strip().lower()), name.strip()
        if not sep or q is None or not name:
            raise SeatrigError(f"{option} {part.strip()!r} is not understood: write {allowed}")
        if q in out:
            raise SeatrigError(f"{option} names {q!r} twice")
        out[q] = name
    return out


def _unit_factor(quantity: str, unit: str, where: str, quantities: Quantities = FLOOR_RECORD) -> float:
    key = unit.strip().replace(" ", "")
    key = {"m/s**2": "m/s^2", "m/s/s": "m/s^2", "mm/s**2": "mm/s^2"}.get(key, key)
    factors = quantities.units[quantity]
    for name, factor in factors.items():
        if key == name or (name != "g" and key.lower() == name.lower()) or (name == "g" and key in ("g", "G")):
            return factor
    raise SeatrigError(f"{where}: unit {unit!r} is not allowed for {quantity}: use one of {', '.join(factors)}")


def _split_name_unit(cell: str) -> tuple[str, str | None]:
    """'Acc X [g]' -> ('Acc X', 'g'); 'a (m/s^2)' -> ('a', 'm/s^2'); 'a' -> ('a', None)."""
    cell = cell.strip()
    for lo, hi in (("[", "]"), ("(", ")")):
        if cell.endswith(hi) and lo in cell:
            i = cell.rindex(lo)
            return cell[:i].strip(), cell[i + 1:-1].strip()
    return cell, None


def _is_number(text: str, decimal_comma: bool) -> bool:
    try:
        float(text.strip().replace(",", ".") if decimal_comma else text)
        return True
    except ValueError:
        return False


def _find_header(lines: list[str]):
    """(index of the header row, delimiter, decimal comma?): the first row followed by a row
    of numbers with as many fields; rows above it are a logger's preamble. (Failing that, the
    first followed by a row of numbers with more fields: decimal commas in a ','-separated
    file, which `read_record` then refuses naming the row.)"""
    candidates = lines[:min(len(lines) - 1, MAX_PREAMBLE_ROWS + 1)]
    for same_count in (True, False):
        for i, line in enumerate(candidates):
            delimiter = max((",", ";", "\t"), key=line.count)
            if line.count(delimiter) == 0:
                continue
            head = _fields(next(csv.reader([line], delimiter=delimiter)))
            data = _fields(next(csv.reader([lines[i + 1]], delimiter=delimiter)))
            # a ';' file with commas in its first data rows writes decimal commas (0 may have none)
            decimal_comma = delimiter == ";" and any("," in ln for ln in lines[i + 1:i + 51])
            fits = len(data) == len(head) if same_count else len(data) > len(head)
            if (fits and all(_is_number(d, decimal_comma) for d in data if d.strip())
                    and not all(_is_number(h, decimal_comma) for h in head if h.strip())):
                return i, delimiter, _decimal_comma(delimiter, lines[i + 1:])
    # no preamble recognised: the first row is the header (the errors below name what is wrong)
    delimiter = max((",", ";", "\t"), key=lambda d: lines[0].count(d))
    return 0, delimiter, _decimal_comma(delimiter, lines[1:])


def _fields(row: list[str]) -> list[str]:
    """`row` without its trailing empty fields (a logger ending each line with the separator)."""
    end = len(row)
    while end and not row[end - 1].strip():
        end -= 1
    return row[:end]


def _decimal_comma(delimiter: str, data_lines: list[str]) -> bool:
    """Whether a file writes decimal commas: it is ';'-separated and has a comma in a data row
    (anywhere: its first rows may be whole numbers, 0 has no comma)."""
    return delimiter == ";" and any("," in ln for ln in data_lines)


def check_finite(where: str, arrays: dict) -> None:
    """SeatrigError naming `where` and the data row of the first NaN or infinite value."""
    for q, arr in arrays.items():
        bad = np.flatnonzero(~np.isfinite(arr))
        if bad.size:
            raise SeatrigError(f"{where}, data row {bad[0] + 1}: {q} is {arr[bad[0]]} (NaN or infinite values are not allowed)")


def check_magnitudes(where: str, arrays: dict, quantities: Quantities) -> None:
    """SeatrigError naming `where`, the data row and the bound of the first value (SI) beyond
    the table's physically possible magnitudes."""
    for q, arr in arrays.items():
        if q in quantities.max_abs_si:
            bound = quantities.max_abs_si[q]
            big = np.flatnonzero(np.abs(arr) > bound)
            if big.size:
                unit = quantities.si_unit(q)
                raise SeatrigError(f"{where}, data row {big[0] + 1}: {q} = {arr[big[0]]:.6g} {unit} is not physically "
                                   f"possible for a {quantities.record}: |{q}| <= {bound:g} {unit} is allowed (check the units)")


def check_uniform_time(where: str, t: np.ndarray) -> float:
    """The typical sampling interval (s) of times `t` (at least 2), after checking that they
    increase, each interval within UNIFORM_TOLERANCE of the median (SeatrigError naming `where`
    and the data row otherwise)."""
    if t.size < 2:
        raise SeatrigError(f"{where} has {t.size} data row{'s' if t.size != 1 else ''}: "
                           "at least 2 are needed for a sampling interval")
    dt = np.diff(t)
    if np.any(dt <= 0):
        i = int(np.flatnonzero(dt <= 0)[0])
        raise SeatrigError(f"{where}: time is not increasing at data row {i + 2} "
                           f"(t = {t[i]:g} then {t[i + 1]:g}); times must increase uniformly")
    step = float(np.median(dt))
    worst = int(np.argmax(np.abs(dt - step)))
    if abs(dt[worst] - step) > UNIFORM_TOLERANCE * step:
        raise SeatrigError(f"{where}: sampling is not uniform (interval {dt[worst]:g} s at data row "
                           f"{worst + 2}, typical {step:g} s); resample the record to a constant rate first")
    return step


def read_record(path: str | Path, columns: dict | None = None, units: dict | None = None,
                wanted: tuple = ("x", "v", "a"), what: str = "excitation file",
                quantities: Quantities = FLOOR_RECORD) -> CsvRecord:
    """Read t and any of `wanted` from a CSV file, in SI units (see `load_csv` for the formats).

    `quantities` is what the kind of record holds (FLOOR_RECORD: t, x, v, a; LAB_RECORD: t, u,
    F): names, units, magnitude bounds. `columns` picks columns by header name ({"t": "Time",
    "a": "Acc X"}; a name may carry its unit as in the header, "Acc X [g]"); otherwise the
    columns named as the quantities (with or without a unit, in any case) are used. Units come
    from `units` ({"a": "g"}), else from the header ("[g]", "(m/s^2)"), else SI. Lines starting
    with '#' are comments (kept in the result's `comments`, '#' removed); rows of a preamble
    above the header are skipped; with a semicolon separator, decimal commas are read as such.
    Magnitudes beyond the table's bounds are refused (the row and the bound are named): they
    are unit or logger faults.
    """
    path = Path(path)
    columns, units = dict(columns or {}), dict(units or {})
    text = read_input_text(path, what, f": save it as a plain CSV with a header row {quantities.plain_header}")
    comments = tuple(ln.lstrip()[1:].strip() for ln in text.splitlines() if ln.lstrip().startswith("#"))
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise SeatrigError(f"{what} {path} is empty: expected a header row with {quantities.empty_hint}")
    skipped, delimiter, decimal_comma = _find_header(lines)
    cells = [h.strip() for h in next(csv.reader([lines[skipped]], delimiter=delimiter))]
    split = [_split_name_unit(h) for h in cells]
    names = [n.lower() for n, _ in split]

    def find(q):
        if q in columns:
            want = columns[q].strip()
            for j, cell in enumerate(cells):
                if cell == want or split[j][0] == want:
                    return j
            lowered = [j for j, cell in enumerate(cells) if cell.lower() == want.lower() or names[j] == want.lower()]
            if lowered:
                return lowered[0]
            raise SeatrigError(f"{what} {path} has no column {want!r} (asked for by --columns {q}={want}): "
                               f"its header row is {cells[:8]}")
        hits = [j for j, n in enumerate(names) if n == q.lower()]
        if len(hits) > 1:
            raise SeatrigError(f"{what} {path} has the column {q!r} more than once")
        return hits[0] if hits else None

    cols = {q: j for q in ("t",) + tuple(wanted) if (j := find(q)) is not None}
    missing = [q for q in ("t",) + tuple(wanted) if q not in cols] if quantities.require_all else []
    if "t" not in cols or missing:
        q = "t" if "t" not in cols else missing[0]
        raise SeatrigError(f"{what} {path} has no {q!r} column in its header {[c.lower() for c in cells[:6]]}: "
                           f"expected a header row with {quantities.header_hint}, "
                           f"or name the columns with --columns {quantities.columns_hint}")
    given = [q for q in wanted if q in cols]
    if not given:
        allowed = ", ".join(f"{q} ({quantities.si_unit(q)})" for q in wanted)
        raise SeatrigError(f"{what} {path} has a 't' column but none of {allowed}"
                           + (" (or name it with --columns a=NAME)" if "a" in wanted else ""))
    factor, unit_text = {}, {}
    for q, j in cols.items():
        unit, origin = units.get(q), "--units"
        if unit is None:
            unit, origin = split[j][1], "header"
        if unit is None:
            unit, origin = quantities.si_unit(q), "SI default"
        factor[q] = _unit_factor(q, unit, f"{what} {path}, column {cells[j]!r}", quantities)
        unit_text[q] = f"{unit} ({origin})" if origin != "SI default" else unit
    values = {q: [] for q in cols}
    for rowno, row in enumerate(csv.reader(lines[skipped + 1:], delimiter=delimiter), start=1):
        if len(_fields(row)) > len(_fields(cells)):
            # dropping the extra fields would read 0,123 as 0: a silently wrong record
            text = delimiter.join(row)
            text = text if len(text) <= 40 else text[:37] + "..."
            decimal_commas = delimiter == "," and not any("." in field for field in row)
            why = (f"decimal commas with ',' as the separator? {text!r} is read as {len(_fields(row))} fields: "
                   "write decimal points, or separate the fields with ';'" if decimal_commas else
                   "each row needs one field per header column")
            raise SeatrigError(f"{what} {path}, data row {rowno}: {len(_fields(row))} fields, but the header row has "
                               f"{len(_fields(cells))} ({why})")
        for q, j in cols.items():
            try:
                cell = row[j]
            except IndexError:
                raise SeatrigError(f"{what} {path}, data row {rowno}: missing value for {q!r}") from None
            try:
                values[q].append(float(cell.strip().replace(",", ".") if decimal_comma else cell))
            except ValueError:
                hint = " (a decimal comma needs ';' as the separator)" \
                    if "," in cell and not decimal_comma and delimiter != ";" else ""
                raise SeatrigError(f"{what} {path}, data row {rowno}: {q} = {cell!r} is not a number{hint}") from None
    arrays = {q: np.asarray(v, dtype=float) * factor[q] for q, v in values.items()}
    for q, arr in arrays.items():
        check_finite(f"{what} {path}", {q: arr})
        check_magnitudes(f"{what} {path}", {q: arr}, quantities)
    t = arrays["t"]
    if quantities.min_duration_s is not None and t.size < 3:
        raise SeatrigError(f"{what} {path} has {t.size} data rows: at least {quantities.min_duration_s:g} s of samples are needed")
    check_uniform_time(f"{what} {path}", t)
    # the mean interval, not the median: clock jitter averages out of it, so a jittered
    # 200 Hz log reads as 200 Hz (and can be resampled), not as 200.001 Hz
    rate = (t.size - 1) / (t[-1] - t[0])
    if abs(rate - round(rate)) < 1e-4 * rate:
        rate = float(round(rate))
    duration = t[-1] - t[0]
    if quantities.min_duration_s is not None and duration < quantities.min_duration_s:
        raise SeatrigError(f"{what} {path} is {duration:.3g} s long: at least {quantities.min_duration_s:g} s is needed")
    notes = []
    ignored = [c for j, c in enumerate(cells) if j not in cols.values()]
    if ignored:
        lowered = {q.lower() for q in quantities.names}
        notes.append(f"ignored columns: {', '.join(c.lower() if c.lower() in lowered else c for c in ignored)}")
    style = []
    if skipped:
        style.append(f"{skipped} preamble row{'s' if skipped > 1 else ''} skipped")
    if delimiter != ",":
        style.append({";": "';'", "\t": "tab"}[delimiter] + "-separated" + (", decimal commas" if decimal_comma else ""))
    taken = (f"read {path.name}: " + ", ".join(f"{q} = {cells[j]!r} in {unit_text[q]}" for q, j in cols.items())
             + f"; {t.size} rows at {rate:g} Hz, {duration:g} s" + (f" ({'; '.join(style)})" if style else ""))
    return CsvRecord(path=path, values={q: arrays[q] for q in given}, sample_rate=rate, t_start=float(t[0]),
                     n=int(t.size), taken=taken, notes=tuple(notes), t=t, comments=comments)


