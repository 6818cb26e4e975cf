"""Assembling the points into an :class:`xarray.Dataset`, and writing it (NetCDF, CSV) atomically.

One dimension per grid axis (coordinate = the axis values, magnitudes in the axis' unit) and one
``case`` dimension for a list of cases (each swept key a coordinate along it).  Data variables:
``status`` (a :class:`heavyrod.Status` name, or INVALID_INPUT / ERROR / NOT_CONVERGED / MISSING),
``message``, ``converged``, ``point_seconds`` and every scalar output of the points.  Numeric outputs
are NaN where a point did not converge (its status says why); booleans are stored as 0/1 (NaN
missing), strings as strings ("" missing).  Units are in each variable's ``units`` attribute;
provenance (heavyrod version, the sweep file, the base case, the time) in the dataset's attributes.
"""
from __future__ import annotations

import datetime as _dt
import json
import os
from typing import Mapping

import numpy as np

from .kinds import KINDS
from .spec import CASE_DIMENSION, SweepSpec
from .store import PointRecord

__all__ = ["build_dataset", "write_netcdf", "write_csv", "MISSING"]

MISSING = "MISSING"


def _column(values: list, mask: np.ndarray):
    """One output over all points -> (array, kind) with kind "number", "bool" or "text"."""
    present = [v for v in values if v is not None]
    if present and all(isinstance(v, bool) for v in present):
        arr = np.array([np.nan if v is None else float(v) for v in values])
        return np.where(mask, arr, np.nan), "bool"
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in present):
        arr = np.array([np.nan if v is None else float(v) for v in values])
        return np.where(mask, arr, np.nan), "number"
    text = ["" if v is None else (v if isinstance(v, str) else json.dumps(v)) for v in values]
    return np.array(text, dtype=object), "text"


def _coordinates(spec: SweepSpec) -> dict:
    coords = {}
    for dim in spec.dimensions:
        if dim.name == CASE_DIMENSION:
            coords[CASE_DIMENSION] = (CASE_DIMENSION, np.arange(dim.size), {"long_name": "case number"})
        for axis in dim.axes:
            attrs = {"sweep_key": axis.key, "values": json.dumps(list(axis.values), default=str)}
            if axis.unit:
                attrs["units"] = axis.unit
            coords[axis.key] = (dim.name, axis.coords, attrs)
    return coords


def build_dataset(spec: SweepSpec, records: Mapping[str, PointRecord], *, created: str | None = None):
    """The Dataset of ``spec`` from ``records`` (key -> record); points without a record are MISSING.

    ``created``: the timestamp attribute (default: now, UTC, ISO 8601)."""
    import xarray as xr
    from .. import __version__

    points = list(spec.points())
    recs = [records.get(p.key) for p in points]
    names: dict[str, None] = {}
    for r in recs:
        if r is not None:
            names.update(dict.fromkeys(r.outputs))
    converged = np.array([r is not None and r.converged for r in recs])
    shape, dims = spec.shape, spec.dims
    units = KINDS[spec.kind].units
    data = {
        "status": (dims, np.array([MISSING if r is None else r.status for r in recs], dtype=object).reshape(shape),
                   {"long_name": "outcome of the point (heavyrod.Status name or sweep status)"}),
        "message": (dims, np.array(["" if r is None else r.message for r in recs], dtype=object).reshape(shape),
                    {"long_name": "what happened at the point, and what to try"}),
        "converged": (dims, converged.reshape(shape),
                      {"long_name": "the outputs are usable (converged, or a valid approximation)"}),
        "point_seconds": (dims, np.array([np.nan if r is None else r.seconds for r in recs]).reshape(shape),
                          {"units": "s", "long_name": "wall time of the point (build, solve, post-processing)"}),
    }
    taken = set(data) | {a.key for d in spec.dimensions for a in d.axes} | {CASE_DIMENSION}
    for name in names:
        column, kind = _column([None if r is None else r.outputs.get(name) for r in recs], converged)
        attrs = {}
        if kind == "bool":
            attrs["flag_meanings"] = "0 = false, 1 = true"
        elif kind == "number" and units(name) is not None:
            attrs["units"] = units(name)
        data[f"{name}_output" if name in taken else name] = (dims, column.reshape(shape), attrs)
    created = created or _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
    attrs = {
        "title": spec.description or f"heavyrod {spec.kind} sweep",
        "heavyrod_version": __version__,
        "sweep_kind": spec.kind,
        "sweep_file": spec.source_text,
        "base_case": json.dumps(spec.base, sort_keys=True, default=str),
        "warm_start": int(spec.warm_start),
        "created": created,
        "points": spec.size,
        "points_converged": int(converged.sum()),
    }
    return xr.Dataset(data_vars=data, coords=_coordinates(spec), attrs=attrs)


def preload_writer() -> None:
    """Import what :func:`build_dataset` and :func:`write_netcdf` need (xarray, h5netcdf: about 0.4 s),
    e.g. in a thread while the points are computed elsewhere."""
    import h5netcdf  # noqa: F401
    import xarray  # noqa: F401


def write_netcdf(ds, path: str | os.PathLike) -> None:
    """NetCDF-4 (engine h5netcdf), written atomically (temporary file + rename)."""
    from ..io import write_bytes_atomic
    try:
        import dask
    except ImportError:  # no Dask in this process (the in-process CLI keeps it unloaded): no cluster either
        data = bytes(ds.to_netcdf(engine="h5netcdf"))
    else:
        # the data are numpy arrays: keep xarray from taking a lock on an active Dask cluster
        with dask.config.set(scheduler="synchronous"):
            data = bytes(ds.to_netcdf(engine="h5netcdf"))
    write_bytes_atomic(path, data)


def write_csv(ds, path: str | os.PathLike) -> None:
    """One row per point: the coordinates, then the variables; headers ``name [unit]``; atomic."""
    from ..io import write_text_atomic
    frame = ds.to_dataframe().reset_index()
    frame.columns = [f"{c} [{ds[c].attrs['units']}]" if c in ds.variables and ds[c].attrs.get("units") else c
                     for c in frame.columns]
    write_text_atomic(path, frame.to_csv(index=False))
