"""The report's figures, drawn by matplotlib: record section, peak pressure
against range, energy ledger, source time functions and their spectra."""

import math

import numpy as np

from ..runfile import DEFAULT_ORIGIN
from .atomic import _atomic
from .constants import DPI, ENERGY_TERMS, PNG_METADATA, _LS, _MOMENT
from .numbers import _ms, fmt, rate_spectrum, relative_energy_error, split_sensors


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
