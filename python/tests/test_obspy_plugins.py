"""obspy.read on run files and SPECFEM ASCII seismograms (cosim/obspy_plugins.py).

The plugins are registered by the package's entry points (python/pyproject.toml);
these tests run on the installed package, so they also check the registration.
A run file that ``cosim run`` wrote is read in test_cosim_run.py.
"""

import io
import os
import shutil

import h5py
import numpy as np
import obspy
import pytest
from obspy.core.util.base import ENTRY_POINTS

from cosim.obspy_plugins import is_cosim_run, is_specfem_ascii, read_cosim_run, read_specfem
from cosim.runfile import read_run, read_source
from cosim.specfem_io import read_specfem_ascii

from conftest import DATA

SEMD = os.path.join(DATA, "OUTPUT_FILES", "XX.S0001.BXZ.semd")


def _stats_without_format(tr):
    s = dict(tr.stats)
    assert s.pop("_format") in ("COSIM_RUN", "SPECFEM_ASCII")
    return s


def test_the_formats_are_registered():
    assert "COSIM_RUN" in ENTRY_POINTS["waveform"]
    assert "SPECFEM_ASCII" in ENTRY_POINTS["waveform"]


def test_obspy_read_run_file_has_the_read_run_stats(run_file):
    st = obspy.read(run_file)
    ref = read_run(run_file)
    assert len(st) == len(ref) == 3 * 10
    for a, b in zip(st, ref):
        assert a.stats._format == "COSIM_RUN"
        assert _stats_without_format(a) == dict(b.stats)
        np.testing.assert_array_equal(a.data, b.data)
    assert st[0].stats.processing == [f"cosim 0.1.0: read_run(path={run_file!r}, sensor='r005', quantity='acc')"]


def test_obspy_read_run_file_options(run_file):
    st = obspy.read(run_file, format="COSIM_RUN", quantities=("vel",), sensors=["r010"])
    assert [tr.stats.channel for tr in st] == ["JHE", "JHN", "JHZ"]
    assert {tr.stats.cosim["sensor"] for tr in st} == {"r010"}
    st = obspy.read(run_file, quantities=("disp",), source=True)
    assert len(st) == 3 * 3 + 9
    src = st.select(station="SRC")
    for a, b in zip(src, read_source(run_file)):
        assert _stats_without_format(a) == dict(b.stats)
    head = obspy.read(run_file, headonly=True)
    assert head[0].stats.npts == 200 and head[0].data.size == 0


def test_obspy_processing_is_appended_to_the_history(run_file):
    st = obspy.read(run_file, quantities=("vel",))
    st.detrend("demean").taper(0.05)
    p = st[0].stats.processing
    assert p[0].startswith("cosim 0.1.0: read_run(")
    assert [e.split(":")[0].split()[0] for e in p[1:]] == ["ObsPy", "ObsPy"]


def test_obspy_starttime_endtime_apply(run_file):
    full = obspy.read(run_file, quantities=("vel",))
    t0 = full[0].stats.starttime
    st = obspy.read(run_file, quantities=("vel",), starttime=t0 + 5e-4, endtime=t0 + 1e-3)
    assert st[0].stats.npts == 51


def test_obspy_read_an_open_run_file(run_file):
    with open(run_file, "rb") as f:
        st = obspy.read(io.BytesIO(f.read()))
    assert len(st) == 30 and st[0].stats._format == "COSIM_RUN"


def test_obspy_read_specfem_ascii_has_the_reader_stats():
    st = obspy.read(SEMD)
    ref = read_specfem_ascii(SEMD)
    assert len(st) == 1
    assert st[0].stats._format == "SPECFEM_ASCII"
    assert _stats_without_format(st[0]) == dict(ref[0].stats)
    np.testing.assert_array_equal(st[0].data, ref[0].data)
    assert st[0].id == "XX.S0001..BXZ" and st[0].stats.cosim["quantity"] == "disp"


def test_obspy_read_specfem_glob():
    st = obspy.read(os.path.join(DATA, "OUTPUT_FILES", "*.semd"))
    assert sorted(tr.id for tr in st) == ["XX.S0001..BXX", "XX.S0001..BXZ", "XX.S0002..BXZ"]


@pytest.mark.parametrize("kind,units", [("d", "M"), ("v", "M/S"), ("a", "M/S**2"), ("p", "PA")])
def test_obspy_read_every_specfem_quantity(tmp_path, kind, units):
    p = tmp_path / f"AA.B01.HXZ.sem{kind}"
    shutil.copy(SEMD, p)
    tr = obspy.read(str(p))[0]
    assert tr.stats.units == units and tr.id == "AA.B01..HXZ"


def test_is_cosim_run(tmp_path, run_file):
    assert is_cosim_run(run_file)
    with open(run_file, "rb") as f:
        assert is_cosim_run(f)
        assert f.tell() == 0
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:  # HDF5, but not cosim's
        f["sensors/a/time"] = np.arange(3.0)
    assert not is_cosim_run(str(other))
    no_sensors = tmp_path / "far.h5"
    with h5py.File(no_sensors, "w") as f:  # cosim's, but no sensors (like far.h5)
        f.attrs["cosim_version"] = "0.1.0"
        f.create_group("source")
    assert not is_cosim_run(str(no_sensors))
    assert not is_cosim_run(SEMD)
    assert not is_cosim_run(str(tmp_path / "missing.h5"))
    assert not is_cosim_run(str(tmp_path))  # a folder
    assert not is_cosim_run(12)
    truncated = tmp_path / "cut.h5"
    truncated.write_bytes(open(run_file, "rb").read()[:100])
    assert not is_cosim_run(str(truncated))


def test_is_specfem_ascii(tmp_path):
    assert is_specfem_ascii(SEMD)
    assert not is_specfem_ascii(os.path.join(DATA, "0_dz_SU"))
    assert not is_specfem_ascii(os.path.join(DATA, "STATIONS"))
    cases = {
        "XX.A.BXZ.semd": ("1.0 2.0\n", False),  # one line: not a seismogram
        "XX.B.BXZ.semv": ("t value\n0 1\n", False),  # a header line
        "XX.C.BXZ.sema": ("0 1 2\n1 1 2\n", False),  # three columns
        "XX.D.BXZ.txt": ("0 1\n1 2\n", False),  # not a SPECFEM name
        "XX.E.BXZ.semp": ("-1.0e-04 3.0\n0.0 4.0\n", True),
        "XX.F.BXZ.semd": (b"\x89HDF\r\n\x1a\n\xff\xfe", False),  # binary
    }
    for name, (text, want) in cases.items():
        p = tmp_path / name
        if isinstance(text, bytes):
            p.write_bytes(text)
        else:
            p.write_text(text)
        assert is_specfem_ascii(str(p)) is want, name
    with open(SEMD, "rb") as f:
        assert is_specfem_ascii(f)
    assert not is_specfem_ascii(io.BytesIO(open(SEMD, "rb").read()))  # no name: nothing to name the trace
    assert not is_specfem_ascii(str(tmp_path / "XX.G.BXZ.semd"))  # missing
    assert not is_specfem_ascii(None)


def test_a_long_first_block_is_still_recognised(tmp_path):
    """the check reads the first 4 kB: a file longer than that is judged on its whole lines"""
    p = tmp_path / "XX.S1.BXZ.semd"
    t = np.arange(2000) * 1e-5
    np.savetxt(p, np.column_stack([t, np.sin(t)]))
    assert is_specfem_ascii(str(p))
    assert obspy.read(str(p))[0].stats.npts == 2000


def test_other_formats_still_go_to_obspy():
    assert obspy.read(os.path.join(DATA, "rust_trace.sac"))[0].stats._format == "SAC"
    assert obspy.read(os.path.join(DATA, "rust_steim2.mseed"))[0].stats._format == "MSEED"


def test_reader_errors_name_the_file(tmp_path):
    bad = tmp_path / "noname.semd"  # a SPECFEM suffix, but no NET.STA.CHA
    bad.write_text("0 1\n1 2\n")
    with pytest.raises(ValueError, match="NET.STA.CHA"):
        obspy.read(str(bad))
    with pytest.raises(TypeError, match="file name"):
        read_specfem(io.BytesIO(b"0 1\n"))
    with pytest.raises(TypeError, match="file name"):
        read_cosim_run(io.BytesIO(b""))
