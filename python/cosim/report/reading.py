"""Reading a run folder for the report: ``run.h5``, its config, and the source
from ``far.h5`` (or ``run.h5``), with what is missing said."""

import json
import os
import tomllib

import h5py
import numpy as np

from ..runfile import RunFileError, _attrs, _open, read_run, read_source, source_arrays
from .constants import OUTCOME


def _read_attrs_raw(g):
    """Attributes with arrays kept whole (``_attrs`` keeps the first element)."""
    out = {}
    for k, v in g.attrs.items():
        a = np.asarray(v)
        if a.dtype.kind in "biuf" and a.size > 1:
            out[k] = a.astype(float).reshape(-1)
    return out

def load_run(run):
    """Everything the report shows, read from the run folder ``run`` (or its ``run.h5``).

    Returns a dict: ``dir``, ``run`` (the run.h5 path), ``attrs`` (root attributes),
    ``config`` (parsed TOML, ``{}`` when absent), ``config_text``, ``stats`` (the
    parsed ``stats`` JSON), ``energy``, ``peak`` (dicts of arrays, or None),
    ``coupling`` (``[(name, radius)]``), ``sensors`` (a Stream of ``vel`` and
    ``pressure``, or None), ``source`` (dict, or None), ``missing`` and ``notes``
    (lists of strings).  Raises :class:`~cosim.runfile.RunFileError` naming the file
    when ``run.h5`` is absent or not a run file.
    """
    path = os.path.join(run, "run.h5") if os.path.isdir(run) else run
    d = os.path.dirname(os.path.abspath(path))
    if not os.path.exists(path) and os.path.exists(path + ".partial"):
        raise RunFileError(f"{path}: no such run file, only {os.path.basename(path)}.partial "
                           "(the run is still going, or it was killed before closing its file)")
    path, f = _open(path)
    missing, notes = [], []
    with f:
        try:
            attrs = _attrs(f)
        except (OSError, ValueError, TypeError) as err:
            raise RunFileError(f"{path}: root attributes unreadable ({err})") from None
        if "config" not in attrs and "format_version" not in attrs and "sensors" not in f and "energy" not in f:
            raise RunFileError(f"{path}: not a cosim run file (no config, format_version, /sensors or /energy)")
        energy = None
        if "energy" in f and "time" in f["energy"] and "total" in f["energy"]:
            energy = {k: np.asarray(f["energy"][k][()], dtype=float) for k in f["energy"]
                      if isinstance(f["energy"][k], h5py.Dataset)}
        else:
            missing.append("energy ledger (/energy)")
        peak = None
        if "peak" in f and "pressure" in f["peak"] and "distance" in f["peak"]:
            peak = {k: np.asarray(f["peak"][k][()], dtype=float) for k in ("pressure", "distance")}
        else:
            missing.append("per-element peak pressure (/peak)")
        coupling = []
        if "coupling" in f:
            for name in sorted(f["coupling"]):
                r = f["coupling"][name].attrs.get("radius")
                if r is not None:
                    coupling.append((name, float(np.asarray(r).reshape(-1)[0])))
        has_sensors = "sensors" in f and len(f["sensors"]) > 0
    config_text = attrs.get("config")
    config = {}
    if config_text is None:
        missing.append("config (root attribute `config`)")
    else:
        try:
            config = tomllib.loads(config_text)
        except tomllib.TOMLDecodeError as err:
            notes.append(f"the recorded config is not valid TOML ({err})")
    stats = {}
    if "stats" in attrs:
        try:
            stats = json.loads(attrs["stats"])
        except ValueError as err:
            notes.append(f"the `stats` attribute is not valid JSON ({err})")
    else:
        missing.append("run statistics (root attribute `stats`)")
    if not all(k in attrs for k in OUTCOME):
        if all(k in (stats.get("outcome") or {}) for k in OUTCOME):
            notes.append("run.h5 lacks the impact-outcome root attributes; the outcome is shown from `stats.outcome`")
        else:
            missing.append("impact outcome (" + ", ".join(OUTCOME) + ")")
    sensors = None
    if has_sensors:
        try:
            sensors = read_run(path, quantities=("vel", "pressure"))
        except RunFileError as err:
            notes.append(f"the sensors could not be read: {err}")
    if sensors is None or len(sensors) == 0:
        sensors = None
        missing.append("sensors (/sensors)")
    source = _load_source(d, path, missing, notes)
    return {"dir": d, "run": path, "attrs": attrs, "config": config, "config_text": config_text,
            "stats": stats, "energy": energy, "peak": peak, "coupling": coupling, "sensors": sensors,
            "source": source, "missing": missing, "notes": notes}

def _load_source(d, run_path, missing, notes):
    """``/source`` from ``far.h5``, else from ``run.h5`` (a replay, or the copy a two-stage
    run makes); None when neither has it."""
    far = os.path.join(d, "far.h5")
    candidates = [far, run_path] if os.path.exists(far) else [run_path]
    if not os.path.exists(far):
        why = ("only far.h5.partial: the far stage did not finish" if os.path.exists(far + ".partial")
               else "the far field did not write its file")
        missing.append(f"far.h5 ({why}; /source read from run.h5)")
    for p in candidates:
        try:
            with h5py.File(p, "r") as f:
                if "source" not in f:
                    if p == far:
                        notes.append("far.h5 has no /source group")
                    continue
                raw = _read_attrs_raw(f["source"])
        except OSError as err:
            notes.append(f"{p}: not readable as HDF5 ({err})")
            continue
        try:
            st = read_source(p)
        except RunFileError as err:
            notes.append(f"/source in {os.path.basename(p)} could not be read: {err}")
            continue
        t, force, moment = source_arrays(st)
        attrs = dict(st[0].stats.cosim)
        for k in ("run", "quantity", "origin"):
            attrs.pop(k, None)
        if p != far and os.path.exists(far):
            notes.append(f"/source read from {os.path.basename(p)}: far.h5 holds none that could be read")
        return {"path": p, "file": os.path.basename(p), "attrs": attrs, "arrays": raw, "time": t,
                "force": force, "moment": moment}
    if missing and missing[-1].startswith("far.h5 ("):
        missing[-1] = missing[-1].replace("; /source read from run.h5", "; run.h5 has no /source either")
    missing.append("equivalent source (/source): the far field did not run")
    return None
