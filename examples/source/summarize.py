"""Summarize source-case runs into a reference folder.

For each run folder (``run.h5`` with ``/source``) records the source's figures and
verdict, the run's config keys that differ between the runs (where the elastic far
region begins, gravity) and the impact's outcome; writes ``OUT/summary.json`` (with
provenance), ``OUT/sensitivity.md``, ``OUT/sensitivity.png`` (M0 against where the
elastic region begins) and copies the first run's ``source.png``.

    python examples/source/summarize.py --out examples/source/reference runs/source_case/main ...
"""
import argparse
import datetime
import json
import os
import shutil
import subprocess
import sys
import tomllib

import h5py
import numpy as np


def text(v):
    v = v[()] if hasattr(v, "shape") and v.shape == () else v
    return v.decode() if isinstance(v, bytes) else str(v)


def num(attrs, k):
    if k not in attrs:
        return float("nan")
    return float(np.asarray(attrs[k]).reshape(-1)[0])


def read(path):
    with h5py.File(os.path.join(path, "run.h5"), "r") as f:
        cfg = tomllib.loads(text(f.attrs["config"]))
        root = {k: num(f.attrs, k) for k in ("bead_depth", "crater_depth", "beta", "ejecta_share")}
        g = f["source"]
        a = g.attrs
        row = {
            "run": path,
            "elastic_beyond_m": cfg["target"].get("continuum_beyond"),
            "gravity": cfg["gravity"]["enabled"],
            "domain_m": cfg["mesh"]["radius"],
            "record_s": cfg["time"]["end"],
            "surfaces_m": cfg["coupling"]["radii"],
            "chosen_surface": text(a["coupling_surface"]),
            "coupling_radius_m": num(a, "coupling_radius"),
            "radius_spread": [float(x) for x in np.asarray(a["radius_spread"])] if "radius_spread" in a else [],
            "seismic_moment_N_m": num(a, "seismic_moment"),
            "corner_frequency_hz": num(a, "corner_frequency"),
            "seismic_efficiency": num(a, "seismic_efficiency"),
            "surface_energy_J": num(a, "surface_energy"),
            "momentum_ratio": num(a, "momentum_ratio"),
            "horizontal_over_vertical": num(a, "horizontal_over_vertical"),
            "band_hz": [num(a, "band_low_hz"), num(a, "band_high_hz")],
            "valid": int(num(a, "valid")) == 1,
            "validity": text(a["validity"]) if "validity" in a else "",
            "impact": root,
        }
    return row


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("runs", nargs="+")
    a = ap.parse_args(argv)
    rows = [read(r) for r in a.runs]
    os.makedirs(a.out, exist_ok=True)
    commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                            cwd=os.path.dirname(os.path.abspath(__file__))).stdout.strip()
    rec = {"provenance": {"written_by": "examples/source/summarize.py (from examples/source/run.sh)",
                          "commit": commit,
                          "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
                          "base_config": "examples/source/cosim.toml",
                          "machine": "2-core laptop-class machine, release build"},
           "runs": rows}
    with open(os.path.join(a.out, "summary.json"), "w") as f:
        json.dump(rec, f, indent=2)
    lines = ["| elastic beyond (m) | gravity | surfaces (m) | chosen | M0 (N m) | fc (Hz) | efficiency | "
             "momentum ratio | M_h/M_v | band (Hz) | beta | valid |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in sorted(rows, key=lambda r: (not r["gravity"], r["elastic_beyond_m"] or 0)):
        lines.append(f"| {r['elastic_beyond_m']} | {'yes' if r['gravity'] else 'no'} | "
                     f"{', '.join(f'{x:.2f}' for x in r['surfaces_m'])} | {r['chosen_surface']} | "
                     f"{r['seismic_moment_N_m']:.3g} | {r['corner_frequency_hz']:.3g} | "
                     f"{r['seismic_efficiency']:.2e} | {r['momentum_ratio']:.2f} | "
                     f"{r['horizontal_over_vertical']:.2f} | {r['band_hz'][0]:.0f}-{r['band_hz'][1]:.1f} | "
                     f"{r['impact']['beta']:.3f} | {'yes' if r['valid'] else 'NO'} |")
    with open(os.path.join(a.out, "sensitivity.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    shutil.copy(os.path.join(a.runs[0], "source.png"), os.path.join(a.out, "source.png"))
    if len(rows) > 1:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
        for grav, mk, lab in ((True, "o-", "with gravity"), (False, "s--", "without gravity")):
            pts = sorted((r["elastic_beyond_m"], r["seismic_moment_N_m"]) for r in rows if r["gravity"] == grav)
            if pts:
                ax.plot(*zip(*pts), mk, label=lab)
        ax.set_xlabel("elastic outer continuum beyond (m)")
        ax.set_ylabel("seismic moment $M_0$ (N m)")
        ax.set_title("Source case: M0 against where the heap turns elastic")
        ax.grid(True, alpha=0.3)
        ax.legend()
        fig.savefig(os.path.join(a.out, "sensitivity.png"), dpi=150)
    print("\n".join(lines))


if __name__ == "__main__":
    sys.exit(main())
