"""Command-line entry points: ``cosim-compare`` and ``cosim-py``."""

import argparse
import os
import sys


def compare_main(argv=None):
    """``cosim-compare A B [--out DIR]``: compare two sets of traces."""
    p = argparse.ArgumentParser(prog="cosim-compare", description=(
        "Compare traces A against the reference B (matched by station, quantity and channel code or "
        "orientation; SPECFEM's X, Y, Z meet the run's E, N, Z; the quantity comes from the file "
        "(run.h5, .semd/.semv/.sema/.semp, units in a MiniSEED .xml side file or SAC), never from a "
        "channel letter): "
        "cross-correlation maximum and lag, gain, relative L2, envelope and phase misfits. "
        "A and B: run.h5 or a run folder, SPECFEM OUTPUT_FILES or .sem? files, SU, MiniSEED, SAC, "
        "a folder or a quoted glob."))
    p.add_argument("a")
    p.add_argument("b")
    p.add_argument("--out", help="folder for table.txt, table.csv and PNG overlays")
    p.add_argument("--freqmin", type=float)
    p.add_argument("--freqmax", type=float)
    p.add_argument("--quantity", action="append",
                   help="acc, vel, disp, pressure: read from run files and SPECFEM folders (repeat for "
                        "several; default all)")
    args = p.parse_args(argv)
    import warnings

    from .compare import compare_streams, format_table, match, write_csv
    from .readers import read_any

    q = tuple(args.quantity) if args.quantity else ("acc", "vel", "disp", "pressure")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            st_a, st_b = read_any(args.a, q), read_any(args.b, q)
            pairs = match(st_a, st_b)
            rows = compare_streams(st_a, st_b, freqmin=args.freqmin, freqmax=args.freqmax)
        except ValueError as err:
            print(f"cosim-compare: error: {err}", file=sys.stderr)
            return 2
        finally:
            for msg in dict.fromkeys(str(w.message) for w in caught):
                print(f"cosim-compare: warning: {msg}", file=sys.stderr)
    table = format_table(rows)
    print(table)
    if args.out:
        from .plots import overlay
        from .compare import common_grid

        os.makedirs(args.out, exist_ok=True)
        with open(os.path.join(args.out, "table.txt"), "w") as f:
            f.write(table + "\n")
        write_csv(rows, os.path.join(args.out, "table.csv"))
        for (a, b), row in zip(pairs, rows):
            a2, b2 = common_grid(a, b, args.freqmin, args.freqmax)
            overlay(a2, b2, os.path.join(args.out, f"{a.stats.station}.{a.stats.channel}.png"),
                    args.a, args.b, row=row)
    return 0


def _position(text):
    """``"x,y,z"`` (m) as a tuple of three floats; ValueError naming the option otherwise."""
    try:
        v = tuple(float(x) for x in text.split(","))
    except ValueError:
        v = ()
    if len(v) != 3:
        raise ValueError(f"--position {text!r}: expected three numbers x,y,z in m")
    return v


def main(argv=None):
    """``cosim-py specfem3d|specfem2d|collect|pointcheck|mars|report ...``."""
    p = argparse.ArgumentParser(prog="cosim-py", description="cosim's Python tools")
    sub = p.add_subparsers(dest="cmd", required=True)
    s3 = sub.add_parser("specfem3d", help="write SPECFEM3D_Cartesian run folders (DATA/, run script) from a run")
    s2 = sub.add_parser("specfem2d", help="write a SPECFEM2D axisymmetric run folder (DATA/, run script) from a run")
    for sp in (s3, s2):
        sp.add_argument("run", help="run folder or run.h5 with /source")
        sp.add_argument("--out", required=True, help="folder to write (created)")
        sp.add_argument("--model", help="model TOML: [[layer]] thickness vp vs rho (default: the run's medium "
                        "as a homogeneous half-space; examples in specfem/models/)")
        sp.add_argument("--stations", help="receivers, lines `NAME NET x y z` in m (default: the run's sensors)")
        sp.add_argument("--moment", choices=["auto", "full", "surface"], default="auto",
                        help="moment tensor carried (as cosim export --moment)")
        sp.add_argument("--nproc", type=int, help="MPI processes (default 1 or [mesh] nproc)")
        sp.add_argument("--allow-invalid-source", action="store_true",
                        help="take a source that failed its own checks anyway (recorded in README.txt and "
                             "cosim_processing.json)")
        sp.add_argument("--fmax", type=float, help="highest frequency (Hz) the mesh must carry; sets the element "
                        "size min vs / fmax (default: [mesh] fmax, else 2 x the source's corner frequency; wins "
                        "over the model file)")
        sp.add_argument("--duration", type=float, help="record length, s (default: [mesh] duration, else the "
                        "source duration + 1.5 x the farthest receiver distance / min vs; wins over the model file)")
        sp.add_argument("--position", default="0,0,0",
                        help="source position x,y,z in m (x east, y north, z up; default 0,0,0, the impact "
                             "point on the surface; SPECFEM2D: on the axis, x = y = 0)")
        sp.add_argument("--plan-only", action="store_true",
                        help="print the plan (elements, DT, NSTEP, record, estimated run time) and write nothing")
    co = sub.add_parser("collect", help="SPECFEM OUTPUT_FILES (parts summed) to MiniSEED, one quantity a call")
    co.add_argument("paths", nargs="+", help="OUTPUT_FILES folders, or the folder cosim-py specfem3d|2d wrote")
    co.add_argument("--out", default="specfem.mseed", help="MiniSEED file (a StationXML side file is written too)")
    co.add_argument("--quantity", choices=["disp", "vel", "acc", "pressure"],
                    help="seismograms to collect: disp (.semd), vel (.semv), acc (.sema) or pressure (.semp); "
                         "default: the one quantity the folders hold (refused, naming them, when they hold "
                         "several). Different quantities are never added")
    pc = sub.add_parser("pointcheck", help="point-source synthetics against the run's own sensors")
    pc.add_argument("run")
    pc.add_argument("--out", default="pointcheck")
    pc.add_argument("--freqmax", type=float)
    pc.add_argument("--components", default="ENZ")
    pc.add_argument("--max-depth-ratio", type=float, default=0.01,
                    help="compare sensors with depth <= ratio x range (synthetics are at the surface)")
    ma = sub.add_parser("mars", help="Mars-scaled source through a layered Mars crust, 10-300 km")
    ma.add_argument("--run", help="run folder whose /source is already Mars-scaled (default: stand-in)")
    ma.add_argument("--model", help="crust TOML (default: cosim/data/mars_crust.toml)")
    ma.add_argument("--mw", type=float, default=2.0)
    ma.add_argument("--distances", default="10,30,85,150,290", help="km, comma separated")
    ma.add_argument("--dt", type=float, default=0.05)
    ma.add_argument("--npt", type=int, default=4096)
    ma.add_argument("--out", default="mars")
    rp = sub.add_parser("report", help="RUN/report.md with figures: what ran, impact outcome, energy, source, checks")
    rp.add_argument("run", help="run folder that `cosim run` wrote (run.h5, and far.h5 when the far field ran)")
    rp.add_argument("--out", help="folder for report.md and its PNGs (default: the run folder)")
    args = p.parse_args(argv)
    try:
        if args.cmd == "report":
            from .report import write_report
            r = write_report(args.run, args.out)
            print(f"wrote {r['report']} and {len(r['figures'])} figures: "
                  + ", ".join(os.path.basename(f) for f in r["figures"]))
            for m in r["missing"]:
                print(f"missing: {m}")
        elif args.cmd in ("specfem3d", "specfem2d"):
            if args.cmd == "specfem3d":
                from .specfem3d import write_specfem3d as write
            else:
                from .specfem2d import write_specfem2d as write
            s = write(args.run, args.out, model=args.model, stations=args.stations,
                      moment=args.moment, nproc=args.nproc, position=_position(args.position),
                      allow_invalid=args.allow_invalid_source, fmax=args.fmax,
                      duration=args.duration, plan_only=args.plan_only, report=print)
            if args.plan_only:
                print("(--plan-only: nothing written)")
                return 0
            m = s["mesh"]
            if args.cmd == "specfem3d":
                print(f"SPECFEM3D run folders in {args.out}/: parts {', '.join(s['parts'])}; DT = {m['dt']:e} s, "
                      f"NSTEP = {m['nstep']}, {m['nex_xi']} x {m['nex_eta']} x {sum(m['nz'])} elements; "
                      f"moment: {s['source']['moment_choice']}")
            else:
                print(f"SPECFEM2D AXISYM run folder in {args.out}/: DT = {m['dt']:e} s, NSTEP = {m['nstep']}, "
                      f"{m['nx']} x {sum(m['nz_per_layer'])} elements")
                print(s["axisym_note"])
            print(f"run: bash {args.out}/run_{args.cmd}.sh; then: cosim-py collect {args.out}")
        elif args.cmd == "collect":
            from .specfem_io import collect_output_files
            from .writers import write_mseed
            st = collect_output_files(args.paths, quantity=args.quantity)
            d = os.path.dirname(args.out)
            if d:
                os.makedirs(d, exist_ok=True)
            write_mseed(st, args.out)
            print(st.__str__(extended=True))
            print(f"(written to {args.out} and {args.out}.xml)")
        elif args.cmd == "pointcheck":
            from .compare import format_table
            from .pointcheck import point_check
            rows, _ = point_check(args.run, components=args.components, freqmax=args.freqmax, out=args.out,
                                  max_depth_ratio=args.max_depth_ratio)
            print(format_table(rows))
            print(f"(written to {args.out}/)")
        elif args.cmd == "mars":
            from .mars import DEFAULT_MODEL, mars_synthetics
            from .plots import record_section
            from .writers import write_mseed
            src = None
            if args.run:
                from .runfile import read_source, source_arrays
                src = source_arrays(read_source(args.run))
            d = [float(x) for x in args.distances.split(",")]
            st = mars_synthetics(d, args.model or DEFAULT_MODEL, src, args.dt, args.npt, mw=args.mw)
            os.makedirs(args.out, exist_ok=True)
            write_mseed(st, os.path.join(args.out, "mars.mseed"))
            record_section(st.select(channel="?HZ"), os.path.join(args.out, "mars_vertical.png"),
                           "Mars: vertical velocity")
            print(st.__str__(extended=True))
            print(f"(written to {args.out}/)")
    except (ValueError, RuntimeError, OSError) as err:
        print(f"cosim-py {args.cmd}: error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
