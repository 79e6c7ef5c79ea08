"""Small helpers every part of the recording uses: the ``sim_time`` column, ground geometry,
and time series sent as columns (one ``send_columns`` per entity, never one call per tick)."""

from __future__ import annotations

import numpy as np
import rerun as rr

from humanoid_rmpc.theory.sets import Polytope

TIMELINE = "sim_time"


def durations(seconds: np.ndarray) -> rr.TimeColumn:
    """The ``sim_time`` column of times [s], rounded to the nanosecond (not truncated)."""
    ns = np.round(np.asarray(seconds, dtype=float) * 1e9).astype(np.int64)
    return rr.TimeColumn(TIMELINE, duration=ns.astype("timedelta64[ns]"))


def ground(xy: np.ndarray, z: float = 0.0) -> np.ndarray:
    """(n, 2) horizontal positions [m] lifted to (n, 3) at height z [m]."""
    xy = np.asarray(xy, dtype=float)
    return np.column_stack([xy, np.full(len(xy), z)])


def ring(polygon: Polytope, z: float = 0.0) -> np.ndarray:
    """The closed outline (m + 1, 3) of a 2-D polygon at height z [m]."""
    v = polygon.vertices()
    return ground(np.vstack([v, v[:1]]), z)


def send_points(rec: rr.RecordingStream, path: str, times: np.ndarray, xyz: np.ndarray) -> None:
    """One point per time; rows with a non-finite coordinate (no measurement) are left empty
    (so nothing is shown then, also when a log is sent in pieces)."""
    ok = np.all(np.isfinite(xyz), axis=1)
    if len(ok) == 0:
        return
    columns = rr.Points3D.columns(positions=xyz[ok]).partition(ok.astype(int))
    rec.send_columns(path, indexes=[durations(times)], columns=columns, strict=True)


def send_arrows(
    rec: rr.RecordingStream, path: str, times: np.ndarray, origins: np.ndarray, vectors: np.ndarray
) -> None:
    """One arrow per time where ``vectors`` is finite and non-zero, an empty row elsewhere."""
    ok = np.all(np.isfinite(vectors), axis=1) & np.all(np.isfinite(origins), axis=1)
    ok &= np.linalg.norm(np.nan_to_num(vectors), axis=1) > 0.0
    if len(ok) == 0:
        return
    arrows = rr.Arrows3D.columns(origins=origins[ok], vectors=vectors[ok]).partition(ok.astype(int))
    rec.send_columns(path, indexes=[durations(times)], columns=arrows, strict=True)


def style_scalars(
    rec: rr.RecordingStream, path: str, names, colors, step: bool = False, width: float = 1.5
) -> None:
    """Static styling of a time series (one name and colour per column)."""
    style = rr.SeriesLines(
        names=names,
        colors=colors,
        widths=width,
        interpolation_mode="StepAfter" if step else None,
    )
    rec.log(path, style, static=True, strict=True)


def send_scalars(rec: rr.RecordingStream, path: str, times: np.ndarray, values: np.ndarray) -> None:
    """A time series, (n,) or (n, k) for k series under one entity; rows with a non-finite
    sample are dropped."""
    values = np.asarray(values, dtype=float)
    ok = np.isfinite(values) if values.ndim == 1 else np.all(np.isfinite(values), axis=1)
    if ok.any():
        rec.send_columns(
            path,
            indexes=[durations(np.asarray(times)[ok])],
            columns=rr.Scalars.columns(scalars=values[ok]),
            strict=True,
        )
