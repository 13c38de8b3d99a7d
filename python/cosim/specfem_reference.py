"""Recorded SPECFEM seismograms against the project's own prediction.

``specfem/reference/quick/`` holds seismograms that real SPECFEM3D_Cartesian 4.1.1
and SPECFEM2D 8.1.0 computed from the quick example's exported source
(``specfem/reference/make_reference.sh`` made them; ``provenance.json`` says how).
This module records them (``record``) and compares them (``compare``) with what the
project predicts for the same source, medium and receivers, so that the round trip
(exporter, SPECFEM's conventions, collector, axes, units, time) is checked in CI
without SPECFEM.

The prediction, per recording:

* ``specfem3d_force``, ``specfem3d_cmt`` (source on the free surface): pyfk
  (:mod:`cosim.fk`) cannot put a source at depth 0, and the motion of horizontal
  force dipoles on the surface changes at first order in ``k d`` with the depth
  ``d`` (at 1 kHz here, 10 % between 0 and 2 mm).  The prediction is therefore
  extrapolated to depth 0 from ``d`` and ``2 d``: ``u(0) = 2 u(d) - u(2 d)``
  (first-order Richardson extrapolation; its error is second order in ``k d``,
  about 2 % at ``d`` = 2 mm and 1 kHz).
* ``specfem3d_cmt_deep``: the same moment one element (4.744 cm) below the surface,
  where pyfk is exact without extrapolation; this checks the exporter independently
  of how either code treats a source on the free surface.
* ``specfem2d``: the axisymmetric run's vertical force, against pyfk (radial and
  vertical), and its vertical component against Lamb's problem (:mod:`cosim.lamb`) too
  (``specfem2d_lamb``).

Traces are compared as displacement, band-passed 200 Hz - 1 kHz (a zero-phase
4-pole Butterworth): 1 kHz is half the mesh's 2 kHz (10 points per S wavelength);
200 Hz is about twice 1 / the record length (11.2 ms), below which a record this
short resolves nothing and pyfk's static part is unreliable.

>>> sorted(BAND)
[200.0, 1000.0]
"""

import argparse
import json
import os
import platform
import subprocess
import sys

import numpy as np
from obspy import read
from scipy.signal import butter, sosfiltfilt

from .runfile import DEFAULT_ORIGIN

#: the comparison band, Hz (module docs)
BAND = (200.0, 1000.0)
#: pyfk's source depth for a surface source, m (the extrapolation also uses 2 x this)
FK_DEPTH = 0.002
#: pyfk's sampling: 1e-5 s (Nyquist 50 kHz) over 2048 samples (20 ms, the record is 11.2 ms)
FK_DT, FK_NPT = 1e-5, 2048
#: the largest lag searched for the time shift, s
MAX_SHIFT = 2e-4
#: the recordings and what predicts them
RECORDINGS = {
    "specfem3d_force": "pyfk, force, extrapolated to depth 0",
    "specfem3d_cmt": "pyfk, moment tensor, extrapolated to depth 0",
    "specfem3d_cmt_deep": "pyfk, moment tensor at the same depth",
    "specfem2d": "pyfk, vertical force, extrapolated to depth 0 (X is the radial component)",
    "specfem2d_lamb": "Lamb's problem (cosim.lamb), vertical component of the vertical force",
}


def settings(ref):
    """The comparison settings of a reference folder (``ref/reference.json``): ``band_hz``,
    ``fk_dt_s``, ``fk_npt``, ``fk_depth_m``; the module's values where absent."""
    p = os.path.join(ref, "reference.json")
    s = {}
    if os.path.isfile(p):
        with open(p) as f:
            s = json.load(f)
    return {"band_hz": tuple(s.get("band_hz", BAND)), "fk_dt_s": float(s.get("fk_dt_s", FK_DT)),
            "fk_npt": int(s.get("fk_npt", FK_NPT)), "fk_depth_m": float(s.get("fk_depth_m", FK_DEPTH))}


def load_source(ref):
    """(time, force (T, 3), moment (T, 3, 3), medium dict) of ``ref/source.json``."""
    with open(os.path.join(ref, "source.json")) as f:
        s = json.load(f)
    t = np.asarray(s["time"], dtype=float)
    force = np.asarray(s["force"], dtype=float)
    m6 = np.asarray(s["moment6"], dtype=float)
    moment = np.zeros((len(t), 3, 3))
    for k, (i, j) in enumerate([(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)]):
        moment[:, i, j] = moment[:, j, i] = m6[:, k]
    return t, force, moment, s["medium"]


def load_stations(ref):
    """[(name, x, y, z)] of ``ref/stations.txt``."""
    out = []
    with open(os.path.join(ref, "stations.txt")) as f:
        for line in f:
            w = line.split("#", 1)[0].split()
            if w:
                out.append((w[0], float(w[2]), float(w[3]), float(w[4])))
    return out


def _times(tr, ref_time):
    return tr.times() + (tr.stats.starttime - ref_time)


def _fk(t, force, moment, medium, stations, depth, cfg=None):
    """pyfk displacement {(station, "E"|"N"|"Z"): (t, u)} for a source at ``depth`` (m)."""
    from . import fk

    cfg = cfg or {"fk_dt_s": FK_DT, "fk_npt": FK_NPT}

    names = [s[0] for s in stations]
    r = [float(np.hypot(s[1], s[2])) for s in stations]
    az = [float(np.degrees(np.arctan2(s[1], s[2]))) for s in stations]
    st = fk.synthetics(fk.half_space(medium["vp"], medium["vs"], medium["rho"]), t, force, moment, r, az,
                       cfg["fk_dt_s"], cfg["fk_npt"], depth, scale=1000.0, station_names=names)
    out = {}
    for tr in st:
        if tr.stats.cosim["quantity"] == "disp":
            out[(tr.stats.station, tr.stats.channel[-1])] = (_times(tr, tr.stats.cosim["reftime"]), tr.data)
    return out


def _extrapolated(t, force, moment, medium, stations, cfg=None):
    """pyfk at depth 0 by first-order Richardson extrapolation from d and 2 d (d = FK_DEPTH
    or the folder's ``fk_depth_m``)."""
    d = (cfg or {}).get("fk_depth_m", FK_DEPTH)
    a = _fk(t, force, moment, medium, stations, d, cfg)
    b = _fk(t, force, moment, medium, stations, 2 * d, cfg)
    return {k: (a[k][0], 2 * a[k][1] - np.interp(a[k][0], b[k][0], b[k][1])) for k in a}


def _lamb(t, force, medium, stations, cfg=None):
    """Lamb's problem: vertical displacement of the vertical force at each receiver."""
    from . import lamb

    cfg = cfg or {"fk_dt_s": FK_DT, "fk_npt": FK_NPT}
    mu = medium["rho"] * medium["vs"] ** 2
    tt = np.arange(cfg["fk_npt"]) * cfg["fk_dt_s"] + t[0]
    fz = np.interp(tt, t, force[:, 2], left=0.0, right=force[-1, 2])
    return {(s[0], "Z"): (tt, lamb.smooth_response(tt - tt[0], float(np.hypot(s[1], s[2])), medium["vp"],
                                                   medium["vs"], mu, fz, n=600)) for s in stations}


def misfit(t, recorded, t_pred, predicted, band=BAND):
    """cc, peak ratio, RMS ratio (recorded / predicted) and time shift (s, recorded later > 0).

    Both are put on the recorded samples and band-passed in ``band``.

    >>> t = np.arange(2000) * 1e-5
    >>> u = np.exp(-((t - 0.01) / 5e-4) ** 2)
    >>> m = misfit(t, 1.1 * u, t, u)
    >>> round(m["cc"], 6), round(m["peak_ratio"], 3), round(m["rms_ratio"], 3), m["shift_s"]
    (1.0, 1.1, 1.1, 0.0)
    """
    dt = t[1] - t[0]
    p = np.interp(t, t_pred, predicted, left=0.0, right=predicted[-1])
    sos = butter(4, list(band), btype="bandpass", fs=1.0 / dt, output="sos")
    a, b = sosfiltfilt(sos, recorded), sosfiltfilt(sos, p)
    norm = np.sqrt(np.dot(a, a) * np.dot(b, b))
    cc = float(np.dot(a, b) / norm) if norm > 0 else 0.0
    n = int(round(MAX_SHIFT / dt))
    lags = range(-n, n + 1)
    best = max(lags, key=lambda k: np.dot(np.roll(a, -k), b))
    return {"cc": cc, "peak_ratio": float(np.max(np.abs(a)) / np.max(np.abs(b))),
            "rms_ratio": float(np.sqrt(np.mean(a * a) / np.mean(b * b))), "shift_s": float(best * dt)}


def compare(ref):
    """Rows of misfits for every recording in ``ref`` against its prediction (module docs)."""
    cfg = settings(ref)
    t, force, moment, medium = load_source(ref)
    stations = load_stations(ref)
    ranges = {s[0]: float(np.hypot(s[1], s[2])) for s in stations}
    # The horizontal force is zero to rounding (1e-16 of F_z) and the writers leave it
    # out, so both SPECFEM runs got F_z alone: one prediction of it serves both.
    fz = force.copy()
    fz[:, :2] = 0.0
    surface_fz = _extrapolated(t, fz, None, medium, stations, cfg)
    preds = {
        "specfem3d_force": surface_fz,
        "specfem3d_cmt": _extrapolated(t, None, moment, medium, stations, cfg),
    }
    if os.path.isfile(os.path.join(ref, "specfem3d_cmt_deep.mseed")):
        preds["specfem3d_cmt_deep"] = _fk(t, None, moment, medium, stations, medium["deep_source_m"], cfg)
    # the 2-D run: radial (SPECFEM2D's X, along +r) from the east and north motion of the
    # same prediction, E sin(az) + N cos(az); the vertical also from Lamb's problem
    preds["specfem2d"] = {}
    for name, x, y, _ in stations:
        az = np.arctan2(x, y)
        (te, ue), (tn, un) = surface_fz[(name, "E")], surface_fz[(name, "N")]
        preds["specfem2d"][(name, "X")] = (te, ue * np.sin(az) + np.interp(te, tn, un) * np.cos(az))
        preds["specfem2d"][(name, "Z")] = surface_fz[(name, "Z")]
    preds["specfem2d_lamb"] = _lamb(t, force, medium, stations, cfg)
    rows = []
    for name, pred in preds.items():
        st = read(os.path.join(ref, f"{name.replace('_lamb', '')}.mseed"))
        for tr in st:
            comp = tr.stats.channel[-1]
            key = (tr.stats.station, comp if name.startswith("specfem2d") else {"X": "E", "Y": "N"}.get(comp, comp))
            if key not in pred:
                continue
            tp, up = pred[key]
            rec = np.asarray(tr.data, dtype=float)
            # components that vanish by symmetry (1e-12 of the others in SPECFEM, 1e-21 in pyfk)
            if np.max(np.abs(up)) < 1e-6 * max(np.max(np.abs(v[1])) for v in pred.values()):
                continue
            m = misfit(_times(tr, DEFAULT_ORIGIN), rec, tp, up, cfg["band_hz"])
            rows.append(dict(m, recording=name, station=tr.stats.station, range_m=ranges[tr.stats.station],
                             component=comp, predicted_by=RECORDINGS[name], band_hz=list(cfg["band_hz"]),
                             dt_s=float(tr.stats.delta)))
    return rows


def format_rows(rows):
    """A Markdown table of :func:`compare`'s rows."""
    out = ["| recording | receiver | range (m) | component | cc | peak ratio | RMS ratio | shift (us) |",
           "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        out.append(f"| {r['recording']} | {r['station']} | {r['range_m']:.3f} | {r['component']} | {r['cc']:.4f} | "
                   f"{r['peak_ratio']:.3f} | {r['rms_ratio']:.3f} | {r['shift_s'] * 1e6:.0f} |")
    return "\n".join(out)


def _version(src):
    """``git describe`` of a SPECFEM source tree or bare repository, or None."""
    if not src:
        return None
    where = [f"--git-dir={src}"] if os.path.isfile(os.path.join(src, "HEAD")) else ["-C", src]
    try:
        return subprocess.run(["git", *where, "describe", "--tags", "--long"], capture_output=True, text=True,
                              check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None


def record(run, ref, wall, bins, srcs, case="quick"):
    """Write ``ref/source.json`` (the source the SPECFEM runs got) and ``ref/provenance.json``."""
    from .specfem_common import RunSource

    src = RunSource(run, "auto", allow_invalid=(case == "quick"))
    with open(os.path.join(ref, "inputs", "s3d", "cosim_processing.json")) as f:
        p3 = json.load(f)
    layer = p3["model"]["layers"][0]
    with open(os.path.join(ref, "source.json"), "w") as f:
        json.dump({"what": "the quick example's /source as the SPECFEM runs got it (moment: "
                           f"{src.moment_choice}); time s, force N, moment6 N m (xx yy zz xy xz yz), frame "
                           "x east, y north, z up",
                   "time": src.time.tolist(), "force": src.force.tolist(), "moment6": src.moment6.tolist(),
                   "medium": {"vp": layer["vp"], "vs": layer["vs"], "rho": layer["rho"],
                              "deep_source_m": 0.04744 if case == "quick" else None}}, f)
        f.write("\n")
    try:
        gfortran = subprocess.run(["gfortran", "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    except (OSError, IndexError):
        gfortran = None
    runs = {}
    for d in ("s3d", "s3d_deep", "s2d"):
        if not os.path.isfile(os.path.join(ref, "inputs", d, "cosim_processing.json")):
            continue
        with open(os.path.join(ref, "inputs", d, "cosim_processing.json")) as f:
            p = json.load(f)
        runs[d] = {"dt_s": p["mesh"]["dt"], "nstep": p["mesh"]["nstep"], "element_size_m": p["mesh"]["element_size"],
                   "wall_s": wall.get(d), "plan": p.get("plan")}
    cosim_commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                                  cwd=os.path.dirname(os.path.abspath(__file__))).stdout.strip()
    prov = {
        "made_by": "specfem/reference/make_reference.sh",
        "source_run": ("examples/avgr_pumice/quick.toml (cosim run), its /source taken with --allow-invalid-source"
                       if case == "quick" else "the main job (scripts/run_default.sh, examples/source/cosim.toml); "
                       "its /source is valid by its own checks"),
        "cosim_commit": cosim_commit,
        "specfem3d": {"version": "SPECFEM3D_Cartesian 4.1.1", "git_describe": _version(srcs.get("3d")),
                      "bin": bins.get("3d"),
                      "build": "./configure FC=gfortran CC=gcc --without-mpi; make xmeshfem3D xgenerate_databases "
                               "xspecfem3D (specfem/build_specfem.sh)"},
        "specfem2d": {"version": "SPECFEM2D 8.1.0", "git_describe": _version(srcs.get("2d")), "bin": bins.get("2d"),
                      "build": "./configure FC=gfortran CC=gcc --without-mpi; make xmeshfem2D xspecfem2D "
                               "(specfem/build_specfem.sh)"},
        "compiler": gfortran,
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, {platform.system()}",
        "runs": runs,
        "inputs": "inputs/<run>/: the Par_file, mesh files, source and STATIONS files SPECFEM read "
                  "(the STF files are left out: they are the resampled source.json)",
        "seismograms": "cosim-py collect --quantity disp, on cosim's time axis (time zero = first contact)",
    }
    with open(os.path.join(ref, "provenance.json"), "w") as f:
        json.dump(prov, f, indent=2, sort_keys=True)
        f.write("\n")


def main(argv=None):
    """``python -m cosim.specfem_reference record RUN REF ... | compare REF [--out FILE]``."""
    p = argparse.ArgumentParser(prog="python -m cosim.specfem_reference")
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("record")
    r.add_argument("run")
    r.add_argument("ref")
    r.add_argument("--wall", action="append", default=[], help="RUN=SECONDS")
    r.add_argument("--case", default="quick", choices=["quick", "default"])
    for k in ("specfem3d-bin", "specfem2d-bin", "specfem3d-src", "specfem2d-src"):
        r.add_argument(f"--{k}")
    c = sub.add_parser("compare")
    c.add_argument("ref")
    c.add_argument("--out")
    a = p.parse_args(argv)
    if a.cmd == "record":
        wall = {w.split("=")[0]: float(w.split("=")[1]) for w in a.wall}
        record(a.run, a.ref, wall, {"3d": a.specfem3d_bin, "2d": a.specfem2d_bin},
               {"3d": a.specfem3d_src, "2d": a.specfem2d_src}, a.case)
        return 0
    rows = compare(a.ref)
    table = format_rows(rows)
    print(table)
    if a.out:
        with open(a.out, "w") as f:
            f.write("# Recorded SPECFEM seismograms against the project's prediction\n\n"
                    f"Written by `python -m cosim.specfem_reference compare`; band "
                    f"{settings(a.ref)['band_hz'][0]:g}-{settings(a.ref)['band_hz'][1]:g} Hz, "
                    "displacement; ratios are SPECFEM / prediction; a positive shift is SPECFEM later.\n"
                    "What predicts each recording: "
                    + "; ".join(f"`{k}`: {v}" for k, v in RECORDINGS.items()) + ".\n\n" + table + "\n")
        with open(os.path.splitext(a.out)[0] + ".json", "w") as f:
            json.dump(rows, f, indent=1)
            f.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
