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
from pathlib import Path

import numpy as np
import xarray as xr

from noisepred.errors import InputError
from noisepred.report import open_result, write_netcdf
from noisepred.schema import SCHEMA
from noisepred.study import build_model, preflight, run_case

log = logging.getLogger("noisepred")

#: Environment of local dask workers: one BLAS thread each (the workers are the parallelism), and glibc
#: malloc limits as its adaptive defaults reach them. dask's nanny sets MALLOC_TRIM_THRESHOLD_ = 64 KiB,
#: which also switches off malloc's adaptive mmap threshold: every large temporary array is then mapped
#: afresh and page-faulted in (ten times the page faults; a case ran 1.5x slower in a worker).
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
    missing = [(v, p) for v, p in zip(todo, paths, strict=True) if not p.exists()]
    log.info("sweep: %d cases, %d already done, %d to run", len(todo), len(todo) - len(missing), len(missing))
    done = len(todo) - len(missing)
    results = {}  # path -> Dataset of the cases computed now
    if progress:
        progress(done / len(todo))
    if missing:
        case_dir.mkdir(parents=True, exist_ok=True)
    if missing and (workers or scheduler):
        try:
            from dask.distributed import Client, LocalCluster, as_completed
        except ImportError:
            raise InputError("--workers / --scheduler need dask: pip install 'noisepred[dask]'") from None
        if scheduler:
            client = Client(scheduler)
        else:
            import dask

            with dask.config.set({"distributed.nanny.pre-spawn-environ": WORKER_ENV, **WORKER_CONFIG}):
                cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
            client = Client(cluster)
        try:
            futures = {client.submit(_run_one, study, v, str(p), pure=False): p for v, p in missing}
            for fut, ds in as_completed(futures, with_results=True):
                results[futures[fut]] = ds
                done += 1
                if progress:
                    progress(done / len(todo))
        finally:
            client.close()
            if not scheduler:
                cluster.close()
    else:
        for values, path in missing:
            results[path] = _run_one(study, values, str(path))
            done += 1
            if progress:
                progress(done / len(todo))
    return combine(todo, [results[p] if p in results else open_result(p) for p in paths])


def _same(a, b) -> bool:
    """Two attribute values are equal (arrays and lists element by element)."""
    try:
        return bool(np.array_equal(a, b))
    except (TypeError, ValueError):
        return a == b


def combine(todo: list[dict], results: list[xr.Dataset]) -> xr.Dataset:
    """Stack the cases into one Dataset with the swept keys as dimensions (the cases are the row-major
    product of the swept values, and no sweepable key changes a case's shape: schema.SWEEPABLE)."""
    parts = [ds.drop_vars([v for v in ds.variables if "support" in ds[v].dims]) for ds in results]
    if not todo[0]:
        return parts[0]
    names = list(todo[0])
    values = {n: list(dict.fromkeys(v[n] for v in todo)) for n in names}
    shape = [len(values[n]) for n in names]
    first = parts[0]
    data = {
        name: xr.Variable(
            [*names, *var.dims], np.stack([p[name].values for p in parts]).reshape(*shape, *var.shape), var.attrs
        )
        for name, var in first.data_vars.items()
    }
    attrs = {k: v for k, v in first.attrs.items() if all(k in p.attrs and _same(p.attrs[k], v) for p in parts)}
    out = xr.Dataset(data, coords={**first.coords, **values}, attrs=attrs)
    for name in names:
        section, key = name.split(".")
        spec = SCHEMA[section][key]
        out[name].attrs.update(units=spec.unit, long_name=f"swept {name}: {spec.doc}")
    return out
