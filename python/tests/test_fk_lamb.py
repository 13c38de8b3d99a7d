"""The external propagator (pyfk) against Lamb's problem.

Reference: the vertical surface displacement of a homogeneous Poisson
half-space under a vertical point force (Pekeris 1955, PNAS 41, 469; the
Cagniard-de Hoop integral in :mod:`cosim.lamb`, checked here against Pekeris'
closed form between the S and Rayleigh arrivals).  Both are convolved with the
same smooth force history and low-passed; the correlation must exceed 0.99.
"""

import numpy as np
import pytest

from cosim import fk, lamb
from cosim.testing import smooth_step


def test_reference_matches_pekeris_closed_form():
    vp, vs = np.sqrt(3.0), 1.0
    gamma2 = (3 + np.sqrt(3)) / 4
    static = 0.75 / (2 * np.pi)
    tau = np.array([1.01, 1.05, 1.08])
    u = lamb.step_response(tau, 1.0, vp, vs, 1.0) / static
    pekeris = -(np.sqrt((3 * np.sqrt(3) + 5) / (gamma2 - tau**2)) - 6) / 6
    assert np.allclose(u, pekeris, rtol=1e-6)


# pyfk is part of the set-up: without it this test fails (conftest.py), it does not skip
@pytest.mark.usefixtures("require_pyfk")
def test_pyfk_vertical_force_matches_lamb():
    vp, vs, rho = 1732.05, 1000.0, 2000.0
    mu = rho * vs**2
    r, dt, rise = 5000.0, 0.02, 0.3
    t_src = np.arange(40) * dt
    force = np.zeros((40, 3))
    force[:, 2] = 1e10 * smooth_step(t_src, rise)
    st = fk.synthetics(fk.half_space(vp, vs, rho), t_src, force, None, [r], [0.0], dt, 512,
                       depth=10.0)
    z = st.select(channel="BXZ")[0]
    t = z.times() + (z.stats.starttime - z.stats.cosim["reftime"])
    # the reference on a grid 8 times finer, from time 0
    fine = np.arange(int(round(t[-1] / dt)) * 8 + 1) * dt / 8
    ref = lamb.smooth_response(fine, r, vp, vs, mu, 1e10 * smooth_step(fine, rise), n=600)
    ref = np.interp(t, fine, ref)
    from obspy import Trace
    a = Trace(z.data.copy(), header={"delta": dt})
    b = Trace(ref.copy(), header={"delta": dt})
    for tr in (a, b):
        tr.filter("lowpass", freq=5.0, corners=4, zerophase=True)
    cc = np.corrcoef(a.data, b.data)[0, 1]
    gain = np.dot(a.data, b.data) / np.dot(b.data, b.data)
    print(f"Lamb: correlation {cc:.5f}, amplitude ratio pyfk/reference {gain:.4f}")
    assert cc > 0.99
    assert abs(gain - 1) < 0.05
    # the static limit (Boussinesq) at the end of the window
    assert abs(z.data[-1] / (1e10 * 0.75 / (2 * np.pi * mu * r)) - 1) < 0.03
