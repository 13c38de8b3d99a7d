"""The two propagator uses: the point-source check and InSight scale (pyfk)."""

import numpy as np
import pytest

from cosim import lamb
from cosim.testing import RHO, VP, VS, smooth_step, write_synthetic_run

# pyfk is part of the set-up: without it these tests fail (conftest.py), they do not skip
pytestmark = pytest.mark.usefixtures("require_pyfk")


def test_point_check_on_lamb_sensors(tmp_path):
    """Sensors from the analytic Lamb solution of the run's own force: the point source holds."""
    from cosim.pointcheck import point_check

    rise, n, dt = 2e-4, 300, 1e-5
    mu = RHO * VS**2

    def disp(t, r):
        fine = np.arange(len(t) * 4) * dt / 4
        u = lamb.smooth_response(fine, r, VP, VS, mu, smooth_step(fine, rise), n=300)
        out = np.zeros((len(t), 3))
        out[:, 2] = u[::4]
        return out

    run = str(tmp_path / "run.h5")
    write_synthetic_run(run, n=n, ranges=(0.05, 0.1, 0.2), force_z=1.0, rise=rise, sensor_disp=disp)
    rows, syn = point_check(run, components="Z", freqmax=5000.0, out=str(tmp_path / "pc"))
    for r in rows:
        print(f"range {r['range']:.2f} m: cc {r['cc']:.4f} L2 {r['l2']:.4f} "
              f"envelope {r['envelope']:.4f} phase {r['phase']:.4f}")
    # The "sensors" are the exact Lamb solution of the same point force, so the
    # point source must hold at every range. Measured after keeping FK's start
    # time per station (it used the last station's for all): cc 0.9988,
    # 0.9990, 0.9940 at 0.05, 0.1, 0.2 m (before: 0.93, 0.95, 0.99).
    ccs = [r["cc"] for r in rows]
    assert len(ccs) == 3 and min(ccs) > 0.99, ccs
    assert (tmp_path / "pc" / "misfit_vs_range.png").exists()


def test_mars_synthetics(tmp_path):
    from cosim.mars import mars_synthetics
    from cosim.plots import record_section

    st = mars_synthetics(distances_km=(10.0, 85.0), dt=0.2, npt=256, depth=200.0)
    z = st.select(channel="MHZ")
    assert len(z) == 2 and all(np.isfinite(tr.data).all() for tr in z)
    # amplitude decays with range
    assert np.abs(z[0].data).max() > np.abs(z[1].data).max()
    assert z[0].stats.cosim["distance_km"] == 10.0
    record_section(z, str(tmp_path / "mars.png"), "Mars")
    assert (tmp_path / "mars.png").stat().st_size > 1000
