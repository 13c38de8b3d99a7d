"""Read a cosim run file (``run.h5``) into obspy.

The layout is the one in docs/run_file.md: ``/sensors/<name>`` groups with attribute
``position (3)`` and datasets ``time (T)``, ``acc``/``vel``/``disp (T,3)`` and
``pressure (T)``; ``/source`` with ``time (T)``, ``force (T,3)``,
``moment (T,3,3)`` and attributes ``seismic_moment``, ``corner_frequency``,
``seismic_efficiency``, ``coupling_radius``.  SI units throughout.

Sensors become one trace a component (codes in :mod:`cosim.codes`), starting at
``origin + time[0]`` where ``origin`` (default 1970-01-01T00:00:00) stands for
the impactor's first contact, time zero of the run.  Each trace carries

* ``stats.coordinates``: ``x``, ``y``, ``z`` (m, impact point at the origin,
  z up) and ``distance`` (m, horizontal range from the impact point),
* ``stats.units``: ``M/S**2``, ``M/S``, ``M`` or ``PA``,
* ``stats.cosim``: the run file, the sensor name and the quantity,
* a ``processing`` entry.

>>> import os, tempfile
>>> from cosim.testing import write_synthetic_run
>>> path = os.path.join(tempfile.mkdtemp(), "run.h5")
>>> write_synthetic_run(path, n=100)
>>> st = read_run(path, quantities=("vel",))
>>> print(st[0].id, st[0].stats.sampling_rate, st[0].stats.units)
XX.R005..JHE 100000.0 M/S
>>> src = read_source(path)
>>> sorted({tr.stats.channel for tr in src})[:3]
['FX', 'FY', 'FZ']
"""

import os

import h5py
import numpy as np
from obspy import Stream, Trace, UTCDateTime

from .codes import ORIENTATIONS, QUANTITIES, channel_code, station_code
from .history import add_history

NETWORK = "XX"
#: default origin (impact) time of simulated traces
DEFAULT_ORIGIN = UTCDateTime(0)


class RunFileError(ValueError):
    """A run file that does not follow the layout of docs/run_file.md."""


def _open(path):
    if os.path.isdir(path):
        path = os.path.join(path, "run.h5")
    if not os.path.exists(path):
        raise RunFileError(f"{path}: no such run file (give run.h5 or the run folder holding it)")
    try:
        return path, h5py.File(path, "r")
    except OSError as err:
        raise RunFileError(f"{path}: not an HDF5 run file ({err})") from None


def _sampling(path, where, time):
    time = np.asarray(time, dtype=float)
    if time.ndim != 1 or time.size < 2:
        raise RunFileError(f"{path}: {where}/time must be 1-D with at least 2 samples, got shape {time.shape}")
    dt = np.diff(time)
    delta = (time[-1] - time[0]) / (time.size - 1)
    if delta <= 0 or np.max(np.abs(dt - delta)) > 1e-6 * delta + 1e-15:
        raise RunFileError(
            f"{path}: {where}/time is not uniformly sampled (steps {dt.min():.6g} to {dt.max():.6g} s); "
            "obspy traces need a constant sampling interval"
        )
    # the sampling rate, rounded to 12 significant digits so that 1e-5 s gives 100000 Hz
    return float(time[0]), float(f"{1.0 / delta:.12g}")


def station_codes(names):
    """Map sensor names to unique station codes.

    Names that stay unique after :func:`cosim.codes.station_code` keep that
    code; if any two collide, all sensors get ``S0001``-style codes in sorted
    name order (the original name stays in ``stats.cosim.sensor``).

    >>> station_codes(["r1", "r2"])
    {'r1': 'R1', 'r2': 'R2'}
    >>> station_codes(["sensor_a", "sensor_b"])
    {'sensor_a': 'S0001', 'sensor_b': 'S0002'}
    """
    codes = {n: station_code(n) for n in names}
    if len(set(codes.values())) == len(codes):
        return codes
    return {n: f"S{i + 1:04d}" for i, n in enumerate(sorted(names))}


def sensor_names(path):
    """Names of the sensors in a run file, sorted."""
    path, f = _open(path)
    with f:
        return sorted(f["sensors"].keys()) if "sensors" in f else []


def read_run(path, quantities=("acc", "vel", "disp", "pressure"), origin=DEFAULT_ORIGIN, sensors=None):
    """Read the sensors of ``run.h5`` (or a run folder) into a Stream.

    :param quantities: which of ``acc``, ``vel``, ``disp``, ``pressure`` to read.
    :param origin: :class:`~obspy.core.utcdatetime.UTCDateTime` of the impact (time zero).
    :param sensors: sensor names to read (default all).
    """
    for q in quantities:
        if q not in QUANTITIES:
            raise ValueError(f"unknown quantity {q!r}; valid: {sorted(QUANTITIES)}")
    path, f = _open(path)
    st = Stream()
    with f:
        if "sensors" not in f:
            raise RunFileError(f"{path}: no /sensors group (the run recorded no sensors)")
        names = sorted(f["sensors"].keys())
        codes = station_codes(names)
        for name in names:
            if sensors is not None and name not in sensors:
                continue
            g = f["sensors"][name]
            where = f"/sensors/{name}"
            if "position" not in g.attrs:
                raise RunFileError(f"{path}: {where} lacks the 'position' attribute (3 floats, m)")
            pos = np.asarray(g.attrs["position"], dtype=float).reshape(-1)
            if pos.size != 3:
                raise RunFileError(f"{path}: {where} position must have 3 values, got {pos.size}")
            if "time" not in g:
                raise RunFileError(f"{path}: {where} lacks the 'time' dataset")
            t0, rate = _sampling(path, where, g["time"][()])
            nt = g["time"].shape[0]
            for q in quantities:
                if q not in g:
                    continue
                data = np.asarray(g[q][()], dtype=np.float64)
                comps = [(None, data)] if q == "pressure" else None
                if q == "pressure":
                    if data.shape != (nt,):
                        raise RunFileError(f"{path}: {where}/pressure must have shape ({nt},), got {data.shape}")
                else:
                    if data.shape != (nt, 3):
                        raise RunFileError(f"{path}: {where}/{q} must have shape ({nt}, 3), got {data.shape}")
                    comps = [(ORIENTATIONS[i], data[:, i]) for i in range(3)]
                for orient, values in comps:
                    tr = Trace(data=np.ascontiguousarray(values))
                    tr.stats.network = NETWORK
                    tr.stats.station = codes[name]
                    tr.stats.location = ""
                    tr.stats.channel = channel_code(rate, q, orient or "U")
                    tr.stats.sampling_rate = rate
                    tr.stats.starttime = origin + t0
                    tr.stats.coordinates = {
                        "x": pos[0], "y": pos[1], "z": pos[2],
                        "distance": float(np.hypot(pos[0], pos[1])),
                    }
                    tr.stats.units = QUANTITIES[q][1]
                    tr.stats.cosim = {"run": path, "sensor": name, "quantity": q, "origin": str(origin)}
                    add_history(tr, "read_run", path=path, sensor=name, quantity=q)
                    st.append(tr)
    return st


#: source components: (channel, units, selector on (force, moment))
_FORCE = [("FX", 0), ("FY", 1), ("FZ", 2)]
_MOMENT = [("MXX", 0, 0), ("MYY", 1, 1), ("MZZ", 2, 2), ("MXY", 0, 1), ("MXZ", 0, 2), ("MYZ", 1, 2)]


def source_attrs(path):
    """The attributes of ``/source``: numbers as floats (the first element of
    an array attribute), strings as strings."""
    path, f = _open(path)
    with f:
        if "source" not in f:
            raise RunFileError(f"{path}: no /source group (was the far-field stage run?)")
        return _attrs(f["source"])


def _attrs(g):
    """HDF5 attributes: numbers as floats (first element of arrays), strings as str."""
    out = {}
    for k, v in g.attrs.items():
        a = np.asarray(v)
        if a.dtype.kind in "biuf":
            out[k] = float(a.reshape(-1)[0])
        else:
            out[k] = v.decode() if isinstance(v, bytes) else str(v)
    return out


def read_source(path, origin=DEFAULT_ORIGIN):
    """Read the equivalent source ``/source`` into a Stream.

    Station ``SRC``; channels ``FX``, ``FY``, ``FZ`` (force, N) and ``MXX``,
    ``MYY``, ``MZZ``, ``MXY``, ``MXZ``, ``MYZ`` (symmetric moment tensor, N m),
    in the cosim axes (x east, y north, z up).  The ``/source`` attributes are in
    ``stats.cosim``.
    """
    path, f = _open(path)
    st = Stream()
    with f:
        if "source" not in f:
            raise RunFileError(f"{path}: no /source group (was the far-field stage run?)")
        g = f["source"]
        for key in ("time", "force", "moment"):
            if key not in g:
                raise RunFileError(f"{path}: /source lacks the '{key}' dataset")
        t0, rate = _sampling(path, "/source", g["time"][()])
        nt = g["time"].shape[0]
        force = np.asarray(g["force"][()], dtype=float)
        moment = np.asarray(g["moment"][()], dtype=float)
        if force.shape != (nt, 3):
            raise RunFileError(f"{path}: /source/force must have shape ({nt}, 3), got {force.shape}")
        if moment.shape != (nt, 3, 3):
            raise RunFileError(f"{path}: /source/moment must have shape ({nt}, 3, 3), got {moment.shape}")
        attrs = _attrs(g)
    comps = [(c, "N", force[:, i]) for c, i in _FORCE]
    comps += [(c, "N*M", 0.5 * (moment[:, i, j] + moment[:, j, i])) for c, i, j in _MOMENT]
    for chan, units, values in comps:
        tr = Trace(data=np.ascontiguousarray(values))
        tr.stats.network = NETWORK
        tr.stats.station = "SRC"
        tr.stats.channel = chan
        tr.stats.sampling_rate = rate
        tr.stats.starttime = origin + t0
        tr.stats.units = units
        tr.stats.coordinates = {"x": 0.0, "y": 0.0, "z": 0.0, "distance": 0.0}
        tr.stats.cosim = dict(attrs, run=path, quantity="source", origin=str(origin))
        add_history(tr, "read_source", path=path, component=chan)
        st.append(tr)
    return st


def source_arrays(st):
    """(time, force (T,3), moment (T,3,3)) back from a :func:`read_source` Stream.

    >>> import numpy as np
    >>> from obspy import Stream, Trace
    >>> st = Stream([Trace(np.ones(4), header={"channel": c, "delta": 0.1}) for c in
    ...              ["FX", "FY", "FZ", "MXX", "MYY", "MZZ", "MXY", "MXZ", "MYZ"]])
    >>> t, f, m = source_arrays(st)
    >>> f.shape, m.shape, float(m[0, 1, 0])
    ((4, 3), (4, 3, 3), 1.0)
    """
    by = {tr.stats.channel: tr for tr in st}
    ref = st[0]
    t = ref.times() + (ref.stats.starttime - DEFAULT_ORIGIN)
    force = np.zeros((ref.stats.npts, 3))
    moment = np.zeros((ref.stats.npts, 3, 3))
    for c, i in _FORCE:
        if c in by:
            force[:, i] = by[c].data
    for c, i, j in _MOMENT:
        if c in by:
            moment[:, i, j] = moment[:, j, i] = by[c].data
    return t, force, moment
