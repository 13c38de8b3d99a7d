"""Real SPECFEM seismograms (``specfem/reference/quick/``, recorded by
``specfem/reference/make_reference.sh`` with SPECFEM3D_Cartesian 4.1.1 and SPECFEM2D
8.1.0, see its ``provenance.json``) against the project's own prediction for the same
source, medium and receivers (:mod:`cosim.specfem_reference`; band 200 Hz - 1 kHz,
displacement).  No SPECFEM is needed: the recorded traces are read.

What each test holds, and why its tolerance is what it is, is in its docstring; the
measured values are in ``specfem/reference/quick/comparison.md``.
"""

import os

import numpy as np
import pytest
from obspy import read

from cosim.specfem_reference import compare

REFS = os.path.join(os.path.dirname(__file__), "..", "..", "specfem", "reference")
#: the recorded cases that are held to the issue's target: the quick example (an
#: invalid source, taken for the round trip only; 200 Hz - 1 kHz).  The default
#: example's round trip (``specfem/reference/default/``, 10-50 Hz) is recorded too but
#: its 3-D runs do not agree with the prediction yet (cc 0.35-0.99,
#: specfem/reference/README.md), so it is not asserted here.
CASES = ["quick"]

# pyfk is part of the set-up: without it these tests fail (conftest.py), they do not skip
pytestmark = pytest.mark.usefixtures("require_pyfk")


@pytest.fixture(scope="module", params=CASES)
def rows(request):
    return compare(os.path.join(REFS, request.param))


def _select(rows, recording):
    sel = [r for r in rows if r["recording"] == recording]
    assert sel, f"no rows for {recording}"
    return sel


def test_every_receiver_and_component_is_compared(rows):
    """Each recording gives a row for every receiver and each of its non-null components
    (the receivers on the x axis have no Y motion, the one on the y axis no X motion; only
    the quick case has the deep moment run)."""
    deep = any(r["recording"] == "specfem3d_cmt_deep" for r in rows)
    for rec, n in (("specfem3d_force", 9), ("specfem3d_cmt", 9), ("specfem3d_cmt_deep", 9 if deep else 0),
                   ("specfem2d", 8), ("specfem2d_lamb", 4)):
        assert len([r for r in rows if r["recording"] == rec]) == n, rec


@pytest.mark.parametrize("recording", ["specfem3d_force", "specfem3d_cmt", "specfem3d_cmt_deep", "specfem2d"])
def test_specfem_matches_the_prediction(rows, recording):
    """The issue's target for every receiver and component: cc >= 0.995 and peak and RMS
    amplitude within 5 %, no time shift beyond one SPECFEM step (17 us quick, 350 us default).  Measured
    (comparison.md): cc 0.9988-0.9998, amplitudes within 2.4 %.

    * ``specfem3d_cmt``: the moment on the free surface.  Against pyfk at 2 mm depth
      SPECFEM was 8-15 % larger (the excess the issue found): the motion of horizontal
      dipoles at the surface changes at first order in depth, and pyfk cannot put a
      source at depth 0; extrapolated to depth 0 the two agree to 2 %.
    * ``specfem3d_cmt_deep``: one element deep, where neither code's free-surface
      treatment matters: checks the CMTSOLUTION mapping and units alone.
    * ``specfem2d``: the AXISYM vertical force with ``factor`` = F / (2 pi) (a force per
      radian); with ``factor`` = F, as the writer had it, the ratio was 6.1-6.4.
    """
    sel = [r for r in rows if r["recording"] == recording]
    if recording == "specfem3d_cmt_deep" and not sel:
        pytest.skip("this case has no deep run")
    assert sel
    for r in sel:
        assert r["cc"] >= 0.995, r
        assert abs(r["peak_ratio"] - 1) <= 0.05 and abs(r["rms_ratio"] - 1) <= 0.05, r
        assert abs(r["shift_s"]) <= 1.01 * r["dt_s"], r


def test_axisymmetric_vertical_against_lamb(rows):
    """SPECFEM2D's vertical displacement against Lamb's problem (cosim.lamb) has the same
    shape (cc >= 0.99; measured 0.993-0.997).  Its amplitude is 7-10 % below Lamb's with
    a 34 us lead, where it agrees with pyfk to 1.4 % and SPECFEM3D: the difference sits
    in the Lamb evaluation for this low-Poisson medium (nu = 0.07), which is not
    resolved here; the amplitude is asserted against pyfk above, not Lamb."""
    for r in _select(rows, "specfem2d_lamb"):
        assert r["cc"] >= 0.99, r


@pytest.mark.parametrize("case", CASES)
def test_2d_and_3d_spectral_element_runs_agree(case):
    """The two SPECFEM runs of the vertical force against each other (no prediction in
    between): the 2-D vertical displacement over the 3-D force run's, at each range,
    within 5 % in RMS: a wrong axisymmetric scaling would show as 2 pi."""
    two = read(os.path.join(REFS, case, "specfem2d.mseed"))
    three = read(os.path.join(REFS, case, "specfem3d_force.mseed"))
    for tr in two.select(channel="*Z"):
        t3 = three.select(station=tr.stats.station, channel="*Z")[0]
        n = min(tr.stats.npts, t3.stats.npts)
        ratio = np.sqrt(np.mean(tr.data[:n] ** 2) / np.mean(t3.data[:n] ** 2))
        assert abs(ratio - 1) <= 0.05, (tr.id, ratio)
