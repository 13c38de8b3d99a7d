"""``report.md``: what ran, the summary tables, the figures with their captions,
and the checks; written after its figures, atomically."""

import hashlib
import json
import os

from .atomic import _atomic
from .constants import FIGURES, OUTCOME
from .figures import plot_energy, plot_peak_pressure, plot_source, plot_waveforms
from .numbers import _table, fmt
from .reading import load_run


def _what_ran(r):
    a, cfg, st = r["attrs"], r["config"], r["stats"]
    lines = []
    if r["config_text"] is not None:
        h = hashlib.sha256(r["config_text"].encode()).hexdigest()[:16]
        name = a.get("config_name")
        lines.append(f"- config: {('`' + name + '`, ') if name else 'not named in run.h5; '}"
                     f"SHA-256 of the recorded config `{h}` (first 16 hex digits); the full TOML is run.h5's "
                     "root attribute `config`")
    imp, tgt, mesh, tm = (cfg.get(k, {}) for k in ("impactor", "target", "mesh", "time"))
    if imp:
        lines.append(f"- impact: {imp.get('model', '?')} bead of radius {fmt(imp.get('radius'))} m, "
                     f"density {fmt(imp.get('density'))} kg/m^3, at {fmt(imp.get('velocity'))} m/s "
                     f"(mass {fmt(a.get('impactor_mass'))} kg)")
    if tgt or mesh:
        grav = cfg.get("gravity", {})
        lines.append(f"- target: {tgt.get('mode', '?')} heap, density {fmt(tgt.get('density'))} kg/m^3, "
                     f"P_el {fmt(tgt.get('p_el'))} Pa; domain radius {fmt(mesh.get('radius'))} m, depth "
                     f"{fmt(mesh.get('depth'))} m, sector {fmt(mesh.get('angle_deg'))} deg; walls "
                     f"{cfg.get('boundary', {}).get('walls', '?')}; gravity "
                     f"{'on' if grav.get('enabled') else 'off'}")
    if tm:
        cr = cfg.get("coupling", {}).get("radii")
        lines.append(f"- record: {fmt(tm.get('end'))} s after first contact; {len(cfg.get('sensor', []))} "
                     f"sensors; coupling radii {', '.join(fmt(x) for x in cr) if cr else 'none'} m")
    done = a.get("complete")
    status = ("complete (" + a.get("stop_reason", "reached time.end") + ")" if done == 1.0 else
              "STOPPED EARLY: " + a.get("stop_reason", "no stop_reason recorded") if done == 0.0 else
              "completion not recorded")
    size = ""
    if st:
        size = (f"; {st.get('n_elements', '?')} elements, {st.get('steps', '?')} steps, time loop "
                f"{fmt(st.get('wall_s'), 3)} s")
        pre = st.get("preload") or {}
        if pre.get("enabled"):
            size += f"; gravity preload `{pre.get('hash', '?')}`" + (" (from the cache)" if pre.get("from_cache") else "")
    lines.append(f"- near field: {status}{size}")
    ver = a.get("cosim_version", "?")
    fv = a.get("format_version")
    lines.append(f"- written by cosim {ver}" + (f", run-file format {int(fv)}" if fv is not None else "")
                 + (f", created {a['created']}" if "created" in a else ""))
    return lines

def _outcome_rows(r):
    a, out = r["attrs"], (r["stats"].get("outcome") or {})
    rows = []
    if all(k in a for k in OUTCOME):
        where = "run.h5"
        get = a.get
    elif all(k in out for k in OUTCOME):
        where = "run.h5 stats.outcome"
        get = out.get
    else:
        return None
    rows.append(("bead depth (lowest point below the surface, at the end)", f"{fmt(get('bead_depth'))} m",
                 f"{where} `bead_depth`"))
    if "bead_depth_max" in out:
        rows.append(("bead depth, largest", f"{fmt(out['bead_depth_max'])} m", "run.h5 stats.outcome `bead_depth_max`"))
    rows.append(("crater depth", f"{fmt(get('crater_depth'))} m", f"{where} `crater_depth`"))
    rows.append(("crater radius (at the surface)", f"{fmt(get('crater_radius'))} m", f"{where} `crater_radius`"))
    rows.append(("momentum multiplication beta", fmt(get("beta")), f"{where} `beta`"))
    rows.append(("ejecta share of the target's momentum", fmt(get("ejecta_share")), f"{where} `ejecta_share`"))
    return rows

def _source_rows(src):
    a = src["attrs"]
    f = src["file"]
    rows = []

    def row(label, key, unit=""):
        if key in a:
            rows.append((label, fmt(a[key]) + (f" {unit}" if unit else ""), f"{f} /source `{key}`"))

    if "coupling_surface" in a:
        rows.append(("coupling surface, radius", f"{a['coupling_surface']}, {fmt(a.get('coupling_radius'))} m",
                     f"{f} /source `coupling_surface`, `coupling_radius`"))
    row("seismic moment M0", "seismic_moment", "N m")
    row("peak scalar moment", "peak_scalar_moment", "N m")
    if "corner_frequency" in a:
        sig = a.get("corner_frequency_sigma")
        rows.append(("corner frequency (Brune fit)", f"{fmt(a['corner_frequency'])} Hz"
                     + (f" (sigma {fmt(sig)} Hz)" if sig is not None else ""), f"{f} /source `corner_frequency`"))
    if "band_low_hz" in a and "band_high_hz" in a:
        lo, hi = a["band_low_hz"], a["band_high_hz"]
        rows.append(("valid band", f"{fmt(lo)} to {fmt(hi)} Hz" + ("" if hi > lo else " (empty: no valid band)"),
                     f"{f} /source `band_low_hz`, `band_high_hz`"))
    row("seismic efficiency", "seismic_efficiency")
    row("M_h / M_v", "horizontal_over_vertical")
    row("momentum ratio -impulse_z / (m v)", "momentum_ratio")
    row("radiated energy", "radiated_energy", "J")
    if "valid" in a:
        ok = a["valid"] == 1.0
        failed = []
        try:
            failed = [c["name"] for c in json.loads(a.get("validity_json", "{}")).get("checks", []) if not c["passed"]]
        except (ValueError, KeyError, TypeError, AttributeError):
            pass
        verdict = ("valid by its own checks" if ok else "NOT valid by its own checks"
                   + (f" (failed: {', '.join(failed)})" if failed else "")
                   + "; `cosim export` and `cosim scale` refuse it unless --allow-invalid-source")
        rows.append(("validity", verdict, f"{f} /source `valid`"))
    else:
        rows.append(("validity", "not recorded", f"{f} /source (no `valid`)"))
    if a.get("allowed_invalid"):
        rows.append(("allowed invalid", a["allowed_invalid"], f"{f} /source `allowed_invalid`"))
    if "incomplete" not in a:
        rows.append(("completeness", "cut short: no `incomplete` attribute (written last)", f"{f} /source"))
    elif a["incomplete"] == 1.0:
        rows.append(("completeness", "INCOMPLETE: the coupling data ended early", f"{f} /source `incomplete`"))
    return rows

def _checks(r):
    src = r["source"]
    lines = []
    a = src["attrs"] if src else {}
    data = None
    if src and a.get("validity_json"):
        try:
            data = json.loads(a["validity_json"])
        except ValueError:
            data = None
    if data is not None:
        for c in data.get("checks", []):
            lines.append(f"- **{c.get('name', '?')}: {'passed' if c.get('passed') else 'FAILED'}**: {c.get('detail', '')}")
        for c in data.get("premises", []):
            lines.append(f"- premise {c.get('name', '?')}: {'holds' if c.get('passed') else 'exceeded'}: "
                         f"{c.get('detail', '')}")
    elif src and a.get("validity"):
        lines += [f"- {ln}" for ln in a["validity"].splitlines() if ln.strip()]
    elif src:
        lines.append("- the far stage recorded no checks in /source (`validity`, `validity_json`)")
    else:
        lines.append("- no checks: the far field did not run (no /source)")
    raw = src["arrays"] if src else {}
    if "radii" in raw and "radius_spread" in raw:
        pairs = ", ".join(f"{fmt(x, 3)} m: {fmt(s, 3)}" for x, s in zip(raw["radii"], raw["radius_spread"]))
        lines.append(f"- radius spread by coupling radius (tolerance {fmt(a.get('radius_invariance_tolerance'), 3)}): "
                     f"{pairs}")
    if src and a.get("band") and not any(a["band"] in ln for ln in lines):
        lines.append(f"- band: {a['band']}")
    if src and a.get("warnings", "").strip():
        lines.append("- warnings of the far stage:")
        lines += [f"  - {w}" for w in a["warnings"].splitlines() if w.strip()]
    return lines

def write_report(run, out=None):
    """Write ``report.md`` and its figures for the run folder ``run`` into ``out``
    (default: the run folder).  Returns ``{"report": path, "figures": [paths],
    "missing": [what the run folder lacks]}``."""
    r = load_run(run)
    out = os.path.abspath(out) if out else r["dir"]
    os.makedirs(out, exist_ok=True)
    a, cfg = r["attrs"], r["config"]
    figures, sections = [], {}

    def figure(name, draw):
        path = os.path.join(out, name)
        caption = draw(path)
        figures.append(path)
        return f"![{name}]({name})\n\n*{caption}*"

    # 2. waveforms
    if r["sensors"] is not None:
        sections["waveforms"] = figure("report_waveforms.png", lambda p: plot_waveforms(r["sensors"], p))
    else:
        sections["waveforms"] = "No waveforms: the run file records no sensors (/sensors)."
    # 3. peak pressure
    p_el = cfg.get("target", {}).get("p_el")
    if r["peak"] is not None or r["sensors"] is not None:
        sections["peak"] = figure("report_peak_pressure.png",
                                  lambda p: plot_peak_pressure(r["peak"], r["sensors"], p_el, r["coupling"], p))
        if p_el is None:
            sections["peak"] += "\n\nP_el is not drawn: the run file records no `target.p_el`."
    else:
        sections["peak"] = "No peak-pressure figure: the run file has neither /peak nor sensors."
    # 4. energy
    err_max = None
    if r["energy"] is not None:
        box = {}

        def draw(p):
            cap, box["m"] = plot_energy(r["energy"], r["stats"], p)
            return cap

        sections["energy"] = figure("report_energy.png", draw)
        err_max = box["m"]
    else:
        sections["energy"] = "No energy figure: the run file has no /energy."
    # 5. source
    src = r["source"]
    if src is not None:
        sections["source"] = figure("report_source.png", lambda p: plot_source(src, p))
        sp = os.path.join(r["dir"], "source.png")
        if os.path.exists(sp):
            link = "source.png" if os.path.dirname(sp) == out else sp
            sections["source"] += f"\n\nThe far stage's own plot of the source: [source.png]({link})."
    else:
        sections["source"] = ("The far field did not run: there is no far.h5 and run.h5 has no /source, "
                              "so there is no equivalent source, and no source figure.")

    # 1. header
    name = os.path.basename(r["dir"].rstrip(os.sep))
    md = [f"# Run report: {name}", "",
          f"Run folder `{r['dir']}`; read from `{os.path.basename(r['run'])}`"
          + (f" and `{src['file']}`" if src and src["file"] != os.path.basename(r["run"]) else "")
          + " by `cosim-py report`.", ""]
    md += _what_ran(r)
    if r["missing"]:
        md += ["", "**Missing from this run folder:** " + "; ".join(r["missing"]) + "."]
    for n in r["notes"]:
        md += ["", f"Note: {n}."]
    md += ["", "## Summary", "", "### Impact outcome", ""]
    rows = _outcome_rows(r)
    md.append(_table(rows) if rows else "The impact outcome is not recorded in run.h5 (no `bead_depth`, "
              "`crater_depth`, `crater_radius`, `beta`, `ejecta_share` attributes, no `stats.outcome`: a file "
              "from before the near field wrote them).")
    md += ["", "### Energy error", ""]
    erows = []
    if "max_energy_error" in r["stats"]:
        erows.append(("largest relative energy error (after step 10)", fmt(r["stats"]["max_energy_error"]),
                      "run.h5 stats `max_energy_error`"))
    if err_max is not None:
        erows.append(("largest relative energy error at the /energy samples (from t = 0)", fmt(err_max),
                      "run.h5 /energy"))
    md.append(_table(erows) if erows else "No energy error recorded (no `stats.max_energy_error`, no /energy).")
    md += ["", "### Equivalent source", ""]
    md.append(_table(_source_rows(src)) if src else "The far field did not run: no equivalent source.")
    md += ["", "## Waveforms", "", sections["waveforms"], "", "## Peak pressure", "", sections["peak"],
           "", "## Energy", "", sections["energy"], "", "## Source", "", sections["source"],
           "", "## Checks", ""]
    done = a.get("complete")
    if done is not None:
        md.append(f"- **near field: {'complete' if done == 1.0 else 'STOPPED EARLY'}**: "
                  f"{a.get('stop_reason', 'no stop_reason recorded')}")
    md += _checks(r)
    text = "\n".join(md) + "\n"

    report = os.path.join(out, "report.md")

    def write(tmp):
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)

    _atomic(report, write)
    # figures of an earlier report that this one does not show
    for stale in FIGURES:
        p = os.path.join(out, stale)
        if p not in figures and os.path.exists(p):
            os.remove(p)
    return {"report": report, "figures": figures, "missing": list(r["missing"])}
