"""What the lab source scaled to Mars predicts, against published Mars impacts.

For each published case, ``cosim scale`` scales the lab run's equivalent source
(``RUN/run.h5``, valid by its own checks: ``cosim scale`` refuses it otherwise) to the
case's impactor on the Mars target (``far_field::scaling::ScalingTarget::mars``), once
with the momentum exponent 1 (Wojcicka et al. 2020) and once with the exponent
measured by ``examples/momentum_scaling`` (``--gamma``, optional). The table gives the
predicted seismic moment and crater against the published ones, and their ratio.

    python examples/insight_scale/compare.py RUN --out DIR [--gamma G --gamma-se S]

The published numbers are in ``PUBLISHED`` with their references; where a paper gives a
magnitude, M0 = 10^(1.5 Mw + 9.1) N m (Hanks and Kanamori 1979, M0 in N m).
"""
import argparse
import datetime
import json
import os
import subprocess
import sys
import tempfile

import numpy as np

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))

#: The Mars impact speed used where a paper gives none: the mean 9.6 km/s.
MARS_SPEED = 9600.0


def m0_of_mw(mw):
    return 10 ** (1.5 * mw + 9.1)


#: Published cases: what goes in (impactor mass, or crater diameter, and speed) and
#: what came out (seismic moment as a value or a range, crater diameter).
PUBLISHED = [
    {"case": "Wojcicka 2020, 1 m crater", "crater_m": 1.0, "speed": MARS_SPEED,
     "m0": 1e6, "m0_kind": "lower end of 1e6-1e10 N m for 1-30 m craters",
     "ref": "Wojcicka et al. 2020, JGR Planets 125, e2020JE006540 (iSALE; M0 almost proportional "
            "to momentum, M_h/M_v about 1, seismic efficiency about 1e-6)"},
    {"case": "Wojcicka 2020, 30 m crater", "crater_m": 30.0, "speed": MARS_SPEED,
     "m0": 1e10, "m0_kind": "upper end of 1e6-1e10 N m for 1-30 m craters",
     "ref": "Wojcicka et al. 2020, JGR Planets 125, e2020JE006540"},
    {"case": "Garcia 2022, 10 kg meteoroid", "mass_kg": 10.0, "speed": MARS_SPEED,
     "m0": m0_of_mw(2.0), "m0_kind": "upper bound: magnitudes up to 2.0",
     "crater_pub_m": 12.0, "crater_kind": "craters under 12 m",
     "ref": "Garcia et al. 2022, Nature Geoscience 15, 774-780 (four impacts at 85-290 km, "
            "meteoroids of 10-43 kg)"},
    {"case": "Garcia 2022, 43 kg meteoroid", "mass_kg": 43.0, "speed": MARS_SPEED,
     "m0": m0_of_mw(2.0), "m0_kind": "upper bound: magnitudes up to 2.0",
     "crater_pub_m": 12.0, "crater_kind": "craters under 12 m",
     "ref": "Garcia et al. 2022, Nature Geoscience 15, 774-780"},
    {"case": "Posiolova 2022, S1094b", "crater_m": 150.0, "speed": MARS_SPEED,
     "m0": m0_of_mw(4.0), "m0_kind": "Mw about 4",
     "ref": "Posiolova et al. 2022, Science 378, 412-417 (S1094b, a 150 m crater)"},
]


def cosim_bin():
    p = os.environ.get("COSIM_BIN") or os.path.join(REPO, "target", "release", "cosim")
    if not os.access(p, os.X_OK):
        raise SystemExit(f"{p}: build cosim first (cargo build --release)")
    return p


def scale(run, case, gamma, work):
    """Run cosim scale for one case; returns its scaling.json."""
    out = tempfile.mkdtemp(dir=work)
    target = os.path.join(out, "mars.toml")
    # With a measured exponent: the Mars target with it (the rest as built in).
    args = [cosim_bin(), "scale", run, "--velocity", repr(case["speed"]), "--out", out]
    if "mass_kg" in case:
        args += ["--impactor-mass", repr(case["mass_kg"])]
    else:
        args += ["--crater-diameter", repr(case["crater_m"])]
    if gamma is not None:
        write_mars_target(target, gamma)
        args += ["--target", target]
    r = subprocess.run(args, capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"cosim scale failed for {case['case']}:\n{r.stderr}")
    with open(os.path.join(out, "scaling.json")) as f:
        return json.load(f)


def write_mars_target(path, gamma):
    """The built-in Mars target (as `cosim scale` reports it) with momentum exponent gamma."""
    rho, vp, vs = 1500.0, 300.0, 170.0
    mu = rho * vs * vs
    lam = rho * vp * vp - 2 * mu
    with open(path, "w") as f:
        f.write(f'''name = "mars (momentum exponent {gamma:.3f}, measured)"
gravity = 3.71
impactor_density = 2700.0
momentum_exponent = {gamma!r}
wave_speed_exponent = 1.0
references = ["far_field::scaling::ScalingTarget::mars", "examples/momentum_scaling (measured exponent)"]
[medium]
lambda = {lam!r}
mu = {mu!r}
rho = {rho!r}
[crater]
k1 = 0.24
kr = 1.1
mu = 0.41
nu = 0.4
''')


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", help="lab run folder with a valid /source (the main job's runs/default)")
    ap.add_argument("--out", required=True)
    ap.add_argument("--gamma", type=float, help="measured momentum exponent (examples/momentum_scaling)")
    ap.add_argument("--gamma-se", type=float, default=float("nan"))
    a = ap.parse_args(argv)
    os.makedirs(a.out, exist_ok=True)
    work = tempfile.mkdtemp(prefix="insight_scale_")
    rows = []
    for case in PUBLISHED:
        row = {"case": case["case"], "reference": case["ref"], "published_m0_N_m": case["m0"],
               "published_m0_kind": case["m0_kind"], "speed_m_s": case["speed"]}
        for label, g in (("gamma1", None), ("measured", a.gamma)):
            if label == "measured" and a.gamma is None:
                continue
            s = scale(a.run, case, g, work)
            m0 = s["summary"]["seismic_moment"]
            row[f"{label}_impactor_kg"] = s["impactor"]["mass"]
            row[f"{label}_crater_m"] = s["crater_diameter_m"][1]
            row[f"{label}_m0_N_m"] = m0
            row[f"{label}_ratio"] = m0 / case["m0"]
            row[f"{label}_efficiency"] = s["summary"].get("seismic_efficiency")
            row["lab_crater_m"] = s["crater_diameter_m"][0]
        if "crater_pub_m" in case:
            row["published_crater_m"] = case["crater_pub_m"]
            row["published_crater_kind"] = case["crater_kind"]
        elif "crater_m" in case:
            row["published_crater_m"] = case["crater_m"]
            row["published_crater_kind"] = "given (the impactor is found from it)"
        rows.append(row)
    rec = {"provenance": {"written_by": "examples/insight_scale/compare.py", "lab_run": a.run,
                          "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
                          "measured_gamma": a.gamma, "measured_gamma_se": a.gamma_se,
                          "mars_speed_m_s": MARS_SPEED},
           "rows": rows}
    with open(os.path.join(a.out, "comparison.json"), "w") as f:
        json.dump(rec, f, indent=2)
    hdr = "| case | impactor (kg) | crater (m): scaled / published | M0 published (N m) | M0 scaled, gamma 1 | ratio |"
    sep = "|---|---|---|---|---|---|"
    if a.gamma is not None:
        hdr += f" M0 scaled, gamma {a.gamma:.2f} | ratio |"
        sep += "---|---|"
    lines = [hdr, sep]
    for r in rows:
        line = (f"| {r['case']} | {r['gamma1_impactor_kg']:.3g} | {r['gamma1_crater_m']:.3g} / "
                f"{r.get('published_crater_m', float('nan')):.3g} | {r['published_m0_N_m']:.2e} "
                f"({r['published_m0_kind']}) | {r['gamma1_m0_N_m']:.2e} | {r['gamma1_ratio']:.2g} |")
        if a.gamma is not None:
            line += f" {r['measured_m0_N_m']:.2e} | {r['measured_ratio']:.2g} |"
        lines.append(line)
    with open(os.path.join(a.out, "comparison.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7.5, 4.5), constrained_layout=True)
    y = np.arange(len(rows))
    ax.scatter([r["published_m0_N_m"] for r in rows], y, marker="s", color="k", label="published")
    ax.scatter([r["gamma1_m0_N_m"] for r in rows], y, marker="o", label="scaled, momentum exponent 1")
    if a.gamma is not None:
        ax.scatter([r["measured_m0_N_m"] for r in rows], y, marker="^", label=f"scaled, measured exponent {a.gamma:.2f}")
    ax.set_xscale("log")
    ax.set_yticks(y)
    ax.set_yticklabels([r["case"] for r in rows], fontsize=8)
    ax.set_xlabel("seismic moment $M_0$ (N m)")
    ax.grid(True, which="both", axis="x", alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Lab source scaled to Mars against published impacts")
    fig.savefig(os.path.join(a.out, "comparison.png"), dpi=150)
    print("\n".join(lines))


if __name__ == "__main__":
    sys.exit(main())
