"""Parameter sweeps: every combination of the [sweep] values is a case; each swept key becomes a dimension.

Each finished case is written at once to ``DIR/cases/<digest>.nc`` (the digest covers the study without
its sweep table and the case's values), so an interrupted sweep started again recomputes only the
missing cases. Cases run serially, on a local dask cluster (``workers``), or on an existing
dask.distributed scheduler (``scheduler`` address).
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import logging
import os
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import xarray as xr

from noisepred.errors import InputError
from noisepred.report import open_result, write_netcdf
from noisepred.schema import SCHEMA
from noisepred.study import build_model, preflight, run_case

log = logging.getLogger("noisepred")

#: How local dask workers start: forked from this process where the platform allows it (0.1 s for two
#: workers, with numpy, scipy, xarray and noisepred already imported; spawning them took 0.85 s). Forked
#: workers keep this process's malloc settings and BLAS thread pool, so the pool is cut to one thread
#: (the workers are the parallelism: two workers with two BLAS threads each ran a case 2.3x slower).
START_METHOD = "fork" if sys.platform == "linux" else "spawn"
#: Environment of spawned workers: one BLAS thread each, and glibc malloc limits as its adaptive defaults
#: reach them. dask's nanny sets MALLOC_TRIM_THRESHOLD_ = 64 KiB, which also switches off malloc's
#: adaptive mmap threshold: every large temporary array is then mapped afresh and page-faulted in (ten
#: times the page faults; a case ran 1.5x slower in a worker).
WORKER_ENV = {
    "MALLOC_TRIM_THRESHOLD_": 64 * 2**20,
    "MALLOC_MMAP_THRESHOLD_": 32 * 2**20,
    "OMP_NUM_THREADS": 1,
    "OPENBLAS_NUM_THREADS": 1,
    "MKL_NUM_THREADS": 1,
}
#: Background work of local workers that takes the GIL from the case being computed, made rarer: the
#: statistical profiler (every 10 ms) off, the event-loop tick (20 ms) and the monitors (0.1-0.5 s) at 1 s.
WORKER_CONFIG = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.admin.system-monitor.interval": "1s",
}


def _fresh_offload_pool() -> None:
    """In a forked child: a new copy of dask's thread pool for (de)serialising large messages
    (distributed.utils keeps one at module level). Once the parent has used it, its thread does not
    survive the fork and the copied pool would queue a worker's first result over 10 MiB for ever (a
    second sweep in one process hung so)."""
    utils = sys.modules.get("distributed.utils")
    if utils is not None and hasattr(utils, "_offload_executor"):
        utils._offload_executor = ThreadPoolExecutor(max_workers=1, thread_name_prefix="Dask-Offload")


if START_METHOD == "fork":
    os.register_at_fork(after_in_child=_fresh_offload_pool)


def _one_blas_thread() -> None:
    """Run in each local worker: one BLAS thread (threadpoolctl sets the loaded BLAS libraries directly;
    the environment variables of WORKER_ENV reach only a worker that loads them afresh)."""
    from threadpoolctl import threadpool_limits

    threadpool_limits(1, user_api="blas")


def cases(study: dict) -> list[dict[str, float]]:
    """The swept values of every case, in row-major order of the [sweep] table (one empty case if none)."""
    sweep = study["sweep"]
    names = list(sweep)
    return [dict(zip(names, combo, strict=True)) for combo in itertools.product(*sweep.values())]


def case_study(study: dict, values: dict[str, float]) -> dict:
    """The study with one case's values applied (train.speed_kmh sets train.speed)."""
    s = copy.deepcopy(study)
    for name, value in values.items():
        section, key = name.split(".")
        if (section, key) == ("train", "speed_kmh"):
            s["train"]["speed"] = value / 3.6
        else:
            s[section][key] = value
        if (section, key) == ("wheel", "antiresonance_frequency"):
            s["wheel"]["modal_stiffness"] = None
        if (section, key) == ("wheel", "modal_stiffness"):
            s["wheel"]["antiresonance_frequency"] = None
    s["sweep"] = {}
    return s


def case_digest(study: dict, values: dict[str, float]) -> str:
    base = {k: v for k, v in study.items() if k != "sweep"}
    text = json.dumps([base, sorted(values.items())], sort_keys=True, default=str)
    return hashlib.sha1(text.encode()).hexdigest()[:16]


def _run_one(study: dict, values: dict, path: str) -> xr.Dataset:
    """Compute one case and write it (atomically) to ``path``; runs in a worker process under dask. The
    Dataset comes back too, so that the sweep does not read back what it has just written."""
    ds = run_case(case_study(study, values))
    for name, value in values.items():
        ds.attrs[f"case_{name}"] = value
    write_netcdf(ds, Path(path))
    return ds


def run_sweep(study: dict, out_dir: Path, workers: int = 0, scheduler: str | None = None, progress=None):
    """Run (or resume) every case; returns the combined Dataset with one dimension per swept key."""
    todo = cases(study)
    for values in todo:  # bad values fail here, before anything is written
        s = case_study(study, values)
        build_model(s)
        preflight(s)
    case_dir = Path(out_dir) / "cases"
    paths = [case_dir / f"{case_digest(study, v)}.nc" for v in todo]
    missing = [(i, v, p) for i, (v, p) in enumerate(zip(todo, paths, strict=True)) if not p.exists()]
    log.info("sweep: %d cases, %d already done, %d to run", len(todo), len(todo) - len(missing), len(missing))
    stack = Stack(todo)
    for i, path in enumerate(paths):
        if path.exists():
            stack.add(i, open_result(path))
    if progress:
        progress(stack.done / len(todo))
    if missing:
        case_dir.mkdir(parents=True, exist_ok=True)
    if missing and (workers or scheduler):
        try:
            import threadpoolctl  # noqa: F401 (local workers set their BLAS threads with it)
            from dask.distributed import Client, LocalCluster, as_completed
        except ImportError:
            raise InputError("--workers / --scheduler need dask: pip install 'noisepred[dask]'") from None
        if scheduler:
            client = Client(scheduler)
        else:
            import dask

            config = {
                "distributed.nanny.pre-spawn-environ": WORKER_ENV,
                "distributed.worker.multiprocessing-method": START_METHOD,
                **WORKER_CONFIG,
            }
            with dask.config.set(config):
                cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
            client = Client(cluster)
            client.run(_one_blas_thread)
        try:
            futures = {client.submit(_run_one, study, v, str(p), pure=False): i for i, v, p in missing}
            for fut, ds in as_completed(futures, with_results=True):
                stack.add(futures.pop(fut), ds)  # the worker's copy is released as soon as it is stacked
                if progress:
                    progress(stack.done / len(todo))
        finally:
            client.close()
            if not scheduler:
                cluster.close()
    else:
        for i, values, path in missing:
            stack.add(i, _run_one(study, values, str(path)))
            if progress:
                progress(stack.done / len(todo))
    return stack.result()


def _same(a, b) -> bool:
    """Two attribute values are equal (arrays and lists element by element)."""
    try:
        return bool(np.array_equal(a, b))
    except (TypeError, ValueError):
        return a == b


class Stack:
    """The cases stacked into one Dataset with the swept keys as dimensions, each case copied in as it
    arrives (the cases are the row-major product of the swept values, and no sweepable key changes a
    case's shape: schema.SWEEPABLE). One copy of the results is held, not every case and then the stack,
    and the copying is done while the other cases are still running."""

    def __init__(self, todo: list[dict]):
        self.names = list(todo[0])
        self.values = {n: list(dict.fromkeys(v[n] for v in todo)) for n in self.names}
        self.shape = tuple(len(self.values[n]) for n in self.names)
        self.done = 0
        self.data = self.meta = self.attrs = None

    def add(self, index: int, ds: xr.Dataset) -> None:
        """Case ``index`` (its place in the list of cases) has finished with result ``ds``."""
        ds = ds.drop_vars([v for v in ds.variables if "support" in ds[v].dims])
        self.done += 1
        if not self.names:
            self.meta = ds
            return
        if self.data is None:
            self.meta = ds.drop_vars(list(ds.data_vars))  # the coordinates; variables' dims and attrs below
            self.data = {n: (v.dims, v.attrs, np.empty(self.shape + v.shape, v.dtype)) for n, v in ds.data_vars.items()}
            self.attrs = dict(ds.attrs)
        at = np.unravel_index(index, self.shape)
        for name, (_, _, values) in self.data.items():
            values[at] = ds[name].values
        self.attrs = {k: v for k, v in self.attrs.items() if k in ds.attrs and _same(ds.attrs[k], v)}

    def result(self) -> xr.Dataset:
        if not self.names:
            return self.meta
        data = {n: xr.Variable([*self.names, *dims], v, attrs) for n, (dims, attrs, v) in self.data.items()}
        out = xr.Dataset(data, coords={**self.meta.coords, **self.values}, attrs=self.attrs)
        for name in self.names:
            section, key = name.split(".")
            spec = SCHEMA[section][key]
            out[name].attrs.update(units=spec.unit, long_name=f"swept {name}: {spec.doc}")
        return out
