"""Write ready SPECFEM3D_Cartesian 4.1.1 run folders from a cosim run (``cosim-py specfem3d``).

Layout written under ``OUT``::

    OUT/run_specfem3d.sh            runs each part with mpirun (exit 2 if SPECFEM is missing)
    OUT/README.txt                  what is where, how to run and collect
    OUT/cosim_processing.json       resampling, peaks, DT, NSTEP, time offset, mesh plan
    OUT/cmt/DATA/...                moment-tensor part (USE_FORCE_POINT_SOURCE = .false.)
    OUT/force/DATA/...              force part (USE_FORCE_POINT_SOURCE = .true.)

Each ``DATA/`` has ``Par_file``, ``meshfem3D_files/{Mesh_Par_file, interfaces.dat,
interface_NN.dat}``, ``STATIONS`` and either ``CMTSOLUTION`` or ``FORCESOLUTION`` with
its external time-function files ``stf_*.txt``.  A component zero to rounding (peak at most
``specfem_common.ZERO_RELATIVE`` of the largest of its kind) gets no block (recorded under
``source.zero_to_rounding`` in ``cosim_processing.json``); a part whose components are all zero
is not written.  SPECFEM takes one kind of source a run; the medium is linear, so
the two parts' seismograms add (``cosim-py collect OUT``).

File layouts (docs/specfem.md):

* STF files: ``#`` comment lines, then exactly NSTEP lines of one value (no time
  column), sample i = time step i at DT; the moment (step-like) for a CMT block;
  values / peak.
* CMTSOLUTION block: ``PDE`` line, ``event name:``, ``time shift:``, ``half
  duration:``, ``latorUTM:`` (y, m), ``longorUTM:`` (x, m), ``depth:`` (z, m, with
  USE_SOURCES_RECEIVERS_Z), ``Mrr Mtt Mpp Mrt Mrp Mtp`` (dyne cm), the STF path.
* FORCESOLUTION block: ``FORCE 00n``, ``time shift:``, ``hdurorf0:``, ``latorUTM:``,
  ``longorUTM:``, ``depth:``, ``source time function:``, ``factor force source:``
  (N), ``component dir vect source E:``, ``N:``, ``Z_UP:``, the STF path.
* STATIONS: ``STA NET y x elevation burial`` (burial = z in m).

The STF paths are ``DATA/stf_*.txt``: SPECFEM opens them relative to the folder it
runs in (the part folder), which is where the run script starts it.
"""

import os

import numpy as np

from .specfem_common import (NM_TO_DYNE_CM, SECONDS_PER_ELEMENT_STEP_3D, RunSource, copy_script, fill, format_plan,
                             fortran, load_model, plan, plan_record, read_station_file, read_template,
                             rounding_record, rounding_zeros, run_stations, write_json)

#: (name, index into xx yy zz xy xz yz, sign): SPECFEM3D Cartesian r = z, theta = -y, phi = x
CMT_MAP = [("Mrr", 2, 1.0), ("Mtt", 1, 1.0), ("Mpp", 0, 1.0), ("Mrt", 5, -1.0), ("Mrp", 4, 1.0), ("Mtp", 3, -1.0)]
FORCE_MAP = [("E", 0, (1.0, 0.0, 0.0)), ("N", 1, (0.0, 1.0, 0.0)), ("Z_UP", 2, (0.0, 0.0, 1.0))]


def _stf_text(what, unit, peak, dt, nstep, t0, values):
    lines = [f"# cosim external source time function: {what} / {peak:.6e} {unit}, DT = {dt:e} s, {nstep} steps",
             f"# sample i is time step i; SPECFEM time 0 is cosim time {t0:e} s"]
    lines += [f"{v:.9e}" for v in values]
    return "\n".join(lines) + "\n"


def cmt_blocks(src, dt, nstep, position=(0.0, 0.0, 0.0), event="cosim_impact"):
    """(CMTSOLUTION text, {file name: STF text}, peaks, skipped) for the spherical components that are
    not zero to rounding (``skipped``: {name: peak} of those that are, exact zeros left out)."""
    x, y, z = position
    text, files, peaks = [], {}, {}
    all_peaks = {name: float(np.max(np.abs(src.moment6[:, idx]))) for name, idx, _ in CMT_MAP}
    zero = rounding_zeros(all_peaks)
    skipped = {k: v for k, v in all_peaks.items() if k in zero and v > 0}
    for k, (name, idx, sign) in enumerate(CMT_MAP):
        if name in zero:
            continue
        peak, norm = src.component(sign * src.moment6[:, idx], dt, nstep)
        fname = f"stf_cmt_{name}.txt"
        files[fname] = _stf_text(name, "N m", peak, dt, nstep, src.t0, norm)
        peaks[name] = peak
        text += [f"PDE  2000 01 01 00 00 00.00  {y:.4f} {x:.4f} {z:.4f} 0.0 0.0 {event}",
                 f"event name:       {event}_{name}",
                 "time shift:       0.0000",
                 "half duration:    0.0000",
                 f"latorUTM:         {y:.6f}",
                 f"longorUTM:        {x:.6f}",
                 f"depth:            {z:.6f}"]
        for j, (n2, _, _) in enumerate(CMT_MAP):
            v = peak * NM_TO_DYNE_CM if j == k else 0.0
            text.append(f"{n2 + ':':<4}{v:>22.6e}")
        text.append(f"DATA/{fname}")
    return ("\n".join(text) + "\n") if text else "", files, peaks, skipped


def force_blocks(src, dt, nstep, position=(0.0, 0.0, 0.0)):
    """(FORCESOLUTION text, {file name: STF text}, peaks, skipped) for the force components that are
    not zero to rounding (``skipped``: {F_label: peak} of those that are, exact zeros left out)."""
    x, y, z = position
    text, files, peaks = [], {}, {}
    all_peaks = {f"F_{label}": float(np.max(np.abs(src.force[:, c]))) for label, c, _ in FORCE_MAP}
    zero = rounding_zeros(all_peaks)
    skipped = {k: v for k, v in all_peaks.items() if k in zero and v > 0}
    n = 0
    for label, c, d in FORCE_MAP:
        if f"F_{label}" in zero:
            continue
        peak, norm = src.component(src.force[:, c], dt, nstep)
        n += 1
        fname = f"stf_force_{label}.txt"
        files[fname] = _stf_text(f"F_{label}", "N", peak, dt, nstep, src.t0, norm)
        peaks[f"F_{label}"] = peak
        text += [f"FORCE  {n:03d}",
                 "time shift:     0.0",
                 "hdurorf0:       0.0",
                 f"latorUTM:       {y:.6f}",
                 f"longorUTM:      {x:.6f}",
                 f"depth:          {z:.6f}",
                 "source time function:            0",
                 f"factor force source:             {fortran(peak)}",
                 f"component dir vect source E:     {fortran(d[0])}",
                 f"component dir vect source N:     {fortran(d[1])}",
                 f"component dir vect source Z_UP:  {fortran(d[2])}",
                 f"DATA/{fname}"]
    return ("\n".join(text) + "\n") if text else "", files, peaks, skipped


def stations_text(stations):
    """STATIONS lines ``STA NET y x elevation burial`` (burial = z, m, with USE_SOURCES_RECEIVERS_Z)."""
    return "".join(f"{s} {n} {y:.6f} {x:.6f} 0.0 {z:.6f}\n" for s, n, x, y, z in stations)


def horizontal_elements(p):
    """NEX_XI = NEX_ETA of the box of plan ``p``: 2 half_width / element_size, rounded up to a multiple of nproc."""
    nex = int(np.ceil(2 * p["half_width"] / p["element_size"]))
    return int(np.ceil(nex / p["nproc"]) * p["nproc"])


def mesh_files(layers, p):
    """{relative path: text} of meshfem3D_files/ (Mesh_Par_file, interfaces.dat, interface_NN.dat)."""
    hw, h, depth = p["half_width"], p["element_size"], p["depth"]
    nproc = p["nproc"]
    nex = horizontal_elements(p)
    # layer tops, top to bottom: 0, -t1, -(t1 + t2), ...
    tops, z = [], 0.0
    for L in layers:
        tops.append(z)
        z -= L["thickness"]
    nl = len(layers)
    files = {}
    inter = ["# number of interfaces (the top of each layer, deepest first; the bottom is DEPTH_BLOCK_KM)",
             f" {nl}",
             "# for each: SUPPRESS_UTM_PROJECTION NXI NETA LONG_MIN(x) LAT_MIN(y) SPACING_XI SPACING_ETA, then its file"]
    for k, i in enumerate(reversed(range(nl)), 1):
        name = f"interface_{k:02d}.dat"
        inter.append(f"# interface {k}: top of layer {i + 1} ({layers[i]['what']}), z = {tops[i]:g} m")
        inter.append(f" .true. 2 2 {fortran(-hw)} {fortran(-hw)} {fortran(2 * hw)} {fortran(2 * hw)}")
        inter.append(f" {name}")
        files[f"meshfem3D_files/{name}"] = "".join(f"{tops[i]:.6f}\n" for _ in range(4))
    inter.append("# number of spectral elements in the vertical direction, layer by layer (bottom layer first)")
    inter += [f" {p['nz'][i]}" for i in reversed(range(nl))]
    files["meshfem3D_files/interfaces.dat"] = "\n".join(inter) + "\n"
    mats = "\n".join(f"{i + 1}  {L['rho']:.6g}  {L['vp']:.6g}  {L['vs']:.6g}  {L['qp']:.6g}  {L['qs']:.6g}  0  2"
                     f"    # {L['what']}" for i, L in enumerate(layers))
    regions, zb = [], 1
    for i in reversed(range(nl)):
        regions.append(f"1  {nex}  1  {nex}  {zb}  {zb + p['nz'][i] - 1}  {i + 1}")
        zb += p["nz"][i]
    text = fill(read_template("specfem3d", "Mesh_Par_file.template"), {
        "XMIN": fortran(-hw), "XMAX": fortran(hw), "YMIN": fortran(-hw), "YMAX": fortran(hw),
        "DEPTH_KM": fortran(depth / 1000.0), "DEPTH_M": f"{depth:g}", "ELEMENT_SIZE": f"{h:.4g}",
        "FMAX": f"{p['fmax']:.4g}", "NEX_XI": nex, "NEX_ETA": nex, "NPROC_XI": nproc, "NPROC_ETA": 1,
        "PML_THICKNESS": fortran(3 * h), "NMATERIALS": nl, "MATERIALS": mats,
        "NREGIONS": nl, "REGIONS": "\n".join(regions)}, "Mesh_Par_file.template")
    # Material lines: SPECFEM reads the first 8 numbers; drop the trailing labels to be safe.
    text = "\n".join(line.split("#")[0].rstrip() if line[:1].isdigit() else line for line in text.splitlines()) + "\n"
    files["meshfem3D_files/Mesh_Par_file"] = text
    return files, nex


def write_specfem3d(run, out, model=None, stations=None, moment="auto", nproc=None, position=(0.0, 0.0, 0.0),
                    allow_invalid=False, fmax=None, duration=None, plan_only=False, report=None):
    """Write the SPECFEM3D run folders for ``run`` into ``out``; returns a summary dict.

    :param model: model TOML (default: the run's medium as a homogeneous half-space).
    :param stations: ``NAME NET x y z`` file (default: the run's sensors).
    :param moment: ``auto``, ``full`` or ``surface`` (as ``cosim export --moment``).
    :param fmax: highest frequency (Hz) the mesh must carry; wins over the model file's ``[mesh] fmax``.
    :param duration: record length (s); wins over the model file's ``[mesh] duration``.
    :param plan_only: plan and return ``{"plan": ..., "mesh": ...}``, writing nothing.
    :param report: called with the plan's text before anything is written (e.g. ``print``).
    """
    src = RunSource(run, moment, allow_invalid=allow_invalid)
    name, layers, mesh = load_model(model, run)
    sta = read_station_file(stations) if stations else run_stations(run)
    if not sta:
        raise ValueError(f"{run}: no sensors to use as receivers: give --stations FILE (NAME NET x y z)")
    p = plan(layers, mesh, src, sta, nproc, overrides={"fmax": fmax, "duration": duration}, position=position)
    nex0 = horizontal_elements(p)
    run_plan = plan_record(p, "SPECFEM3D", {"nex": nex0, "ney": nex0, "nz": sum(p["nz"]),
                                            "total": nex0 * nex0 * sum(p["nz"])}, SECONDS_PER_ELEMENT_STEP_3D)
    if report is not None:
        report(format_plan(run_plan))
    if plan_only:
        return {"plan": run_plan, "mesh": p, "plan_only": True}
    dt, nstep = p["dt"], p["nstep"]
    cmt, cmt_files, cmt_peaks, cmt_skipped = cmt_blocks(src, dt, nstep, position)
    force, force_files, force_peaks, force_skipped = force_blocks(src, dt, nstep, position)
    if not cmt and not force:
        raise ValueError(f"{run}: the source is zero (no force, no moment): nothing to run")
    mfiles, nex = mesh_files(layers, p)
    par_t = read_template("specfem3d", "Par_file.template")
    os.makedirs(out, exist_ok=True)
    parts = []
    for part, text, files, use_force, srcname in (("cmt", cmt, cmt_files, ".false.", "CMTSOLUTION"),
                                                  ("force", force, force_files, ".true.", "FORCESOLUTION")):
        if not text:
            continue
        data = os.path.join(out, part, "DATA")
        os.makedirs(os.path.join(data, "meshfem3D_files"), exist_ok=True)
        par = fill(par_t, {
            "RUN_NOTE": f"the {part} part (bash ../run_specfem3d.sh); model: {name}",
            "NPROC": p["nproc"], "NSTEP": nstep, "DT": f"{dt:.6e}",
            "USE_FORCE_POINT_SOURCE": use_force,
            "F0_REFERENCE": f"{src.attrs.get('corner_frequency', p['fmax'] / 4):.6g}"
            if np.isfinite(src.attrs.get("corner_frequency", np.nan)) else f"{p['fmax'] / 4:.6g}",
            "F0_PML": f"{p['fmax'] / 2:.6g}", "NSTEP_INFO": max(1, nstep // 20)}, "Par_file.template")
        outs = {"Par_file": par, srcname: text, "STATIONS": stations_text(sta), **files, **mfiles}
        for rel, t in outs.items():
            with open(os.path.join(data, rel), "w") as f:
                f.write(t)
        parts.append(part)
    copy_script("run_specfem3d.sh", out)
    summary = {
        "code": "SPECFEM3D_Cartesian 4.1.1",
        "parts": parts,
        "model": {"name": name, "layers": layers},
        "mesh": dict(p, nex_xi=nex, nex_eta=nex, nproc_xi=p["nproc"], nproc_eta=1,
                     box_m={"x": [-p["half_width"], p["half_width"]], "y": [-p["half_width"], p["half_width"]],
                            "z": [-p["depth"], 0.0]}),
        "plan": run_plan,
        "source": dict(src.processing(dt, nstep), peaks={**cmt_peaks, **force_peaks},
                       zero_to_rounding=rounding_record({**cmt_skipped, **force_skipped}),
                       cmt_units="dyne cm in CMTSOLUTION (1 N m = 1e7 dyne cm); peaks here in N m",
                       cmt_mapping="Mrr=Mzz Mtt=Myy Mpp=Mxx Mrt=-Myz Mrp=Mxz Mtp=-Mxy"),
        "stations": [{"name": s[0], "network": s[1], "x": s[2], "y": s[3], "z": s[4]} for s in sta],
        # SPECFEM3D with an external STF starts at time 0 = STF sample 1 = cosim time t0
        "time_offset_s": src.t0,
        "time_offset_note": "cosim time = SPECFEM seismogram time + time_offset_s",
    }
    write_json(os.path.join(out, "cosim_processing.json"), summary)
    with open(os.path.join(out, "README.txt"), "w") as f:
        f.write(f"SPECFEM3D_Cartesian 4.1.1 run folders written by cosim-py specfem3d from {src.path}\n"
                f"model: {name}; DT = {dt:e} s, NSTEP = {nstep}; box {2 * p['half_width']:g} x "
                f"{2 * p['half_width']:g} x {p['depth']:g} m, {nex} x {nex} x {sum(p['nz'])} elements.\n"
                f"parts: {', '.join(parts)} (one source kind per SPECFEM run; the seismograms add).\n"
                "run:     bash run_specfem3d.sh\n"
                f"collect: cosim-py collect {out} --out traces.mseed\n"
                "processing: cosim_processing.json; the Par_file keys are commented in place.\n"
                "components zero to rounding, not written: "
                + (", ".join(f"{k} {v:.3e}" for k, v in {**cmt_skipped, **force_skipped}.items()) or "none")
                + "\n" + format_plan(run_plan) + "\n"
                + (f"{src.allowed_invalid}\n" if src.allowed_invalid else ""))
    return summary
