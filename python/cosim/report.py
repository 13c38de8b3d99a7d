"""A report a user can read first: ``RUN/report.md`` and its figures.

``cosim-py report RUN [--out DIR]`` reads a run folder that ``cosim run`` wrote
(``RUN/run.h5`` from the near field; ``RUN/far.h5`` with ``/source`` from the
far field when it ran; layouts in docs/run_file.md) and writes, into ``DIR``
(default ``RUN``):

``report.md``
    in this order: what ran and the headline numbers (impact outcome, energy
    error, equivalent source) in small tables, then the figures below, each
    with one line saying what it shows, then the checks the far stage
    recorded.  Whatever the run folder lacks (no ``far.h5``, no sensors, an
    older file without the impact-outcome attributes) is said in the report.
``report_waveforms.png``
    record section of the vertical velocity of every sensor, normalised, its
    peak written beside it; sensors on the vertical axis below the impact
    point and those off the axis (the shallow radial line) in two panels.
``report_peak_pressure.png``
    peak pressure against distance from the impact point (log-log): every
    target element (``/peak``) and every sensor, the elastic limit ``P_el``
    and the coupling surfaces.
``report_energy.png``
    the energy ledger (``/energy``) and the relative energy error.
``report_source.png``
    force and moment-tensor time functions of ``/source`` and their rate
    spectra (log-log), the valid band shaded (only when the far field ran).

Every file is written to a temporary name in ``DIR`` and renamed, the figures
first and ``report.md`` last, so a ``report.md`` that exists is complete and
its figures are there.  The PNGs carry no date or software version, so a rerun
on the same run folder gives the same bytes.  A missing or unreadable
``run.h5`` is an error (:class:`cosim.runfile.RunFileError`) naming the file.

>>> import os, tempfile
>>> from cosim.testing import write_synthetic_run
>>> d = tempfile.mkdtemp()
>>> write_synthetic_run(os.path.join(d, "run.h5"), n=100)
>>> out = write_report(d)
>>> os.path.basename(out["report"]), [os.path.basename(p) for p in out["figures"]]
('report.md', ['report_waveforms.png', 'report_peak_pressure.png', 'report_source.png'])
>>> for m in out["missing"]:
...     print(m)
energy ledger (/energy)
per-element peak pressure (/peak)
run statistics (root attribute `stats`)
impact outcome (bead_depth, crater_depth, crater_radius, beta, ejecta_share)
far.h5 (the far field did not write its file; /source read from run.h5)
>>> "**Missing from this run folder:** energy ledger (/energy)" in open(out["report"]).read()
True
"""

import hashlib
import json
import math
import os
import tempfile
import tomllib

import h5py
import numpy as np

from .runfile import DEFAULT_ORIGIN, RunFileError, _attrs, _open, read_run, read_source, source_arrays

#: the figures, in the report's order
FIGURES = ("report_waveforms.png", "report_peak_pressure.png", "report_energy.png", "report_source.png")
#: resolution of the PNGs
DPI = 180
#: PNG metadata: no ``Software`` entry (matplotlib's version), and matplotlib writes no date
PNG_METADATA = {"Software": None}
#: m: a sensor within this horizontal range of the impact point is on the vertical axis
AXIS_TOLERANCE = 1e-3
#: the impact-outcome root attributes of run.h5 (near_field/src/impact_outcome.rs)
OUTCOME = ("bead_depth", "crater_depth", "crater_radius", "beta", "ejecta_share")
#: /energy terms: (dataset, legend label, line style); ``total`` last
ENERGY_TERMS = [
    ("kinetic", "kinetic", "-"),
    ("internal", "internal (stress work)", "-"),
    ("viscous", "bulk viscosity", "-"),
    ("contact", "contact", "-"),
    ("friction_dissipated", "friction (part of contact)", ":"),
    ("debris_dissipated", "debris contacts' loss (part of contact)", ":"),
    ("dashpot_dissipated", "absorbing walls (dashpots)", "-"),
    ("gravity_work", "gravity work", "--"),
    ("total", "total", "-"),
]
#: the terms of the energy error's scale (near_field/src/energy.rs, ``Energy::scale``)
_SCALE_TERMS = ("kinetic", "internal", "viscous", "contact", "dashpot_dissipated", "gravity_work")
#: line styles, so that components that coincide (Mxx and Myy of an axisymmetric source) both show
_LS = ["-", "--", "-.", ":", (0, (5, 1, 1, 1)), (0, (1, 1))]
_MOMENT = [("Mxx", 0, 0), ("Myy", 1, 1), ("Mzz", 2, 2), ("Mxy", 0, 1), ("Mxz", 0, 2), ("Myz", 1, 2)]


# --------------------------------------------------------------------------- helpers


def fmt(v, digits=4):
    """A number for the report: ``digits`` significant digits, ``n/a`` for None or NaN.

    >>> fmt(0.0415610087), fmt(77.815085), fmt(3.1137e-05), fmt(float("nan")), fmt(None)
    ('0.04156', '77.82', '3.114e-05', 'n/a', 'n/a')
    >>> fmt(float("inf")), fmt(0.0), fmt(1000.0, 3), fmt(2528.4, 3), fmt(-1.5e-7)
    ('inf', '0', '1000', '2530', '-1.5e-07')
    """
    if v is None:
        return "n/a"
    v = float(v)
    if math.isnan(v):
        return "n/a"
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    s = f"{v:.{digits}g}"
    if "e" in s and 1e-3 <= abs(v) < 1e6:
        r = float(s)
        s = f"{r:.{max(0, digits - 1 - math.floor(math.log10(abs(r))))}f}"
    return s


def _cell(text):
    """Text for a markdown table cell: pipes escaped, lines joined.

    >>> _cell("a | b\\nc")
    'a \\\\| b c'
    """
    return " ".join(str(text).split("\n")).replace("|", "\\|")


def _table(rows, head=("quantity", "value", "from")):
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(_cell(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


def _atomic(path, write):
    """Call ``write(tmp)`` for a temporary name beside ``path``, then rename it to ``path``."""
    d = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=d, prefix="." + os.path.basename(path) + ".", suffix=".partial")
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
    return path


def relative_energy_error(energy):
    """The energy error at each sample of ``/energy``: the drift of ``total`` from its
    first value over the largest single term at that sample, as the near field
    computes it (``near_field/src/energy.rs``).

    >>> e = {"total": np.array([10.0, 10.1, 9.9]), "kinetic": np.array([10.0, 5.0, 1.0]),
    ...      "internal": np.array([0.0, 5.1, 8.9])}
    >>> [round(float(x), 4) for x in relative_energy_error(e)]
    [0.0, 0.0196, -0.0112]
    """
    total = np.asarray(energy["total"], dtype=float)
    scale = np.zeros_like(total)
    for k in _SCALE_TERMS:
        if k in energy:
            scale = np.maximum(scale, np.abs(np.asarray(energy[k], dtype=float)))
    return (total - total[0]) / np.maximum(scale, 1e-300)


def rate_spectrum(values, dt):
    """Frequencies (Hz) and amplitude spectrum of the rate of ``values`` (one column
    per component), computed as the far stage does (``far_field/src/processing.rs``):
    the central-difference rate, zero-padded to a power of two at least twice the
    length, ``|FFT| dt``, with the difference's response ``sin(x)/x`` undone (at
    most 2x).  At low frequency the spectrum of a step is its final value.

    >>> f, a = rate_spectrum(np.r_[np.zeros(8), np.ones(8)], 1e-3)
    >>> a.shape, float(f[1]), round(float(a[0, 0]), 12)
    ((17, 1), 31.25, 1.0)
    """
    v = np.asarray(values, dtype=float)
    if v.ndim == 1:
        v = v[:, None]
    rate = np.gradient(v, dt, axis=0) if v.shape[0] > 1 else np.zeros_like(v)
    n = max(2, 1 << int(math.ceil(math.log2(max(2 * v.shape[0], 2)))))
    amp = np.abs(np.fft.rfft(rate, n=n, axis=0)) * dt
    freq = np.fft.rfftfreq(n, dt)
    x = 2 * np.pi * freq * dt
    resp = np.ones_like(x)
    resp[x > 0] = np.sin(x[x > 0]) / x[x > 0]
    return freq, amp / np.maximum(resp, 0.5)[:, None]


def split_sensors(positions, tol=AXIS_TOLERANCE):
    """Split sensor names into those on the vertical axis below the impact point
    (horizontal range within ``tol``), shallowest first, and the others, nearest
    (distance from the impact point) first.

    >>> split_sensors({"V10": (0, 0, -0.1), "V05": (0, 0, -0.05), "H20": (0.19, 0.05, -0.03),
    ...                "H10": (0.1, 0.03, -0.03)})
    (['V05', 'V10'], ['H10', 'H20'])
    """
    axis, off = [], []
    for name, p in positions.items():
        (axis if math.hypot(p[0], p[1]) <= tol else off).append(name)
    axis.sort(key=lambda n: (-positions[n][2], n))
    off.sort(key=lambda n: (float(np.linalg.norm(positions[n])), n))
    return axis, off


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


_STYLE = {
    "font.size": 9, "axes.titlesize": 9.5, "axes.labelsize": 9, "legend.fontsize": 7.5,
    "xtick.labelsize": 8, "ytick.labelsize": 8, "axes.grid": True, "grid.alpha": 0.3,
    "grid.linewidth": 0.5, "lines.linewidth": 1.0, "savefig.dpi": DPI, "figure.dpi": 100,
    "svg.hashsalt": "cosim", "path.simplify": True,
}


def _save(fig, path):
    plt = _plt()

    def write(tmp):
        fig.savefig(tmp, format="png", dpi=DPI, metadata=PNG_METADATA, bbox_inches="tight", pad_inches=0.05)

    try:
        _atomic(path, write)
    finally:
        plt.close(fig)
    return path


def _ms(t):
    return np.asarray(t, dtype=float) * 1e3


# --------------------------------------------------------------------------- reading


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


# --------------------------------------------------------------------------- figures


def plot_waveforms(st, path):
    """Record section of the vertical velocity of every sensor in ``st`` (a
    :func:`~cosim.runfile.read_run` Stream) into ``path``; returns the caption."""
    plt = _plt()
    z = {tr.stats.cosim["sensor"]: tr for tr in st
         if tr.stats.cosim["quantity"] == "vel" and tr.stats.channel.endswith("Z")}
    pos = {n: (tr.stats.coordinates["x"], tr.stats.coordinates["y"], tr.stats.coordinates["z"])
           for n, tr in z.items()}
    axis, off = split_sensors(pos)
    panels = [(names, title) for names, title in (
        (axis, "on the vertical axis below the impact point, by depth"),
        (off, "off the axis (shallow radial line and others), by distance")) if names]
    n = max(len(p[0]) for p in panels)
    with plt.rc_context(_STYLE):
        fig, axes = plt.subplots(1, len(panels), figsize=(5.6 * len(panels), 1.2 + 0.42 * max(n, 3)),
                                 squeeze=False, sharex=True)
        for ax, (names, title) in zip(axes[0], panels):
            labels, peaks = [], []
            for i, name in enumerate(names):
                tr = z[name]
                t = _ms(tr.times() + (tr.stats.starttime - DEFAULT_ORIGIN))
                peak = float(np.max(np.abs(tr.data))) if tr.stats.npts else 0.0
                y = -i + (0.45 * tr.data / peak if peak > 0 else 0.0 * tr.data)
                ax.plot(t, y, color="k", lw=0.7)
                peaks.append(f"{peak:.3g}")
                x, yy, zz = pos[name]
                labels.append(f"{name}  z = {zz:.2f} m" if name in axis else
                              f"{name}  r = {math.hypot(x, yy):.2f} m, z = {zz:.2f} m")
            ticks = -np.arange(len(names))
            lim = (-len(names) + 0.4, 0.6)
            ax.set_yticks(ticks)
            ax.set_yticklabels(labels)
            ax.set_ylim(*lim)
            ax.grid(axis="y", alpha=0.0)
            right = ax.twinx()
            right.set_ylim(*lim)
            right.set_yticks(ticks)
            right.set_yticklabels(peaks)
            right.set_ylabel("peak |$v_z$| (m/s)")
            right.grid(False)
            ax.set_xlabel("time after first contact (ms)")
            ax.set_title(title)
        axes[0][0].set_xlim(left=0.0)
        fig.suptitle("Vertical velocity $v_z$ (z up), each trace normalised to its own peak", fontsize=10)
        fig.tight_layout()
        _save(fig, path)
    return (f"Vertical velocity of all {len(z)} sensors against time, each normalised to its own peak "
            "(written beside it, m/s): on the vertical axis below the impact point (left) and off it (right).")


def plot_peak_pressure(peak, sensors, p_el, coupling, path):
    """Peak pressure against distance from the impact point (log-log); returns the caption."""
    plt = _plt()
    what = []
    with plt.rc_context(_STYLE):
        fig, ax = plt.subplots(figsize=(7.0, 4.8))
        ymax, ymin = 0.0, np.inf
        if peak is not None:
            r, p = peak["distance"], peak["pressure"]
            ok = np.isfinite(r) & np.isfinite(p) & (r > 0) & (p > 0)
            ax.scatter(r[ok], p[ok], s=2.0, c="0.62", alpha=0.45, linewidths=0, rasterized=True,
                       label=f"target elements (/peak, {int(ok.sum())} of {r.size} with p > 0)")
            if ok.sum() > 1:
                edges = np.geomspace(r[ok].min(), r[ok].max() * (1 + 1e-9), 31)
                idx = np.digitize(r[ok], edges) - 1
                rc, pm = [], []
                for b in range(len(edges) - 1):
                    sel = idx == b
                    if sel.any():
                        rc.append(math.sqrt(edges[b] * edges[b + 1]))
                        pm.append(float(p[ok][sel].max()))
                ax.plot(rc, pm, "k-", lw=1.3, label="largest in each distance bin")
                ymax, ymin = max(ymax, float(p[ok].max())), min(ymin, float(p[ok].min()))
            what.append("every target element's largest pressure (/peak)")
        if sensors is not None:
            prs = [tr for tr in sensors if tr.stats.cosim["quantity"] == "pressure"]
            if prs:
                c = np.array([[tr.stats.coordinates[k] for k in "xyz"] for tr in prs])
                r = np.linalg.norm(c, axis=1)
                pk = np.array([float(np.max(tr.data)) for tr in prs])
                inc = np.array([float(np.max(tr.data - tr.data[0])) for tr in prs])
                ok = (r > 0) & (pk > 0)
                ax.plot(r[ok], pk[ok], "o", ms=4.5, color="C0", label="sensors: peak pressure")
                ok2 = (r > 0) & (inc > 0)
                ax.plot(r[ok2], inc[ok2], "o", ms=4.5, mfc="none", color="C1",
                        label="sensors: peak rise above the value at t = 0")
                if ok.any():
                    ymax, ymin = max(ymax, float(pk[ok].max())), min(ymin, float(pk[ok].min()))
                if ok2.any():
                    ymin = min(ymin, float(inc[ok2].min()))
                what.append("the sensors' pressure peaks")
        if p_el is not None and p_el > 0:
            ax.axhline(p_el, color="C3", ls="--", lw=1.2, label=f"elastic limit $P_{{el}}$ = {fmt(p_el)} Pa (target.p_el)")
            what.append("the elastic limit P_el")
        for i, (name, rad) in enumerate(coupling):
            ax.axvline(rad, color="C2", ls=":", lw=1.0,
                       label="coupling surfaces (" + ", ".join(n for n, _ in coupling) + ")" if i == 0 else None)
        ax.set_xscale("log")
        ax.set_yscale("log")
        if np.isfinite(ymin) and ymax > 0:
            ax.set_ylim(max(ymin, ymax * 1e-7) / 2, ymax * 3)
        ax.set_xlabel("distance from the impact point (m)")
        ax.set_ylabel("peak pressure (Pa, compression positive)")
        ax.set_title("Peak pressure against distance (the total, with any lithostatic part)")
        ax.legend(loc="lower left", framealpha=0.9)
        fig.tight_layout()
        _save(fig, path)
    return ("Peak pressure against distance from the impact point, log-log: " + ", ".join(what) + ".")


def plot_energy(energy, stats, path):
    """The energy ledger and the relative energy error; returns (caption, max |error|)."""
    plt = _plt()
    t = _ms(energy["time"])
    err = relative_energy_error(energy)
    # what an impact does spans decades of time: a log time axis, from the first sample after t = 0
    pos = t > 0
    if pos.sum() >= 2:
        t, err = t[pos], err[pos]
        energy = {k: np.asarray(v)[pos] for k, v in energy.items()}
    else:
        pos = None
    with plt.rc_context(_STYLE):
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(9.0, 6.0), sharex=True,
                                     gridspec_kw={"height_ratios": [2.2, 1.0]})
        shown = []
        for i, (k, label, ls) in enumerate(ENERGY_TERMS):
            if k not in energy:
                continue
            if k == "total":
                a1.plot(t, energy[k], color="k", lw=1.8, label="total (the balance)")
            else:
                a1.plot(t, energy[k], ls=ls, color=f"C{i}", label=label)
            shown.append(k)
        a1.set_ylabel("energy (J, of the sector)")
        a1.set_title("Energy ledger (/energy)")
        a1.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), framealpha=0.9)
        m = float(np.max(np.abs(err))) if err.size else float("nan")
        a2.plot(t, err, color="C3", label=f"(total - total at t = 0) / largest term; max |error| {m:.2e}")
        rec = stats.get("max_energy_error")
        if rec is not None:
            a2.axhline(rec, color="0.3", ls="--", lw=0.9,
                       label=f"largest recorded by the near field (after step 10): {float(rec):.2e}")
        a2.axhline(0.0, color="0.5", lw=0.6)
        a2.set_ylabel("relative energy error")
        a2.set_xlabel("time after first contact (ms" + (", log scale)" if pos is not None else ")"))
        a2.ticklabel_format(axis="y", style="sci", scilimits=(-2, 2))
        a2.legend(loc="best", framealpha=0.9)
        if pos is not None:
            a2.set_xscale("log")
            a2.set_xlim(t[0], t[-1])
        fig.tight_layout()
        _save(fig, path)
    return ("Energy ledger over time (" + ", ".join(shown) + ") and, below, the relative energy error"
            + (", on a log time axis." if pos is not None else ".")), m


def _nonzero(cols, names):
    """Split the columns of ``cols`` into the non-zero ones (``[(name, column)]``) and the names
    of those that are zero to round-off (below 1e-9 of the largest)."""
    scale = float(np.max(np.abs(cols))) if cols.size else 0.0
    keep, zero = [], []
    for j, n in enumerate(names):
        if scale > 0 and np.max(np.abs(cols[:, j])) > 1e-9 * scale:
            keep.append((n, cols[:, j]))
        else:
            zero.append(n)
    return keep, zero


def plot_source(src, path):
    """Force and moment time functions of ``/source`` and their rate spectra; returns the caption."""
    plt = _plt()
    a = src["attrs"]
    t = np.asarray(src["time"], dtype=float)
    dt = float((t[-1] - t[0]) / (len(t) - 1))
    force = src["force"]
    moment = np.stack([src["moment"][:, i, j] for _, i, j in _MOMENT], axis=1)
    fkeep, fzero = _nonzero(force, ["Fx", "Fy", "Fz"])
    mkeep, mzero = _nonzero(moment, [n for n, _, _ in _MOMENT])
    lo, hi = a.get("band_low_hz"), a.get("band_high_hz")
    fc = a.get("corner_frequency")
    with plt.rc_context(_STYLE):
        fig, axes = plt.subplots(2, 2, figsize=(11.0, 7.4))
        for ax, keep, zero, unit, title in ((axes[0][0], fkeep, fzero, "N", "Force F(t)"),
                                            (axes[0][1], mkeep, mzero, "N m", "Moment tensor M(t)")):
            for k, (n, v) in enumerate(keep):
                ax.plot(_ms(t), v, color=f"C{k}", ls=_LS[k % len(_LS)], label=n)
            ax.axhline(0.0, color="0.5", lw=0.6)
            ax.set_xlabel("time after first contact (ms)")
            ax.set_ylabel(f"{title.split()[0].lower()} ({unit})")
            ax.set_title(title + " (x east, y north, z up)")
            ax.set_xlim(_ms(t[0]), _ms(t[-1]))
            if keep:
                ax.legend(loc="best", framealpha=0.9,
                          title=("zero: " + ", ".join(zero)) if zero else None, title_fontsize=7.5)
            else:
                ax.text(0.5, 0.5, "all components zero", transform=ax.transAxes, ha="center", va="center")
        for ax, keep, unit, title in ((axes[1][0], fkeep, "N", "Force-rate spectrum |F'(f)|"),
                                      (axes[1][1], mkeep, "N m", "Moment-rate spectrum |M'(f)|")):
            top = 0.0
            if keep:
                f, amp = rate_spectrum(np.stack([v for _, v in keep], axis=1), dt)
                for k, (n, _) in enumerate(keep):
                    ax.loglog(f[1:], amp[1:, k], color=f"C{k}", ls=_LS[k % len(_LS)], label=n)
                top = float(np.max(amp[1:])) if amp.shape[0] > 1 else 0.0
                marks = [x for x in (lo, hi, fc) if x is not None and np.isfinite(x) and 0 < x < f[-1]]
                ax.set_xlim(min([f[1]] + [x / 2 for x in marks]), f[-1])
            if lo is not None and hi is not None and np.isfinite(lo) and np.isfinite(hi):
                if hi > lo:
                    left = lo if lo > 0 else (1.0 / (2 * len(t) * dt) / 4)
                    ax.axvspan(left, hi, color="C2", alpha=0.15,
                               label=f"valid band {fmt(lo, 3)} to {fmt(hi, 3)} Hz")
                else:
                    ax.axvline(hi, color="C3", ls="--", lw=0.9, label=f"point source holds below {fmt(hi, 3)} Hz")
                    ax.axvline(lo, color="C3", ls="-.", lw=0.9, label=f"record resolves above {fmt(lo, 3)} Hz")
                    title += " (no valid band)"
            if fc is not None and np.isfinite(fc) and fc > 0:
                ax.axvline(fc, color="0.25", ls=":", lw=1.0, label=f"corner frequency {fmt(fc, 3)} Hz")
            if top > 0:
                ax.set_ylim(top * 1e-6, top * 3)
            ax.set_xlabel("frequency (Hz)")
            ax.set_ylabel(f"amplitude ({unit})")
            ax.set_title(title)
            ax.legend(loc="lower left", framealpha=0.9)
        surf = a.get("coupling_surface")
        rad = a.get("coupling_radius")
        fig.suptitle(f"Equivalent source (/source of {src['file']}"
                     + (f", surface {surf}, R = {fmt(rad, 3)} m" if surf else "") + ")", fontsize=10)
        fig.tight_layout()
        _save(fig, path)
    band = (f"the valid band {fmt(lo, 3)} to {fmt(hi, 3)} Hz shaded" if lo is not None and hi is not None
            and hi > lo else "no valid band (its two limits marked)")
    return ("Equivalent force and moment-tensor time functions (top) and their rate spectra, log-log (bottom), "
            f"{band}.")


# --------------------------------------------------------------------------- the report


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
