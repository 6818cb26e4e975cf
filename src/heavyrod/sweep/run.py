"""One call for a whole sweep: plan, compute what is missing, assemble and write the results."""
from __future__ import annotations

import os
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from ..errors import InputError
from .dataset import build_dataset, preload_writer, write_csv, write_netcdf
from .engine import ComputeStats, compute
from .spec import SweepSpec
from .store import PointStore, default_store_path

__all__ = ["SweepOutcome", "run_sweep"]


@dataclass(frozen=True)
class SweepOutcome:
    """What :func:`run_sweep` did.

    dataset : the :class:`xarray.Dataset` (also written to ``path``).
    path, store : the result file and the store directory.
    total : points in the sweep; reused : found in the store; stats : :class:`ComputeStats` of the
    points computed now.  ``failed``: points of the whole dataset that did not converge.
    """

    dataset: Any
    path: Path | None
    store: PointStore
    total: int
    reused: int
    stats: ComputeStats

    @property
    def failed(self) -> int:
        """Points of the whole dataset that did not converge (their status says why)."""
        return int(self.total - self.dataset.attrs["points_converged"])


def run_sweep(spec: SweepSpec, out: str | os.PathLike | None, *, store: str | os.PathLike | None = None,
              client=None, csv: str | os.PathLike | None = None,
              progress: Callable[..., Any] | None = None) -> SweepOutcome:
    """Run ``spec``: compute the points not yet in the store, then write the Dataset.

    out : NetCDF result path (None: do not write; then ``store`` is required).
    store : the point store directory (default ``<out>.store``); a rerun with the same store resumes.
    client : a :class:`distributed.Client` (see :mod:`heavyrod.sweep.engine`), None for in-process.
    csv : also write the points as CSV.
    progress : a factory ``progress(total=, initial=)`` returning an object with ``update(n)`` and
        ``close()`` (e.g. :class:`tqdm.tqdm`), called once.
    """
    if store is None:
        if out is None:
            raise InputError("out", out, "a result path, or a store directory (store=...)")
        store = default_store_path(out)
    store = PointStore(Path(store))
    keys = {p.key for p in spec.points()}
    stored = keys & store.keys()
    bar = None if progress is None else progress(total=len(keys), initial=len(stored))
    if client is not None:   # this process waits for its workers: import the writer meanwhile
        threading.Thread(target=preload_writer, name="heavyrod-preload-writer", daemon=True).start()
    try:
        on_record = None if bar is None else (lambda record: bar.update(1))
        on_chunk = None if bar is None or client is None else (lambda records: bar.update(len(records)))
        records, stats = compute(spec, store, client=client, on_record=on_record, on_chunk=on_chunk)
    finally:
        if bar is not None:
            bar.close()
    for key in stored:
        record = store.load(key)
        if record is not None:
            records.setdefault(key, record)
    dataset = build_dataset(spec, records)
    if out is not None:
        write_netcdf(dataset, out)
    if csv is not None:
        write_csv(dataset, csv)
    return SweepOutcome(dataset=dataset, path=None if out is None else Path(out), store=store,
                        total=spec.size, reused=len(stored), stats=stats)
