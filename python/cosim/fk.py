"""Point-source synthetics in a layered half-space with pyfk (frequency-wavenumber).

pyfk (Xi et al., a Python port of Zhu & Rivera's FK, 2002) computes Green's
functions for a point source in a stack of flat elastic layers.  Facts this
module relies on, checked by ``python/tests/test_fk_lamb.py`` against Lamb's problem:

* convolved with the per-sample *increments* of a source history (a source
  time function summing to one), pyfk returns *velocity* in cm/s (up, radial,
  transverse), for a force in units of 1e15 dyne or a moment in 1e20 dyne cm;
* the ``dc`` Green's functions carry only the deviatoric part of a moment
  tensor: the isotropic part needs the ``ep`` (explosion) set with ``M0 =
  trace / 3``;
* the source must not sit on an interface or at depth 0 with the receiver
  (FK's wavenumber integral does not converge there): put it a little below.

Units here are SI (m, s, N, N m, kg/m^3).  A length scale ``scale`` maps metres
to FK's km: FK lengths are ``x * scale / 1000`` km and FK times ``t * scale``;
velocities stay the same, so amplitudes are scaled back by ``scale**2`` (force)
or ``scale**3`` (moment) for velocity.  Lab runs use ``scale = 1000`` (a metre
read as a km), planetary runs ``scale = 1``.

Axes: cosim's x east, y north, z up; pyfk's moment tensor is north-east-down.
"""

import numpy as np
from obspy import Stream, Trace

from .history import add_history

try:  # importable without pyfk (the readers and writers do not need it); its tests fail without it
    from pyfk import Config, SeisModel, SourceModel, calculate_gf, calculate_sync
    HAVE_PYFK = True
    PYFK_ERROR = None
except Exception as err:  # pragma: no cover - depends on the environment
    HAVE_PYFK = False
    PYFK_ERROR = f"pyfk is not importable ({err}); run scripts/setup.sh, which installs it"


class Layer:
    """One layer: thickness (m, 0 for the half-space below), vp, vs (m/s), rho (kg/m^3), Qp, Qs."""

    def __init__(self, thickness, vp, vs, rho, qp=1e4, qs=1e4):
        self.thickness, self.vp, self.vs, self.rho, self.qp, self.qs = thickness, vp, vs, rho, qp, qs

    def __repr__(self):
        return f"Layer(thickness={self.thickness}, vp={self.vp}, vs={self.vs}, rho={self.rho})"


def half_space(vp, vs, rho, q=1e4):
    """A homogeneous half-space as a one-element layer list."""
    return [Layer(0.0, vp, vs, rho, q, q)]


def _model_array(layers, scale):
    rows = []
    for lay in layers:
        rows.append([lay.thickness * scale / 1000.0, lay.vs / 1000.0, lay.vp / 1000.0,
                     lay.rho / 1000.0, lay.qs, lay.qp])
    rows[-1][0] = 0.0
    if len(rows) == 1:  # pyfk wants a layer above the half-space: split it into two equal ones
        rows = [[1.0] + rows[0][1:], list(rows[0])]
    return np.array(rows, dtype=float)


def _increments(t_src, values, dt):
    """Per-sample increments of a source history resampled to step ``dt`` (starting at t_src[0])."""
    tt = t_src[0] + np.arange(int(np.floor((t_src[-1] - t_src[0]) / dt)) + 1) * dt
    v = np.interp(tt, t_src, values)
    return np.diff(np.concatenate([[0.0], v]))


def _tensor_ned(m):
    """cosim (E, N, Up) symmetric tensor -> pyfk mechanism [mxx, mxy, mxz, myy, myz, mzz] (N, E, Down)."""
    return [m[1, 1], m[0, 1], -m[1, 2], m[0, 0], -m[0, 2], m[2, 2]]


def synthetics(layers, t_src, force, moment, distances, azimuths, dt, npt, depth, scale=1.0,
               origin=None, station_names=None, network="XX", band="B", samples_before=50):
    """Velocity (m/s) and displacement (m) seismograms at the surface from a point source.

    :param layers: list of :class:`Layer` (top first; the last is the half-space).
    :param t_src: source times (s); ``force`` (T, 3) in N and ``moment`` (T, 3, 3) in N m,
        cosim axes; either may be None.
    :param distances: epicentral distances (m); ``azimuths`` in degrees clockwise from north.
    :param dt: output sampling interval (s); ``npt`` samples (a power of 2).
    :param depth: source depth (m), inside the top layer and not 0.
    :returns: Stream with channels ``<band>HE/N/Z`` of velocity and ``<band>XE/N/Z`` of
        displacement (codes as in :mod:`cosim.codes`), starting at
        ``origin + b`` where ``b`` is the time of the first output sample.
    """
    if not HAVE_PYFK:
        raise RuntimeError(PYFK_ERROR)
    from obspy import UTCDateTime

    origin = origin or UTCDateTime(0)
    model = SeisModel(model=_model_array(layers, scale))
    dist_km = np.asarray(distances, dtype=float) * scale / 1000.0
    dt_fk = dt * scale
    sdep = depth * scale / 1000.0
    t_src = np.asarray(t_src, dtype=float)
    n_src = len(_increments(t_src, t_src, dt))
    if n_src >= npt:
        raise ValueError(f"the source ({n_src} samples at dt={dt}) is longer than npt={npt}: raise npt")

    def gfs(kind, mech):
        src = SourceModel(sdep=sdep, srcType=kind, source_mechanism=mech)
        cfg = Config(model=model, source=src, npt=npt, dt=dt_fk, receiver_distance=list(dist_km),
                     samples_before_first_arrival=samples_before)
        return src, cfg, calculate_gf(cfg)

    vel = [np.zeros((3, npt)) for _ in dist_km]  # up, radial, transverse (cm/s in FK units)
    # Start time of each station's output (FK's SAC `b`): it depends on the
    # distance (the window opens `samples_before` samples before the first
    # arrival), so it is kept per station.
    b = [None] * len(dist_km)

    def add(src, cfg, gf, mech, inc, amp_scale):
        if not np.any(inc):
            return
        src.update_source_mechanism(mech)
        for i, az in enumerate(azimuths):
            stf = Trace(np.asarray(inc, dtype=float), header={"delta": dt_fk})
            out = calculate_sync([gf[i]], cfg, float(az), stf)[0]
            for c in range(3):
                vel[i][c] += out[c].data[:npt] * amp_scale
            b[i] = out[0].stats.sac.b

    if force is not None and np.any(force):
        src, cfg, gf = gfs("sf", [1e15, 0.0, 0.0])
        # force (N) -> dyne (1e5) / 1e15 dyne per FK unit; velocity cm -> m and length scale
        k = 1e5 / 1e15 * 0.01 * scale**2
        for comp, mech in ((0, [1e15, 90.0, 0.0]), (1, [1e15, 0.0, 0.0]), (2, [1e15, 0.0, -90.0])):
            add(src, cfg, gf, mech, _increments(t_src, force[:, comp], dt), k)
    if moment is not None and np.any(moment):
        m = 0.5 * (moment + np.transpose(moment, (0, 2, 1)))
        k = 1e7 / 1e20 * 0.01 * scale**3
        comps = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)]
        src, cfg, gf = gfs("dc", [1e20, 1, 0, 0, 1, 0, 1])
        for i, j in comps:
            unit = np.zeros((3, 3))
            unit[i, j] = unit[j, i] = 1.0
            add(src, cfg, gf, [1e20] + _tensor_ned(unit), _increments(t_src, m[:, i, j], dt), k)
        iso = (m[:, 0, 0] + m[:, 1, 1] + m[:, 2, 2]) / 3.0
        if np.any(iso):
            src, cfg, gf = gfs("ep", [1e20])
            add(src, cfg, gf, [1e20], _increments(t_src, iso, dt), k)
    if any(bi is None for bi in b):
        raise ValueError("the source is zero: nothing to propagate")
    st = Stream()
    for i, (r, az) in enumerate(zip(distances, azimuths)):
        t0 = origin + b[i] / scale + t_src[0]
        up, rad, tra = vel[i]
        a = np.radians(az)
        comps = {"E": rad * np.sin(a) + tra * np.cos(a), "N": rad * np.cos(a) - tra * np.sin(a), "Z": up}
        name = station_names[i] if station_names else f"R{i + 1:04d}"
        for o, v in comps.items():
            for q, inst, data, units in (("vel", "H", v, "M/S"),
                                         ("disp", "X", _cumtrapz(v, dt), "M")):
                tr = Trace(np.ascontiguousarray(data))
                tr.stats.network, tr.stats.station = network, name
                tr.stats.channel = band + inst + o
                tr.stats.delta = dt
                tr.stats.starttime = t0
                tr.stats.units = units
                x, y = r * np.sin(a), r * np.cos(a)
                tr.stats.coordinates = {"x": x, "y": y, "z": 0.0, "distance": float(r)}
                tr.stats.cosim = {"quantity": q, "distance_km": r / 1000.0, "azimuth": float(az),
                                  "reftime": origin, "origin": str(origin)}
                add_history(tr, "fk.synthetics", distance=float(r), azimuth=float(az), depth=depth,
                            dt=dt, npt=npt, scale=scale, layers=len(layers))
                st.append(tr)
    return st


def _cumtrapz(v, dt):
    out = np.zeros_like(v)
    out[1:] = np.cumsum(0.5 * (v[1:] + v[:-1])) * dt
    return out
