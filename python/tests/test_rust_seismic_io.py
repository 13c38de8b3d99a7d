"""Files written by the Rust ``seismic_io`` crate (``cosim synth`` output), read with obspy.

``data/rust_steim2.mseed``, ``data/rust_float64.mseed`` and ``data/rust_trace.sac`` are
written by the Rust generator ``seismic_io::mseed::tests::generate_python_test_data``, run as
``cargo test -p seismic_io generate_python_test_data -- --ignored`` from the repository root;
the Rust test ``python_test_data_is_what_the_writers_write`` fails when they are not what
the writers write now. The formulas below must match those in ``seismic_io/src/mseed_tests.rs``.
"""

import os
import warnings

import numpy as np
import pytest
from obspy import UTCDateTime, read

DATA = os.path.join(os.path.dirname(__file__), "data")


def _round(x):
    """Round half away from zero, as Rust's f64::round."""
    return np.sign(x) * np.floor(np.abs(x) + 0.5)


def _read(name):
    # libmseed's complaints (e.g. a failed Steim integrity check) become warnings: fail on them.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        st = read(os.path.join(DATA, name), details=True)
    assert len(st) == 1, st
    return st[0]


def test_steim2_mseed():
    tr = _read("rust_steim2.mseed")
    i = np.arange(6000)
    assert np.array_equal(tr.data, _round(10.0 ** (1 + i // 1000) * np.sin(i / 10)))
    assert tr.id == "XX.RUST.00.GHZ"
    assert tr.stats.sampling_rate == 1e6
    assert tr.stats.starttime == UTCDateTime("2026-12-13T10:00:00.000000Z")
    m = tr.stats.mseed
    assert (m.encoding, m.byteorder, m.record_length, m.number_of_records) == ("STEIM2", ">", 4096, 3)


def test_float64_mseed():
    tr = _read("rust_float64.mseed")
    i = np.arange(1500)
    assert tr.data.dtype == np.float64
    assert np.allclose(tr.data, np.sin(i / 10) * np.exp(-i / 500) * 1e-9, rtol=1e-13, atol=0)
    assert tr.id == "XX.RUST.00.FHZ"
    assert tr.stats.sampling_rate == 2e5
    assert tr.stats.starttime == UTCDateTime("2026-12-13T10:00:00.123456Z")
    assert (tr.stats.mseed.encoding, tr.stats.mseed.number_of_records) == ("FLOAT64", 3)


def test_sac():
    tr = _read("rust_trace.sac")
    i = np.arange(1000)
    assert tr.data.dtype == np.float32
    assert np.allclose(tr.data, np.sin(i / 10) * i, rtol=1e-7, atol=1e-7)
    assert tr.id == "XX.RUST.10.BHN"
    assert tr.stats.sampling_rate == pytest.approx(100.0, rel=1e-7)
    assert abs(tr.stats.starttime - UTCDateTime("2024-02-29T23:59:59.987654Z")) < 1e-6
    assert tr.stats.sac.nvhdr == 6 and tr.stats.sac.iftype == 1 and tr.stats.sac.leven == 1
