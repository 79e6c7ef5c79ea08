"""The results of a campaign on disk: one JSON file per finished run, one Parquet table of them.

``DIR/runs/<run_id>.json`` is written atomically (a temporary file, then ``os.replace``) as soon
as a run's row arrives, so an interrupted campaign keeps every finished run and a re-run skips
them. ``DIR/results.parquet`` is rebuilt from those files, again atomically, with one row per run
of the campaign file as it is now (files of runs the file no longer has are left out); pandas,
polars and pyarrow read it.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from humanoid_rmpc.campaign.execute import OUTCOME_COLUMNS

_TYPES = {
    "run_id": pa.string(),
    "index": pa.int64(),
    "scenario": pa.string(),
    "scheme": pa.string(),
    "plant": pa.string(),
    "status": pa.string(),
    "survived": pa.bool_(),
    "completed": pa.bool_(),
    "fell": pa.bool_(),
    "fall_time_s": pa.float64(),
    "stop_reason": pa.string(),
    "cop_min_margin_m": pa.float64(),
    "cop_inside": pa.bool_(),
    "tube_max_gauge": pa.float64(),
    "mpc_solves": pa.int64(),
    "mpc_relaxed": pa.int64(),
    "mpc_failures": pa.int64(),
    "wbc_failures": pa.int64(),
    "push_max_n": pa.float64(),
    "f_max_n": pa.float64(),
    "duration_s": pa.float64(),
    "disturbance_seeds": pa.string(),
    "plant_seed": pa.int64(),
    "message": pa.string(),
    "attempts": pa.int64(),
    "wall_s": pa.float64(),
    "version": pa.string(),
}


class RunStore:
    """The per-run files of one output directory."""

    def __init__(self, out: Path) -> None:
        self.out = Path(out)
        self.runs = self.out / "runs"
        self._made = False  # the runs folder, created with the first row

    def done(self) -> set[str]:
        """Ids of the runs with a row on disk."""
        if not self.runs.is_dir():
            return set()
        return {p.stem for p in self.runs.glob("*.json")}

    def write(self, row: dict) -> None:
        """One row, atomically: compact strict JSON to a temporary file, then ``os.replace``
        (a campaign writes hundreds of rows a second: no indentation, the C encoder)."""
        if not self._made:
            self.runs.mkdir(parents=True, exist_ok=True)
            self._made = True
        text = json.dumps(row, allow_nan=False, separators=(",", ":")) + "\n"
        path = self.runs / f"{row['run_id']}.json"
        tmp = self.runs / f".{row['run_id']}.{os.getpid()}.tmp"
        try:
            tmp.write_text(text, encoding="utf-8")
            os.replace(tmp, path)
        except BaseException:
            tmp.unlink(missing_ok=True)
            raise

    def read(self, run_id: str) -> dict:
        return json.loads((self.runs / f"{run_id}.json").read_text(encoding="utf-8"))

    def rows(self, run_ids: list[str]) -> list[dict]:
        """The rows of ``run_ids`` that are on disk, in that order."""
        done = self.done()
        return [self.read(i) for i in run_ids if i in done]


def _column(name: str, values: list[Any]) -> pa.Array:
    if name in _TYPES:
        return pa.array(values, type=_TYPES[name])
    if any(isinstance(v, list | dict) for v in values):
        return pa.array([None if v is None else json.dumps(v) for v in values], type=pa.string())
    try:
        return pa.array(values)
    except (pa.ArrowInvalid, pa.ArrowTypeError):  # mixed types: keep them readable as text
        return pa.array([None if v is None else json.dumps(v) for v in values], type=pa.string())


def table(rows: list[dict], axis_keys: list[str]) -> pa.Table:
    """The results table: run id, axis values, outcome columns, then any extra (recorded) ones."""
    names = ["run_id", "index", *axis_keys, *OUTCOME_COLUMNS]
    extra = sorted({k for r in rows for k in r} - set(names))
    names += extra
    return pa.table({n: _column(n, [r.get(n) for r in rows]) for n in names})


def write_table_atomic(path: Path, data: pa.Table) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        pq.write_table(data, tmp)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
