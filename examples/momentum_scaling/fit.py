"""Fit the seismic moment of the momentum-scaling runs against the impactor.

Reads ``OUT/<case>/run.h5`` (``/source``: ``seismic_moment``, ``impactor_mass``,
``impactor_velocity``, ``surface_energy``, ``valid``) for every case folder, and fits by
least squares in log space:

- ``log M0 = c + a log m + b log v``: momentum scaling means ``a = b``, energy scaling
  ``b = 2 a``;
- ``log M0 = c + g log p`` (``p = m v``) and ``log M0 = c + e log E`` (``E = m v^2 / 2``),
  each with its standard error and residual scatter.

Writes ``OUT/fit.json`` (numbers, per-run table, provenance), ``OUT/fit.md`` and
``OUT/scaling.png``. A run whose source is not valid by its own checks is refused
unless ``--allow-invalid`` (then it is marked in every output).

    python examples/momentum_scaling/fit.py runs/momentum_scaling
"""
import argparse
import datetime
import json
import os
import subprocess
import sys

import h5py
import numpy as np


def read_case(path):
    with h5py.File(os.path.join(path, "run.h5"), "r") as f:
        if "source" not in f:
            raise SystemExit(f"{path}/run.h5: no /source (did the far stage run?)")
        g = f["source"]
        a = {k: g.attrs[k] for k in g.attrs}
    num = lambda k: float(np.asarray(a.get(k, np.nan)).reshape(-1)[0])  # noqa: E731
    valid = int(np.asarray(a.get("valid", 0)).reshape(-1)[0]) == 1
    return {
        "case": os.path.basename(path),
        "mass_kg": num("impactor_mass"),
        "velocity_m_s": num("impactor_velocity"),
        "seismic_moment_N_m": num("seismic_moment"),
        "surface_energy_J": num("surface_energy"),
        "seismic_efficiency": num("seismic_efficiency"),
        "band_hz": [num("band_low_hz"), num("band_high_hz")],
        "valid": valid,
    }


def lstsq(x, y):
    """Coefficients, standard errors and rms residual of y = X c (X with a column of ones)."""
    X = np.column_stack([np.ones(len(y))] + list(x))
    c, *_ = np.linalg.lstsq(X, y, rcond=None)
    r = y - X @ c
    dof = len(y) - X.shape[1]
    s2 = float(r @ r) / dof if dof > 0 else float("nan")
    cov = s2 * np.linalg.inv(X.T @ X)
    return c, np.sqrt(np.diag(cov)), float(np.sqrt(np.mean(r * r))), dof


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out")
    ap.add_argument("--allow-invalid", action="store_true")
    a = ap.parse_args(argv)
    cases = sorted(d for d in os.listdir(a.out) if os.path.isfile(os.path.join(a.out, d, "run.h5")))
    rows = [read_case(os.path.join(a.out, d)) for d in cases]
    if len(rows) < 4:
        raise SystemExit(f"{a.out}: {len(rows)} runs; the fit needs at least 4")
    bad = [r["case"] for r in rows if not r["valid"]]
    if bad and not a.allow_invalid:
        raise SystemExit(f"sources not valid by their own checks: {', '.join(bad)} (give --allow-invalid)")
    m = np.array([r["mass_kg"] for r in rows])
    v = np.array([r["velocity_m_s"] for r in rows])
    M0 = np.array([r["seismic_moment_N_m"] for r in rows])
    p, E = m * v, 0.5 * m * v * v
    lm, lv, lM = np.log10(m), np.log10(v), np.log10(M0)
    (c2, se2, rms2, dof2) = lstsq([lm, lv], lM)
    (cp, sep, rmsp, dofp) = lstsq([np.log10(p)], lM)
    (ce, see, rmse, dofe) = lstsq([np.log10(E)], lM)
    fit = {
        "mass_and_speed": {"a_mass": c2[1], "a_mass_se": se2[1], "b_speed": c2[2], "b_speed_se": se2[2],
                           "rms_log10": rms2, "dof": dof2,
                           "reading": "momentum scaling: a = b; energy scaling: b = 2 a"},
        "momentum": {"exponent": cp[1], "se": sep[1], "rms_log10": rmsp, "dof": dofp},
        "energy": {"exponent": ce[1], "se": see[1], "rms_log10": rmse, "dof": dofe},
        "wojcicka_2020": "iSALE, small Mars impacts: M0 almost proportional to momentum (exponent about 1)",
    }
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                                cwd=os.path.dirname(os.path.abspath(__file__))).stdout.strip()
    except OSError:
        commit = ""
    record = {
        "provenance": {"written_by": "examples/momentum_scaling/fit.py", "commit": commit,
                       "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
                       "base_config": "examples/source/cosim.toml", "runs": a.out,
                       "invalid_sources_allowed": bad},
        "runs": rows,
        "fit": fit,
    }
    with open(os.path.join(a.out, "fit.json"), "w") as f:
        json.dump(record, f, indent=2)
    lines = ["| case | m (kg) | v (m/s) | p (N s) | E (J) | M0 (N m) | efficiency | band (Hz) | valid |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r, pi, Ei in zip(rows, p, E):
        lines.append(f"| {r['case']} | {r['mass_kg']:.3e} | {r['velocity_m_s']:.0f} | {pi:.3e} | {Ei:.1f} | "
                     f"{r['seismic_moment_N_m']:.3g} | {r['seismic_efficiency']:.2e} | "
                     f"{r['band_hz'][0]:.0f}-{r['band_hz'][1]:.1f} | {'yes' if r['valid'] else 'NO'} |")
    lines += ["",
              f"- M0 ∝ m^a v^b: a = {c2[1]:.3f} ± {se2[1]:.3f}, b = {c2[2]:.3f} ± {se2[2]:.3f} "
              f"(rms {rms2:.3f} in log10, {dof2} dof); momentum scaling needs a = b, energy scaling b = 2a",
              f"- M0 ∝ p^g: g = {cp[1]:.3f} ± {sep[1]:.3f} (rms {rmsp:.3f})",
              f"- M0 ∝ E^e: e = {ce[1]:.3f} ± {see[1]:.3f} (rms {rmse:.3f})",
              "- Wojcicka et al. 2020 (iSALE, Mars): M0 almost proportional to momentum"]
    if bad:
        lines.append(f"- NOT VALID sources taken on with --allow-invalid: {', '.join(bad)}")
    with open(os.path.join(a.out, "fit.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 2, figsize=(10, 4.2), constrained_layout=True)
    from matplotlib.ticker import NullFormatter
    for axis, x, c, se, lab in ((ax[0], p, cp, sep[1], "momentum $p = m v$ (N s)"),
                                (ax[1], E, ce, see[1], "kinetic energy $E$ (J)")):
        for mass in sorted(set(m)):
            k = m == mass
            axis.loglog(x[k], M0[k], "o", label=f"bead {mass * 1e3:.3f} g")
        xs = np.geomspace(x.min() / 1.2, x.max() * 1.2, 50)
        axis.loglog(xs, 10 ** (c[0] + c[1] * np.log10(xs)), "k-",
                    label=f"fit: exponent {c[1]:.2f} ± {se:.2f}")
        axis.xaxis.set_minor_formatter(NullFormatter())
        axis.set_xlabel(lab)
        axis.set_ylabel("seismic moment $M_0$ (N m)")
        axis.grid(True, which="both", alpha=0.3)
        axis.legend(fontsize=8)
    ax[0].set_title("M0 against momentum")
    ax[1].set_title("M0 against energy")
    if bad:
        fig.suptitle("INCLUDES SOURCES NOT VALID BY THEIR OWN CHECKS", color="red")
    fig.savefig(os.path.join(a.out, "scaling.png"), dpi=150)
    print("\n".join(lines))


if __name__ == "__main__":
    sys.exit(main())
