"""Write a ready SPECFEM2D 8.1.0 axisymmetric (AXISYM) run folder from a cosim run (``cosim-py specfem2d``).

Layout written under ``OUT``::

    OUT/run_specfem2d.sh          runs xmeshfem2D and xspecfem2D with mpirun (exit 2 if missing)
    OUT/README.txt, OUT/cosim_processing.json
    OUT/DATA/Par_file             AXISYM, P_SV, xmin = 0, absorbleft = .false., PML, no Stacey
    OUT/DATA/interfaces.dat       flat layer interfaces (bottom first) and elements per layer
    OUT/DATA/SOURCE               one 16-line positional source: the vertical force F_z
    OUT/DATA/stf_Fz.txt           two columns `t value`, exactly NSTEP lines at DT, no header
    OUT/DATA/STATIONS             `name net x z elevation burial`, no # lines

**Only the vertical force goes into an AXISYM run**: SPECFEM2D rejects moment tensors
in axisymmetric mode, and a horizontal force is not axisymmetric.  The moment tensor
and the horizontal forces of the impact source are left out; the writer says so
(returned ``dropped``, printed by the CLI, recorded in ``cosim_processing.json``).
Components zero to rounding (peak at most ``specfem_common.ZERO_RELATIVE`` of the largest of
their kind) are no source at all: they are not in ``dropped`` but in ``zero_to_rounding``.
Use :mod:`cosim.specfem3d` for the whole source.

Time: sample i acts at ``(i - 1) DT - t0`` with ``t0 = 1.2 / f0``; f0 = 1.2 / (10 DT)
(as the Rust exporter), so t0 = 10 DT, and ``cosim time = SPECFEM time + t0 + t_first``
(``time_offset_s`` in ``cosim_processing.json``).  The receivers sit at their range
r = sqrt(x^2 + y^2) from the axis.
"""

import math
import os

import numpy as np

from .specfem_common import (SECONDS_PER_ELEMENT_STEP_2D, RunSource, SpecfemSetupError, copy_script, fill,
                             format_plan, fortran, load_model, plan, plan_record, read_station_file, read_template,
                             rounding_record, rounding_zeros, run_stations, write_json)

#: the order in which SPECFEM2D reads the 16 lines of a SOURCE block
SOURCE_KEYS = ["source_surf", "xs", "zs", "source_type", "time_function_type", "name_of_source_file",
               "burst_band_width", "f0", "tshift", "anglesource", "Mxx", "Mzz", "Mxz", "factor", "vx", "vz"]
NELEM_PML = 3
#: ``factor`` per newton of 3-D point force.  SPECFEM2D's axisymmetric solver integrates
#: its mass and stiffness over ``r dr dz`` without the 2 pi of the revolution and adds the
#: source to that system as given, so it takes a force per radian: a 3-D point force F is
#: ``factor = F / (2 pi)``.  Measured with SPECFEM2D 8.1.0 (``specfem/reference/``): with
#: ``factor = F`` the traces were 6.1-6.4 times the 3-D ones.
AXISYM_FORCE_PER_RADIAN = 1.0 / (2.0 * math.pi)


def source_block(xs, zs, f0, factor, angle, fname):
    vals = {"source_surf": ".false.", "xs": f"{xs:.6f}", "zs": f"{zs:.6f}", "source_type": "1",
            "time_function_type": "8", "name_of_source_file": fname, "burst_band_width": "0.0",
            "f0": f"{f0:.6e}", "tshift": "0.0", "anglesource": f"{angle:.1f}", "Mxx": "0.0", "Mzz": "0.0",
            "Mxz": "0.0", "factor": f"{factor:.6e}", "vx": "0.0", "vz": "0.0"}
    return "".join(f"{k:<32}= {vals[k]}\n" for k in SOURCE_KEYS)


def write_specfem2d(run, out, model=None, stations=None, moment="auto", nproc=None, position=(0.0, 0.0, 0.0),
                    allow_invalid=False, fmax=None, duration=None, plan_only=False, report=None):
    """Write the SPECFEM2D AXISYM run folder for ``run`` into ``out``; returns a summary dict.

    ``fmax``, ``duration``, ``plan_only`` and ``report`` as in :func:`cosim.specfem3d.write_specfem3d`.
    """
    src = RunSource(run, moment, allow_invalid=allow_invalid)
    name, layers, mesh = load_model(model, run)
    sta = read_station_file(stations) if stations else run_stations(run)
    if not sta:
        raise ValueError(f"{run}: no sensors to use as receivers: give --stations FILE (NAME NET x y z)")
    if abs(position[0]) > 0 or abs(position[1]) > 0:
        raise SpecfemSetupError("an AXISYM source must sit on the axis (x = y = 0)")
    p = plan(layers, mesh, src, sta, nproc, pml_elements=NELEM_PML, overrides={"fmax": fmax, "duration": duration},
             position=position)
    dt, nstep, h = p["dt"], p["nstep"], p["element_size"]
    # mesh: x in [0, radius + PML], z in [-(depth + PML), 0]
    radius = p["half_width"]
    nx = int(math.ceil(radius / h)) + NELEM_PML
    xmax = nx * h
    nz = list(p["nz"])
    nz[-1] += NELEM_PML  # PML at the bottom, inside the half-space layer
    run_plan = plan_record(p, "SPECFEM2D (AXISYM)", {"nx": nx, "nz": sum(nz), "total": nx * sum(nz)},
                           SECONDS_PER_ELEMENT_STEP_2D)
    if report is not None:
        report(format_plan(run_plan))
    if plan_only:
        return {"plan": run_plan, "mesh": p, "plan_only": True}
    f0 = 1.2 / (10.0 * dt)
    t0 = 1.2 / f0
    # what the AXISYM run leaves out, apart from what is zero to rounding (no source at all)
    fpeaks = {lab: float(np.max(np.abs(src.force[:, c]))) for lab, c in (("F_x", 0), ("F_y", 1), ("F_z", 2))}
    mpeaks = {lab: float(np.max(np.abs(src.moment6[:, i])))
              for lab, i in zip(("Mxx", "Myy", "Mzz", "Mxy", "Mxz", "Myz"), range(6))}
    zero = rounding_zeros(fpeaks) | rounding_zeros(mpeaks)
    allp = {**fpeaks, **mpeaks}
    rounding = {k: v for k, v in allp.items() if k in zero and v > 0}
    if "F_z" in zero:
        raise ValueError(f"{run}: the vertical force F_z is zero (or zero to rounding): an AXISYM run has no source "
                         "(use cosim-py specfem3d for the moment tensor)")
    peak, norm = src.component(src.force[:, 2], dt, nstep)
    dropped = {k: v for k, v in allp.items() if k != "F_z" and k not in zero}
    data = os.path.join(out, "DATA")
    os.makedirs(data, exist_ok=True)
    # STF: two columns, time ignored by SPECFEM, exactly NSTEP lines, no header (a # line fails)
    t_col = src.t0 + np.arange(nstep) * dt
    stf = "".join(f"{t:.9e} {v:.9e}\n" for t, v in zip(t_col, norm))
    # force = STF * (sin a, -cos a): a = 180 degrees points up (+z); factor = peak F_z / (2 pi):
    # the AXISYM solver takes a force per radian (see AXISYM_FORCE_PER_RADIAN)
    source = source_block(0.0, position[2], f0, peak * AXISYM_FORCE_PER_RADIAN, 180.0, "./DATA/stf_Fz.txt")
    tops, z = [], 0.0
    for L in layers:
        tops.append(z)
        z -= L["thickness"]
    bottom = -(p["depth"] + NELEM_PML * h)
    zs_all = [bottom] + [tops[i] for i in reversed(range(len(layers)))]
    inter = ["# number of interfaces (bottom of the mesh, then the top of each layer, deepest first)",
             f" {len(zs_all)}"]
    for k, zz in enumerate(zs_all, 1):
        inter += [f"# interface {k}: z = {zz:g} m (flat; 2 points)", " 2",
                  f" {fortran(0.0)} {fortran(zz)}", f" {fortran(xmax)} {fortran(zz)}"]
    inter.append("# number of spectral elements in the vertical direction, layer by layer (bottom layer first)")
    inter += [f" {nz[i]}" for i in reversed(range(len(layers)))]
    models = "\n".join(f"{i + 1} 1 {L['rho']:.6g}d0 {L['vp']:.6g}d0 {L['vs']:.6g}d0 0 0 {L['qp']:.6g} {L['qs']:.6g}"
                       " 0 0 0 0 0 0" for i, L in enumerate(layers))
    regions, zb = [], 1
    for i in reversed(range(len(layers))):
        regions.append(f"1 {nx} {zb} {zb + nz[i] - 1} {i + 1}")
        zb += nz[i]
    ranges = [math.hypot(s[2], s[3]) for s in sta]
    if max(ranges) >= radius:
        raise SpecfemSetupError(f"a receiver at range {max(ranges)} m is in or beyond the PML (radius {radius} m)")
    fc = src.attrs.get("corner_frequency", float("nan"))
    par = fill(read_template("specfem2d", "Par_file.template"), {
        "TITLE": f"cosim AXISYM vertical force from {os.path.basename(os.path.dirname(src.path)) or src.path}",
        "NPROC": p["nproc"], "NSTEP": nstep, "DT": f"{dt:.6e}", "F0_REFERENCE": f"{fc if math.isfinite(fc) else p['fmax'] / 4:.6g}",
        "NSOURCES": 1, "NREC": len(sta), "XDEB": f"{min(ranges):.6f}", "XFIN": f"{max(ranges):.6f}",
        "NELEM_PML": NELEM_PML, "NBMODELS": len(layers), "MODELS": models, "XMAX": fortran(xmax),
        "NX": nx, "ELEMENT_SIZE": f"{h:.4g}", "NBREGIONS": len(layers), "REGIONS": "\n".join(regions),
        "NSTEP_INFO": max(1, nstep // 20)}, "specfem2d Par_file.template")
    # STATIONS: name net x z elevation burial; no comment lines (they crash the solver)
    stations_txt = "".join(f"{s[0]} {s[1]} {r:.6f} {s[4]:.6f} 0.0 0.0\n" for s, r in zip(sta, ranges))
    for rel, t in (("Par_file", par), ("SOURCE", source), ("stf_Fz.txt", stf), ("STATIONS", stations_txt),
                   ("interfaces.dat", "\n".join(inter) + "\n")):
        with open(os.path.join(data, rel), "w") as f:
            f.write(t)
    copy_script("run_specfem2d.sh", out)
    unit = lambda k: "N" if k.startswith("F") else "N m"  # noqa: E731
    note = ("AXISYM: only the vertical force F_z is a source in this run; left out (peak |value|): "
            + (", ".join(f"{k} {v:.3e} {unit(k)}" for k, v in dropped.items())
               or "nothing (the source is a vertical force only)")
            + (("; zero to rounding (no source, not written): "
                + ", ".join(f"{k} {v:.3e} {unit(k)}" for k, v in rounding.items())) if rounding else ""))
    summary = {
        "code": "SPECFEM2D 8.1.0 (AXISYM)",
        "model": {"name": name, "layers": layers},
        "mesh": dict(p, nx=nx, xmax_m=xmax, nz_per_layer=nz, nelem_pml=NELEM_PML,
                     box_m={"r": [0.0, xmax], "z": [bottom, 0.0]}),
        "source": dict(src.processing(dt, nstep), peaks={"F_z": peak}, f0_hz=f0, t0_s=t0,
                       kept="F_z (vertical force), source_type 1, anglesource 180 (up), factor = peak N / (2 pi), a force per radian"),
        "dropped": dropped,
        "zero_to_rounding": rounding_record(rounding),
        "plan": run_plan,
        "axisym_note": note,
        "stations": [{"name": s[0], "network": s[1], "r": r, "z": s[4]} for s, r in zip(sta, ranges)],
        "time_offset_s": t0 + src.t0,
        "time_offset_note": "cosim time = SPECFEM seismogram time + time_offset_s (t0 = 1.2/f0 = 10 DT)",
    }
    write_json(os.path.join(out, "cosim_processing.json"), summary)
    with open(os.path.join(out, "README.txt"), "w") as f:
        f.write(f"SPECFEM2D 8.1.0 axisymmetric run written by cosim-py specfem2d from {src.path}\n"
                f"model: {name}; DT = {dt:e} s, NSTEP = {nstep}; r in [0, {xmax:g}] m, "
                f"{nx} x {sum(nz)} elements ({NELEM_PML} PML elements at the right and bottom).\n"
                f"{note}\n"
                f"{format_plan(run_plan)}\n"
                "run:     bash run_specfem2d.sh\n"
                f"collect: cosim-py collect {out}/OUTPUT_FILES --out traces.mseed\n"
                + (f"{src.allowed_invalid}\n" if src.allowed_invalid else ""))
    summary["dropped_note"] = note
    return summary
