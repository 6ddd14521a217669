"""Reports: CF-style metadata (one place), netCDF and tidy CSV writers, and reopening a result.

Complex arrays are stored as float pairs ``<name>_real`` / ``<name>_imag`` (netCDF3 has no complex type);
:func:`open_result` hands them back complex. Booleans are stored as int8 flags. Every file is written to
a temporary name in the same folder and renamed into place, so a killed run leaves no half-written report.
"""

from __future__ import annotations

import datetime as _dt
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

from noisepred import __version__

#: name -> (units, long_name): the single place where report metadata is defined.
METADATA = {
    "frequency": ("Hz", "frequency"),
    "frequency_lower": ("Hz", "lower edge of the frequency point's integration cell"),
    "frequency_upper": ("Hz", "upper edge of the frequency point's integration cell"),
    "band": ("Hz", "nominal mid-band frequency (IEC 61260-1)"),
    "band_lower": ("Hz", "lower band edge"),
    "band_upper": ("Hz", "upper band edge"),
    "band_exact": ("Hz", "exact mid-band frequency (base 10)"),
    "wheel": ("1", "wheel index along the train"),
    "wheel_position": ("m", "wheel-rail contact position along the rail"),
    "z": ("m", "position along the rail (direction of travel)"),
    "support_position": ("m", "position of a sleeper (discrete support) within the radiation region"),
    "bare_point_receptance": ("m/N", "point receptance of the rail alone at the wheel contact"),
    "point_receptance": (
        "m/N",
        "point receptance at the active wheel, all other wheels passive (seed eq. 21)",
    ),
    "wheel_receptance": ("m/N", "wheel radial point receptance (seed eq. 2 or table)"),
    "contact_stiffness": ("N/m", "linearised Hertz contact stiffness K_H"),
    "transfer_receptance": (
        "m/N",
        "rail displacement at z per unit force at the active wheel, others passive (seed eqs. 20, 22)",
    ),
    "contact_force_density": ("N2/Hz", "one-sided spectral density of the contact force at the active wheel"),
    "contact_force_level": ("dB re 1 N", "band contact force level at the active wheel (seed eq. 23)"),
    "contact_force_level_no_passive": (
        "dB re 1 N",
        "band contact force level with the other wheels taken off the rail (single-wheel model)",
    ),
    "roughness_level": (
        "dB re 1 um",
        "combined effective roughness level in the frequency band (contact filter applied)",
    ),
    "rail_velocity_level": ("dB re 1e-9 m/s", "rail vertical velocity level, all active wheels superposed"),
    "rail_vibration_energy": ("m3/s2", "integral of mean-square rail velocity over the wagon span"),
    "rail_vibration_energy_per_force": (
        "m3/(s2 N2)",
        "integral of |v|^2 dz over the wagon span per unit force at the active wheel (seed Fig. 15)",
    ),
    "rail_vibration_energy_per_force_no_passive": (
        "m3/(s2 N2)",
        "the same on the rail without the other wheels",
    ),
    "rail_sound_power_level": ("dB re 1e-12 W", "sound power radiated by the rail(s)"),
    "sleeper_sound_power_level": ("dB re 1e-12 W", "sound power radiated by the sleepers"),
    "sound_power_level": ("dB re 1e-12 W", "sound power of the track (rail and sleepers)"),
    "sound_power_level_a": ("dB(A) re 1e-12 W", "A-weighted total track sound power"),
    "rail_sound_power_level_a": ("dB(A) re 1e-12 W", "A-weighted total rail sound power"),
    "sleeper_sound_power_level_a": ("dB(A) re 1e-12 W", "A-weighted total sleeper sound power"),
    "track_transfer_function": (
        "dB re 1e-12 W / 1 um",
        "track sound power per axle for 0 dB roughness (CNOSSOS-EU L_H,tr definition; all modelled rails)",
    ),
    "track_decay_rate": ("dB/m", "vertical track decay rate, unloaded track (EN 15461 Formula 1)"),
    "decay_rate_limit": ("dB/m", "minimum decay rate of the limit curve (NaN: no limit in this band)"),
    "decay_rate_pass": ("1", "1 where the decay rate meets the limit curve"),
    "coherence_deviation": (
        "dB",
        "worst |10 lg Gamma^b| over the wagon span: coherent vs incoherent sum of "
        "rail roughness (seed Appendix B, from the actual receptances)",
    ),
    "coherence_deviation_z": ("dB", "10 lg Gamma^b at each position (rail roughness, coherent/incoherent)"),
    "coherence_bandwidth_ok": ("1", "1 where the band is at least 0.8 v / l wide (seed Appendix B)"),
    "rail_radiation_efficiency": ("1", "rail radiation efficiency (line dipole)"),
    "sleeper_radiation_efficiency": ("1", "sleeper radiation efficiency (baffled piston)"),
}


def annotate(ds: xr.Dataset) -> xr.Dataset:
    """Set units and long_name on every variable and coordinate from METADATA (a missing entry is a bug)."""
    for name in list(ds.variables):
        units, long_name = METADATA[str(name)]
        ds[name].attrs.update(units=units, long_name=long_name)
    return ds


def encode(ds: xr.Dataset) -> xr.Dataset:
    """Complex variables to _real/_imag pairs, booleans to int8 flags (what netCDF3 can store)."""
    data = {}
    for name, da in ds.data_vars.items():
        if np.iscomplexobj(da):
            for part, values in (("real", da.values.real), ("imag", da.values.imag)):
                attrs = {**da.attrs, "long_name": f"{da.attrs['long_name']} ({part} part)", "complex_part": part}
                data[f"{name}_{part}"] = xr.Variable(da.dims, values.copy(), attrs)
        elif da.dtype == bool:
            attrs = {**da.attrs, "flag_values": np.array([0, 1], "int8"), "flag_meanings": "false true"}
            data[name] = xr.Variable(da.dims, da.values.astype("int8"), attrs)
        else:
            data[name] = da.variable
    attrs = {k: int(v) if isinstance(v, bool) else v for k, v in ds.attrs.items()}
    return xr.Dataset(data, coords=ds.coords, attrs=attrs)


def decode(ds: xr.Dataset) -> xr.Dataset:
    """The inverse of :func:`encode` (one new Dataset, not one merge per variable)."""
    data = {}
    for name, da in ds.data_vars.items():
        name = str(name)
        attrs = dict(da.attrs)
        base, _, part = name.rpartition("_")
        if part in ("real", "imag") and f"{base}_real" in ds and f"{base}_imag" in ds:
            if part == "imag":
                continue
            attrs.pop("complex_part", None)
            attrs["long_name"] = attrs["long_name"].removesuffix(" (real part)")
            data[base] = xr.Variable(da.dims, da.values + 1j * ds[f"{base}_imag"].values, attrs)
        elif "flag_meanings" in attrs:
            attrs = {k: v for k, v in attrs.items() if k not in ("flag_values", "flag_meanings")}
            data[name] = xr.Variable(da.dims, da.values.astype(bool), attrs)
        else:
            data[name] = da.variable
    return xr.Dataset(data, coords=ds.coords, attrs=ds.attrs)


@contextmanager
def atomic_path(path: Path):
    """Yield a temporary path beside ``path``; rename it into place only if the block succeeds."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def global_attrs(study_name: str, study_text: str) -> dict:
    now = _dt.datetime.now(_dt.UTC).replace(microsecond=0).isoformat()
    return {
        "title": f"noisepred result: {study_name}",
        "study_name": study_name,
        "noisepred_version": __version__,
        "created": now,
        "history": f"{now} noisepred {__version__} run {study_name}",
        "references": "Wu & Thompson, J. Sound Vib. 239(1) (2001) 69-97 (multiple wheels on the rail)",
        "Conventions": "CF-1.8",
        "study_text": study_text,
    }


def write_netcdf(ds: xr.Dataset, path: Path, study_text: str | None = None) -> None:
    """netCDF3 via scipy (readable by Python, MATLAB, Panoply), written atomically; with the study text,
    the global attributes of a report (result.nc), without them an intermediate file (a sweep case)."""
    enc = encode(ds)
    if study_text is not None:
        enc.attrs.update(global_attrs(ds.attrs.get("study_name", "study"), study_text))
    for key, value in list(enc.attrs.items()):
        if isinstance(value, (list, tuple)):
            enc.attrs[key] = np.asarray(value, float)
    # through a file object: given a path inside a dask worker, xarray takes a lock on the scheduler for
    # every write (0.5-1 s per sweep case instead of 0.03 s)
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        enc.to_netcdf(fh, engine="scipy", format="NETCDF3_64BIT")


def open_result(path: Path) -> xr.Dataset:
    """Reopen a result.nc with complex values and flags restored (loaded into memory, file closed)."""
    with xr.open_dataset(path, engine="scipy") as ds:
        return decode(ds.load())


def _sweep_dims(ds: xr.Dataset) -> list[str]:
    return [str(d) for d in ds.dims if str(d) not in ("frequency", "band", "wheel", "z", "support")]


def bands_table(ds: xr.Dataset) -> pd.DataFrame:
    """Tidy band table: one row per band and quantity (and wheel or position, and swept value), with unit."""
    frames = []
    sweep = _sweep_dims(ds)
    for name, da in ds.data_vars.items():
        if "band" not in da.dims or np.iscomplexobj(da):
            continue
        df = da.astype(float).to_dataframe(name="value").reset_index()
        df["quantity"] = name
        df["unit"] = da.attrs["units"]
        frames.append(df)
    table = pd.concat(frames, ignore_index=True)
    table["band_lower"] = table["band"].map(dict(zip(ds["band"].values, ds["band_lower"].values, strict=True)))
    table["band_upper"] = table["band"].map(dict(zip(ds["band"].values, ds["band_upper"].values, strict=True)))
    cols = [*sweep, "band", "band_lower", "band_upper", "quantity", "wheel", "z", "value", "unit"]
    for c in cols:
        if c not in table:
            table[c] = np.nan
    return table[cols]


def spectra_table(ds: xr.Dataset) -> pd.DataFrame:
    """Tidy narrow-band table: frequency, wheel, quantity, value, unit (complex as _real/_imag rows)."""
    frames = []
    sweep = _sweep_dims(ds)
    for name, da in ds.data_vars.items():
        if "frequency" not in da.dims or "z" in da.dims:
            continue
        parts = [("_real", da.real), ("_imag", da.imag)] if np.iscomplexobj(da) else [("", da)]
        for suffix, values in parts:
            df = values.to_dataframe(name="value").reset_index()
            df["quantity"] = name + suffix
            df["unit"] = da.attrs["units"]
            frames.append(df)
    table = pd.concat(frames, ignore_index=True)
    cols = [*sweep, "frequency", "wheel", "quantity", "value", "unit"]
    for c in cols:
        if c not in table:
            table[c] = np.nan
    return table[cols]


def write_csv(table: pd.DataFrame, path: Path) -> None:
    with atomic_path(path) as tmp:
        table.to_csv(tmp, index=False, float_format="%.6g")


def summary(ds: xr.Dataset) -> list[tuple[str, str]]:
    """Key figures of a (single-case) result as (label, value) rows."""
    rows = [
        ("A-weighted track sound power", f"{float(ds['sound_power_level_a']):.1f} dB(A)"),
        (
            "  rail / sleepers",
            f"{float(ds['rail_sound_power_level_a']):.1f} / {float(ds['sleeper_sound_power_level_a']):.1f} dB(A)",
        ),
    ]
    diff = ds["contact_force_level"] - ds["contact_force_level_no_passive"]
    worst = diff.where(np.abs(diff) == np.abs(diff).max(), drop=True)
    if worst.size:
        w = worst.isel(wheel=0, band=0) if worst.ndim == 2 else worst
        rows.append(
            (
                "Largest multi-wheel effect on contact force",
                f"{float(w):+.1f} dB at {float(w['band']):g} Hz (wheel {int(w['wheel'])})",
            )
        )
    fails = ds["band"].values[~ds["decay_rate_pass"].values.astype(bool)]
    limited = int(np.isfinite(ds["decay_rate_limit"]).sum())
    rows.append(
        (
            "Decay rate vs limit curve",
            "pass in all " + str(limited) + " limited bands"
            if fails.size == 0
            else "FAIL at " + ", ".join(f"{b:g}" for b in fails) + " Hz",
        )
    )
    dev = ds["coherence_deviation"]
    rows.append(("Worst coherent/incoherent deviation", f"{float(dev.max()):.2f} dB at {float(dev.idxmax()):g} Hz"))
    return rows
