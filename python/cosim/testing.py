"""Small synthetic run files in the layout of docs/run_file.md, for tests and examples.

The real ``run.h5`` comes from the Rust solver; these files only need the same
layout.  :func:`write_synthetic_run` writes sensors with smooth pulses that
arrive at ``r / c`` and a source with a smooth vertical force and an
isotropic moment.  Callers may supply their own sensor displacements (the
point-source check uses the analytic Lamb solution for that).

>>> import os, tempfile, h5py
>>> p = os.path.join(tempfile.mkdtemp(), "run.h5")
>>> write_synthetic_run(p, n=50)
>>> with h5py.File(p) as f:
...     sorted(f["sensors"]), f["source/moment"].shape
(['r005', 'r010', 'r020'], (50, 3, 3))
"""

import h5py
import numpy as np

#: the elastic constants of the synthetic target (a pumice-like granular solid)
RHO, VP, VS = 1500.0, 400.0, 400.0 / np.sqrt(3.0)


def smooth_step(t, rise):
    """A C1 step from 0 to 1 over ``rise`` seconds starting at t = 0.

    >>> [float(v) for v in smooth_step(np.array([-1.0, 0.5, 2.0]), 1.0)]
    [0.0, 0.5, 1.0]
    """
    x = np.clip(np.asarray(t, dtype=float) / rise, 0.0, 1.0)
    return x - np.sin(2 * np.pi * x) / (2 * np.pi)


def _pulse(t, t0, width):
    return np.exp(-(((t - t0) / width) ** 2))


def write_synthetic_run(path, n=400, dt=1e-5, ranges=(0.05, 0.10, 0.20), force_z=1.0,
                        moment_iso=0.0, rise=2e-4, sensor_disp=None, coupling_radius=0.03):
    """Write a small ``run.h5``.

    :param ranges: sensor ranges along +x on the surface (m); sensor ``r005`` is at 0.05 m.
    :param force_z: final value of the upward force F_z (N) of the source.
    :param moment_iso: final value of each diagonal moment component (N m).
    :param rise: rise time of the source (s).
    :param sensor_disp: optional ``f(t, r) -> (T, 3)`` displacement (m) at range r;
        default a Gaussian pulse arriving at r / VP.
    """
    t = np.arange(n) * dt
    with h5py.File(path, "w") as f:
        f.attrs["cosim_version"] = "0.1.0-synthetic"
        f.attrs["config"] = "# synthetic run written by cosim.testing\n"
        f.attrs["created"] = "1970-01-01T00:00:00Z"
        sens = f.create_group("sensors")
        for r in ranges:
            g = sens.create_group(f"r{int(round(r * 100)):03d}")
            g.attrs["position"] = np.array([r, 0.0, 0.0])
            if sensor_disp is not None:
                disp = np.asarray(sensor_disp(t, r), dtype=float)
            else:
                disp = np.zeros((n, 3))
                disp[:, 0] = 1e-6 * _pulse(t, r / VP + 4 * rise, rise) / r
                disp[:, 2] = -0.5e-6 * _pulse(t, r / VS + 4 * rise, rise) / r
            vel = np.gradient(disp, dt, axis=0)
            acc = np.gradient(vel, dt, axis=0)
            g["time"] = t
            g["disp"] = disp
            g["vel"] = vel
            g["acc"] = acc
            g["pressure"] = 1e3 * _pulse(t, r / VP + 4 * rise, rise) / r
        src = f.create_group("source")
        s = smooth_step(t, rise)
        force = np.zeros((n, 3))
        force[:, 2] = force_z * s
        moment = np.zeros((n, 3, 3))
        for i in range(3):
            moment[:, i, i] = moment_iso * s
        src["time"] = t
        src["force"] = force
        src["moment"] = moment
        src.attrs["seismic_moment"] = abs(moment_iso)
        src.attrs["corner_frequency"] = 1.0 / rise
        src.attrs["seismic_efficiency"] = 1e-4
        src.attrs["coupling_radius"] = coupling_radius
        # A synthetic source known to be what it is: marked valid as the far
        # stage marks one that passed its checks.
        src.attrs["valid"] = np.int32(1)
        src.attrs["validity"] = "synthetic source written by cosim.testing"
        src.attrs["band_low_hz"] = 0.0
        src.attrs["band_high_hz"] = VS / (2 * np.pi * coupling_radius)
        cg = f.create_group("coupling/sphere")
        cg.attrs["radius"] = coupling_radius
        cg.attrs["mu"] = RHO * VS**2
        cg.attrs["lambda"] = RHO * VP**2 - 2 * RHO * VS**2
        cg.attrs["rho"] = RHO


def cosim_binary(repo, debug_first=False):
    """The cosim binary whose ``export`` takes ``--to``, or None: ``$COSIM_BIN``, then
    ``repo/target/release/cosim``, ``repo/target/debug/cosim`` (where the test command's
    ``cargo test`` leaves it, so that CI runs the tests that need it) and PATH.

    :param debug_first: look at ``target/debug`` before ``target/release``: the debug
        binary is the one the test command has just built from the working tree, a
        release binary may be older.
    """
    import os
    import shutil
    import subprocess

    builds = [os.path.join(repo, "target", b, "cosim") for b in ("release", "debug")]
    if debug_first:
        builds.reverse()
    for p in (os.environ.get("COSIM_BIN"), *builds, shutil.which("cosim")):
        if p and os.access(p, os.X_OK):
            try:
                h = subprocess.run([p, "export", "--help"], capture_output=True, text=True, timeout=20).stdout
            except (OSError, subprocess.SubprocessError):
                continue
            if "--to" in h:
                return p
    return None
