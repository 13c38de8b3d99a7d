"""Compare two sets of traces: simulation against simulation or against measurement.

For each pair (matched by station, quantity and component, see :func:`match`), both traces
are put on one time grid (the overlap of the two, at the lower of the two
sampling rates, optionally band-passed) and compared by

``cc`` and ``lag``
    maximum of the normalised cross-correlation and the delay of A relative to
    B (s, positive when A arrives later), refined below one sample by a
    parabola through the peak;
``gain``
    least-squares amplitude of A relative to B after removing the lag;
``l2``
    relative L2 misfit ``||A - B|| / ||B||`` (B is the reference), without
    removing the lag;
``envelope`` and ``phase``
    obspy's time-frequency envelope and phase misfits (single-valued, global norm) (Kristekova et al.
    2006, 2009; :func:`obspy.signal.tf_misfit.em` / ``pm``; the goodness-of-fit forms eg/pg map these to 0-10), B the reference.

Matching
    Traces meet when they are at the same station and hold the same quantity
    (``disp``, ``vel``, ``acc``, ``pressure``), and have the same channel code
    or else the same orientation.  The quantity is the recorded one,
    ``stats.cosim["quantity"]`` (run files, SPECFEM files by their suffix
    ``.semd``/``.semv``/``.sema``/``.semp``, :func:`cosim.specfem_io.collect_output_files`),
    or else the one ``stats.units`` names (``M``, ``M/S``, ``M/S**2``, ``PA``:
    MiniSEED with its StationXML side file, SAC); it is never read from a
    channel letter (the ``X`` of SPECFEM's ``BXZ`` is no displacement).  A
    trace of A and one of B left unpaired at one station and orientation
    (their quantities differ, or cannot be told) are refused
    (:class:`ValueError` naming both and their quantities); two with the same
    station and channel code whose quantity cannot be told are paired, with a
    warning.
Orientation
    The frame is cosim's: x east, y north, z up; the run's channels end in
    ``E``, ``N``, ``Z`` (:mod:`cosim.codes`).  SPECFEM's ``X``, ``Y``, ``Z``
    are matched as ``E``, ``N``, ``Z`` (:data:`ORIENTATION_ALIASES`):
    SPECFEM3D_Cartesian's X is +x (east), Y is +y (north), Z is up.
    SPECFEM2D's AXISYM X is the radial direction r and Z is up; matched with
    ``E`` it is the radial component only for receivers on the +x axis (y = 0,
    x > 0, where ``cosim-py specfem2d``'s test runs put them); elsewhere rotate
    the run's E and N to radial first.

>>> import numpy as np
>>> from obspy import Trace
>>> t = np.arange(2000) * 1e-3
>>> a = Trace(np.exp(-((t - 1.0) / 0.02) ** 2), header={"delta": 1e-3})
>>> r = compare_traces(a, a.copy())
>>> round(r["cc"], 6), r["lag"], r["l2"], r["envelope"], r["phase"]
(1.0, 0.0, 0.0, 0.0, 0.0)
"""

import warnings

import numpy as np
from obspy import Stream
from obspy.signal import tf_misfit
from obspy.signal.cross_correlation import correlate

from .codes import QUANTITIES
from .history import add_history

COLUMNS = ["station", "channel", "channel_b", "cc", "lag", "gain", "l2", "envelope", "phase"]


#: orientation letters of other codes -> the run's (frame x east, y north, z up): SPECFEM's X, Y
ORIENTATION_ALIASES = {"X": "E", "Y": "N"}

_UNITS_QUANTITY = {units: q for q, (_, units) in QUANTITIES.items()}


def trace_quantity(tr):
    """The quantity of a trace, ``"disp"``, ``"vel"``, ``"acc"`` or ``"pressure"``; None when it cannot be told.

    From ``stats.cosim["quantity"]``, else from ``stats.units``; never from the channel code.

    >>> from obspy import Trace
    >>> tr = Trace(header={"channel": "BXZ"})
    >>> trace_quantity(tr) is None
    True
    >>> tr.stats.units = "M/S"
    >>> trace_quantity(tr)
    'vel'
    """
    q = (tr.stats.get("cosim") or {}).get("quantity")
    if q in QUANTITIES:
        return q
    return _UNITS_QUANTITY.get(str(tr.stats.get("units", "")).strip().upper())


def orientation(tr):
    """The orientation letter of a trace's channel in the run's letters (SPECFEM X, Y -> E, N)."""
    o = tr.stats.channel[-1:]
    return ORIENTATION_ALIASES.get(o, o)


def _label(tr, q):
    return f"{tr.id} ({q or 'quantity unknown'})"


def match(st_a, st_b):
    """Pairs ``(a, b)`` at one station holding one quantity (see the module doc).

    First by channel code (a ``JHZ`` with a ``JHZ``), then by orientation (a 100 kHz
    ``JHZ`` velocity with a SPECFEM ``BXZ`` velocity, ``JHE`` with ``BXX``).  Raises
    :class:`ValueError` when a trace left over in A and one in B share station and
    orientation but their quantities differ or cannot be told; warns when two traces
    with the same code are paired though a quantity cannot be told.

    >>> from obspy import Stream, Trace
    >>> a = Stream([Trace(header={"station": "R1", "channel": c}) for c in ("BXX", "BXZ")])
    >>> b = Stream([Trace(header={"station": "R1", "channel": c}) for c in ("JHE", "JHZ", "JXZ")])
    >>> for tr in a:
    ...     tr.stats.units = "M/S"
    >>> for tr in b:
    ...     tr.stats.cosim = {"quantity": "disp" if tr.stats.channel[1] == "X" else "vel"}
    >>> [(x.stats.channel, y.stats.channel) for x, y in match(a, b)]
    [('BXX', 'JHE'), ('BXZ', 'JHZ')]
    """
    qa = [trace_quantity(tr) for tr in st_a]
    qb = [trace_quantity(tr) for tr in st_b]
    pairs = []
    used_a, used_b = set(), set()

    def pair(i, j):
        pairs.append((i, j))
        used_a.add(i)
        used_b.add(j)

    by_code = {}
    for j, tr in enumerate(st_b):
        by_code.setdefault((tr.stats.station, tr.stats.channel), []).append(j)
    for sure in (True, False):
        for i, tr in enumerate(st_a):
            if i in used_a:
                continue
            for j in by_code.get((tr.stats.station, tr.stats.channel), []):
                if j in used_b:
                    continue
                if sure and qa[i] is not None and qa[i] == qb[j]:
                    pair(i, j)
                    break
                if not sure and (qa[i] is None or qb[j] is None):
                    warnings.warn(
                        f"quantity of {_label(tr, qa[i])} in A or {_label(st_b[j], qb[j])} in B cannot be "
                        "told: paired by their identical station and channel code only (the quantity is "
                        "read from stats.cosim['quantity'] or stats.units, never from the channel code)",
                        UserWarning, stacklevel=2)
                    pair(i, j)
                    break
    loose_b = {}
    for j, tr in enumerate(st_b):
        if j not in used_b and qb[j] is not None:
            loose_b.setdefault((tr.stats.station, qb[j], orientation(tr)), []).append(j)
    for i, tr in enumerate(st_a):
        if i in used_a or qa[i] is None:
            continue
        for j in loose_b.get((tr.stats.station, qa[i], orientation(tr)), []):
            if j not in used_b:
                pair(i, j)
                break
    left_b = {}
    for j, tr in enumerate(st_b):
        if j not in used_b:
            left_b.setdefault((tr.stats.station, orientation(tr)), []).append(j)
    clashes = []
    for i, tr in enumerate(st_a):
        if i not in used_a:
            clashes += [(i, j) for j in left_b.get((tr.stats.station, orientation(tr)), [])]
    if clashes:
        i, j = clashes[0]
        a, b = st_a[i], st_b[j]
        if qa[i] is None or qb[j] is None:
            why = ("cannot be paired: the quantity of "
                   + " and of ".join(f"{tr.id} (units {tr.stats.get('units')!r})"
                                     for tr, q in ((a, qa[i]), (b, qb[j])) if q is None)
                   + " cannot be told; it is read from stats.cosim['quantity'] or stats.units (a MiniSEED "
                   "file's .xml side file, SAC kuser0), never from the channel code")
        else:
            why = "hold different quantities and are not compared (read or collect one quantity on both sides)"
        more = f" ({len(clashes) - 1} more such pairs)" if len(clashes) > 1 else ""
        raise ValueError(f"{_label(a, qa[i])} in A and {_label(b, qb[j])} in B, at station {a.stats.station} "
                         f"orientation {orientation(a)}, {why}{more}")
    return [(st_a[i], st_b[j]) for i, j in sorted(pairs)]


def common_grid(a, b, freqmin=None, freqmax=None):
    """Copies of ``a`` and ``b`` on one grid: the overlap, at the lower sampling rate.

    Band-passed (zero phase, 4 poles) when ``freqmin``/``freqmax`` are given.
    """
    a, b = a.copy(), b.copy()
    rate = min(a.stats.sampling_rate, b.stats.sampling_rate)
    t0 = max(a.stats.starttime, b.stats.starttime)
    t1 = min(a.stats.endtime, b.stats.endtime)
    if t1 <= t0:
        raise ValueError(f"{a.id} and {b.id} do not overlap in time "
                         f"({a.stats.starttime}-{a.stats.endtime} vs {b.stats.starttime}-{b.stats.endtime})")
    npts = int(np.floor((t1 - t0) * rate - 1e-6))  # one sample short of the end: no extrapolation
    for tr in (a, b):
        tr.data = np.require(tr.data, dtype=np.float64)
        if tr.stats.sampling_rate != rate or tr.stats.starttime != t0 or tr.stats.npts != npts:
            tr.interpolate(sampling_rate=rate, starttime=t0, npts=npts, method="lanczos", a=12)
        if freqmin or freqmax:
            if freqmin and freqmax:
                tr.filter("bandpass", freqmin=freqmin, freqmax=freqmax, corners=4, zerophase=True)
            elif freqmax:
                tr.filter("lowpass", freq=freqmax, corners=4, zerophase=True)
            else:
                tr.filter("highpass", freq=freqmin, corners=4, zerophase=True)
        add_history(tr, "common_grid", rate=rate, freqmin=freqmin, freqmax=freqmax)
    return a, b


def _lag(x, y, dt, max_shift):
    cc = correlate(x, y, max_shift, demean=False, normalize="naive")
    k = int(np.argmax(cc))
    frac = 0.0
    if 0 < k < len(cc) - 1:
        y0, y1, y2 = cc[k - 1], cc[k], cc[k + 1]
        den = y0 - 2 * y1 + y2
        if den != 0:
            frac = 0.5 * (y0 - y2) / den
    return float((k - max_shift + frac) * dt), float(cc[k])


def _shift(x, lag, dt):
    """x delayed by ``lag`` seconds (Fourier shift, periodic; callers pad)."""
    n = len(x)
    f = np.fft.rfftfreq(2 * n, dt)
    X = np.fft.rfft(np.concatenate([x, np.zeros(n)]))
    return np.fft.irfft(X * np.exp(-2j * np.pi * f * lag), 2 * n)[:n]


def compare_traces(a, b, freqmin=None, freqmax=None, max_lag=None, nf=32):
    """Misfits of ``a`` against the reference ``b`` (see the module doc). Returns a dict."""
    a, b = common_grid(a, b, freqmin, freqmax)
    x, y = a.data, b.data
    dt = a.stats.delta
    n = len(x)
    max_shift = n // 2 if max_lag is None else max(1, min(n - 1, int(round(max_lag / dt))))
    lag, cc = _lag(x, y, dt, max_shift)
    if abs(lag) < 1e-9 * dt:
        lag = 0.0
    yb = _shift(y, lag, dt) if lag else y
    den = float(np.dot(yb, yb))
    gain = float(np.dot(x, yb) / den) if den > 0 else float("nan")
    ny = float(np.linalg.norm(y))
    l2 = float(np.linalg.norm(x - y) / ny) if ny > 0 else float("nan")
    fmin = freqmin or 2.0 / (n * dt)
    fmax = min(freqmax or 0.25 / dt, 0.45 / dt)
    if np.array_equal(x, y):
        env = pha = 0.0
    else:
        env = float(tf_misfit.em(x, y, dt=dt, fmin=fmin, fmax=fmax, nf=nf, st2_isref=True))
        pha = float(tf_misfit.pm(x, y, dt=dt, fmin=fmin, fmax=fmax, nf=nf, st2_isref=True))
    return {"station": a.stats.station, "channel": a.stats.channel, "channel_b": b.stats.channel,
            "cc": cc, "lag": lag, "gain": gain, "l2": l2, "envelope": env, "phase": pha}


def compare_streams(st_a, st_b, **kwargs):
    """:func:`compare_traces` over all matched pairs; a list of dicts (one row a pair)."""
    pairs = match(st_a, st_b)
    if not pairs:
        ids_a = sorted({tr.id for tr in st_a})[:5]
        ids_b = sorted({tr.id for tr in st_b})[:5]
        raise ValueError(f"no traces match by station, quantity and channel or orientation: "
                         f"A has {ids_a}..., B has {ids_b}...")
    return [compare_traces(a, b, **kwargs) for a, b in pairs]


def format_table(rows):
    """A fixed-width text table of :func:`compare_streams` rows.

    >>> print(format_table([{"station": "R005", "channel": "JHZ", "channel_b": "JHZ", "cc": 1.0,
    ...                      "lag": 0.0, "gain": 1.0, "l2": 0.0, "envelope": 0.0, "phase": 0.0}]))
    station channel channel_b        cc         lag      gain        l2  envelope     phase
    R005    JHZ     JHZ        1.000000  0.0000e+00  1.000000  0.000000  0.000000  0.000000
    """
    head = f"{'station':<7} {'channel':<7} {'channel_b':<9} {'cc':>9} {'lag':>11} {'gain':>9} " \
           f"{'l2':>9} {'envelope':>9} {'phase':>9}"
    lines = [head]
    for r in rows:
        lines.append(f"{r['station']:<7} {r['channel']:<7} {r['channel_b']:<9} {r['cc']:9.6f} "
                     f"{r['lag']:11.4e} {r['gain']:9.6f} {r['l2']:9.6f} {r['envelope']:9.6f} {r['phase']:9.6f}")
    return "\n".join(lines)


def write_csv(rows, path):
    """Write rows as CSV with the :data:`COLUMNS` header."""
    with open(path, "w") as f:
        f.write(",".join(COLUMNS) + "\n")
        for r in rows:
            f.write(",".join(str(r[c]) for c in COLUMNS) + "\n")


def aligned_pairs(st_a, st_b, **kwargs):
    """The matched pairs on their common grids, as two Streams (for plots)."""
    out_a, out_b = Stream(), Stream()
    for a, b in match(st_a, st_b):
        x, y = common_grid(a, b, kwargs.get("freqmin"), kwargs.get("freqmax"))
        out_a.append(x)
        out_b.append(y)
    return out_a, out_b
