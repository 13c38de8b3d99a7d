"""Numbers and tables of the report: formatting, markdown tables, the energy error,
the rate spectrum, and which sensors lie on the vertical axis."""

import math

import numpy as np

from .constants import AXIS_TOLERANCE, _SCALE_TERMS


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

def _ms(t):
    return np.asarray(t, dtype=float) * 1e3
