"""The resumable table of a sweep folder: ``rows.csv``, ``sweep.json`` and the lock ``writer.lock``.

:class:`_Table` locks the folder for one sweep at a time, refuses a folder that
holds another sweep, checks every line already in ``rows.csv`` (naming file and
line of one that does not fit), and appends rows as points finish, exactly
(floats round-trip); :func:`load` reads a folder's table back and
:func:`check_folder` refuses, before any work, a folder a sweep would refuse.
"""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path

import numpy as np

from ...errors import FolderInUseError, SweepFolderError
from ...io.files import check_plain_file, open_append, write_text
from ...io.locks import lock_folder
from .rows import _COLUMNS, _OUTCOME, STATUSES


class _Table:
    """``rows.csv`` of a sweep folder: locked, checked, appended row by row, read back exactly.

    Opening it takes an exclusive lock on ``writer.lock`` (released when the
    sweep ends or its process dies), refuses a folder that holds another
    sweep, and checks every line already in ``rows.csv`` against the sweep's
    points, naming the file and line of the first one that does not fit.
    """

    def __init__(self, folder: Path, columns, ids):
        self.folder = folder
        self.path = folder / "rows.csv"
        self.columns = list(columns)
        self.ids = list(ids)
        from ... import __version__

        self._lock = _lock(folder)
        try:
            check_plain_file(self.path, "read")  # never read or append through a link
            spec = folder / "sweep.json"
            wanted = {"point_ids": self.ids, "columns": self.columns, "version": __version__}
            held = _read_spec(spec) if spec.exists() else None
            if held is not None and held != wanted:
                raise SweepFolderError(
                    f"{str(folder)!r} holds another sweep ({len(held.get('point_ids', []))} "
                    f"points, cartesian_smc {held.get('version')}); give a new output folder, "
                    "or delete that one"
                )
            self._drop_cut_line()
            self._rows = self._checked_rows()
            if held is None:
                write_text(spec, json.dumps(wanted))
        except BaseException:
            self.close()
            raise

    def close(self):
        """Release the folder's lock."""
        if self._lock is not None:
            self._lock.release()
            self._lock = None

    def _drop_cut_line(self):
        """A kill during a write leaves a line without its newline: drop it."""
        if not self.path.exists():
            return
        text = self.path.read_text(encoding="utf-8")
        if text and not text.endswith("\n"):
            write_text(self.path, text[: text.rfind("\n") + 1])

    def _fault(self, line: int, problem: str) -> SweepFolderError:
        return SweepFolderError(
            f"{self.path} line {line}: {problem}. The file was edited or belongs to another "
            "sweep: delete that line (its point is run again) or give a new output folder"
        )

    def _checked_rows(self) -> list:
        """The rows already written, each checked against this sweep's points."""
        if not self.path.exists() or self.path.stat().st_size == 0:
            return []
        with open(self.path, newline="", encoding="utf-8") as fh:
            lines = list(csv.reader(fh))
        if lines[0] != self.columns:
            raise self._fault(1, f"the header is {lines[0][:6]}..., not this sweep's columns")
        rows, seen = [], set()
        for number, cells in enumerate(lines[1:], start=2):
            if len(cells) != len(self.columns):
                raise self._fault(
                    number, f"{len(cells)} fields where the header has {len(self.columns)}"
                )
            row = dict(zip(self.columns, cells, strict=True))
            try:
                typed = {c: _typed(c, v) for c, v in row.items()}
            except ValueError as exc:
                raise self._fault(number, f"a value cannot be read ({exc})") from None
            index = typed["index"]
            if not 0 <= index < len(self.ids) or typed["point_id"] != self.ids[index]:
                raise self._fault(
                    number, f"point {index} with id {typed['point_id']!r} is not in this sweep"
                )
            if index in seen:
                raise self._fault(number, f"point {index} appears a second time")
            if typed["status"] not in STATUSES:
                raise self._fault(number, f"unknown status {typed['status']!r}")
            seen.add(index)
            rows.append(typed)
        return rows

    def done(self) -> set:
        return {row["point_id"] for row in self._rows}

    def append(self, row: dict):
        new = not self.path.exists() or self.path.stat().st_size == 0
        buffer = io.StringIO()
        writer = csv.DictWriter(buffer, self.columns, lineterminator="\n")
        if new:
            writer.writeheader()
        writer.writerow({k: _cell(row.get(k, math.nan)) for k in self.columns})
        with open_append(self.path) as fh:  # never through a link
            fh.write(buffer.getvalue())  # one write per row
            fh.flush()
        self._rows.append({c: _typed(c, _cell(row.get(c, math.nan))) for c in self.columns})

    def read(self):
        return _frame(self._rows, self.columns)


def _lock(folder: Path):
    """An exclusive lock on ``folder/writer.lock`` (:func:`~cartesian_smc.io.locks.lock_folder`:
    never through a link; the lock a run of ``simulate`` takes too), or an error naming its
    holder."""
    folder.mkdir(parents=True, exist_ok=True)
    try:
        return lock_folder(folder, writer="sweep")
    except FolderInUseError as exc:
        raise SweepFolderError(str(exc)) from None


def _read_spec(path: Path) -> dict:
    """``sweep.json``, or an error naming the file."""
    try:
        spec = json.loads(path.read_text(encoding="utf-8"))
        if not isinstance(spec, dict) or not isinstance(spec.get("columns"), list):
            raise ValueError("not a sweep description")
        return spec
    except (ValueError, UnicodeDecodeError) as exc:
        raise SweepFolderError(
            f"{path} is corrupt ({exc}); delete the folder, or give a new output folder"
        ) from None


_INTEGER_COLUMNS = {"index", "seed"}
_TEXT_COLUMNS = {"point_id", "name", "controller", "status", "reason"}
_BOOLEAN_COLUMNS = {"chatters", "meets_claim"}


def _typed(column: str, value):
    """One cell of ``rows.csv`` (text) or of a row (a Python value) as its column's type."""
    if column in _TEXT_COLUMNS:
        return str(value)
    if column in _INTEGER_COLUMNS:
        return int(value)
    if column in _BOOLEAN_COLUMNS:
        if value not in (True, False, "True", "False"):
            raise ValueError(f"{column} must be True or False, got {value!r}")
        return value in (True, "True")
    return math.nan if value == "" else float(value)


def _frame(rows, columns):
    """A DataFrame of rows (dicts, or CSV text cells) with the sweep's column types."""
    import pandas as pd

    frame = pd.DataFrame(
        [[_typed(c, row.get(c, "")) for c in columns] for row in rows], columns=list(columns)
    )
    return frame.sort_values("index").reset_index(drop=True)


def load(folder):
    """The table of the sweep in ``folder`` (its ``rows.csv``), as written so far."""
    folder = Path(folder)
    spec = _read_spec(folder / "sweep.json")
    with open(folder / "rows.csv", newline="", encoding="utf-8") as fh:
        return _frame(list(csv.DictReader(fh)), spec["columns"])


def _cell(value):
    """A CSV cell: floats exactly (repr round-trips), NaN as empty."""
    if isinstance(value, (float, np.floating)):
        value = float(value)
        return "" if math.isnan(value) else repr(value)
    return value


def _columns(points) -> list:
    fields = list(dict.fromkeys(f for p in points for f in p.values))
    return [*_COLUMNS, *fields, *_OUTCOME]


def check_folder(points, out) -> set:
    """Refuse, before any work, a folder that ``sweep(points, out)`` would refuse.

    Returns
    -------
    set of str
        The ids of the points whose rows the folder already holds (a rerun skips them).

    Raises
    ------
    SweepFolderError
        The folder holds another sweep, is being written by one, or has a
        ``rows.csv`` line that does not fit (see :class:`SweepFolderError`).
    """
    points = list(points)
    table = _Table(Path(out), _columns(points), [p.point_id for p in points])
    table.close()
    return table.done()
