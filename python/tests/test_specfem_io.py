"""SPECFEM readers on small files written in the documented layouts (see data/make_data.py)."""

import os

import numpy as np
import pytest

from cosim.readers import read_any
from cosim.specfem_io import SpecfemFormatError, collect_output_files, read_output_files, read_specfem_ascii, read_su

DATA = os.path.join(os.path.dirname(__file__), "data")


def test_ascii_output_files():
    st = read_output_files(os.path.join(DATA, "OUTPUT_FILES"))
    assert sorted(tr.id for tr in st) == ["XX.S0001..BXX", "XX.S0001..BXZ", "XX.S0002..BXZ"]
    tr = st.select(id="XX.S0001..BXZ")[0]
    assert tr.stats.delta == pytest.approx(1e-5)
    assert tr.stats.units == "M"
    assert float(tr.stats.starttime - tr.stats.starttime.__class__(0)) == pytest.approx(-2e-4)
    assert np.isclose(tr.data.max(), 1e-9, rtol=1e-5)
    assert read_any(DATA + "/OUTPUT_FILES").count() == 3


def test_su_file():
    st = read_su(os.path.join(DATA, "0_dz_SU"), stations=os.path.join(DATA, "STATIONS"))
    assert [tr.stats.station for tr in st] == ["S0001", "S0002"]
    assert st[0].stats.delta == pytest.approx(1e-5)
    assert st[1].stats.coordinates["x"] == pytest.approx(0.2)
    assert np.isclose(st[0].data.max(), 1.0, rtol=1e-6)


def test_bad_names_and_contents(tmp_path):
    p = tmp_path / "seis.txt"
    p.write_text("0 1\n")
    with pytest.raises(SpecfemFormatError, match="seis.txt: name is not NET.STA.CHA"):
        read_specfem_ascii(str(p))
    q = tmp_path / "XX.S1.BXZ.semd"
    q.write_text("0.0 1.0 2.0\n1.0 1.0 2.0\n")
    with pytest.raises(SpecfemFormatError, match="two columns"):
        read_specfem_ascii(str(q))


def _sem(folder, name, values, dt=1e-5, t0=0.0):
    """Write one SPECFEM ASCII seismogram (time, value) into ``folder`` (created)."""
    os.makedirs(folder, exist_ok=True)
    v = np.asarray(values, dtype=float)
    np.savetxt(os.path.join(folder, name), np.column_stack([t0 + dt * np.arange(v.size), v]))


def _specfem3d_folder(out, parts=("cmt", "force"), kinds="dv", amps=(1.0, 2.0), n=20):
    """A folder laid out as cosim-py specfem3d writes it, with fake SPECFEM output in each part:
    README.txt, cosim_processing.json and a run script on top, DATA/ and logs in each part;
    ``XX.R005.BXZ.sem<k>`` = amp (disp) or 10 x amp (vel) in part i."""
    import json

    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "README.txt"), "w") as f:
        f.write("SPECFEM3D_Cartesian run folders written by cosim-py specfem3d\n")
    with open(os.path.join(out, "cosim_processing.json"), "w") as f:
        json.dump({"time_offset_s": 1e-4, "stations": [{"name": "R005", "x": 0.05, "y": 0.0, "z": 0.0}]}, f)
    with open(os.path.join(out, "run_specfem3d.sh"), "w") as f:
        f.write("#!/bin/sh\n")
    for part, amp in zip(parts, amps):
        os.makedirs(os.path.join(out, part, "DATA"), exist_ok=True)
        with open(os.path.join(out, part, "DATA", "Par_file"), "w") as f:
            f.write("NSTEP = 20\n")
        o = os.path.join(out, part, "OUTPUT_FILES")
        for k in kinds:
            _sem(o, f"XX.R005.BXZ.sem{k}", (amp if k == "d" else 10 * amp) * np.ones(n))
        with open(os.path.join(o, "output_solver.txt"), "w") as f:
            f.write("End of the simulation\n")
    return out


def test_collect_sums_parts_of_one_quantity_only(tmp_path):
    """.semd and .semv of one station share the id XX.R005..BXZ: parts are summed per quantity."""
    from cosim.specfem_io import collect_output_files

    out = _specfem3d_folder(str(tmp_path / "s3d"))
    st = collect_output_files(out, quantity="vel")
    assert len(st) == 1 and np.allclose(st[0].data, 30.0)  # 10 + 20, not 1 + 2 + 10 + 20
    tr = st[0]
    assert tr.stats.units == "M/S" and tr.stats.cosim["quantity"] == "vel"
    assert any("collect_output_files(" in p and "quantity='vel'" in p for p in tr.stats.processing)
    assert float(tr.stats.starttime - tr.stats.starttime.__class__(0)) == pytest.approx(1e-4)
    d = collect_output_files(out, quantity="disp")
    assert len(d) == 1 and np.allclose(d[0].data, 3.0) and d[0].stats.units == "M"
    assert d[0].stats.cosim["quantity"] == "disp"


def test_collect_refuses_a_missing_quantity(tmp_path):
    from cosim.specfem_io import collect_output_files

    out = _specfem3d_folder(str(tmp_path / "s2d"), parts=("cmt",), kinds="d")
    with pytest.raises(SpecfemFormatError, match=r"s2d/cmt/OUTPUT_FILES: no vel .*disp"):
        collect_output_files(out, quantity="vel")
    with pytest.raises(ValueError, match="unknown quantity 'velocity'"):
        collect_output_files(out, quantity="velocity")


def test_collect_parts_must_hold_the_same_seismograms(tmp_path):
    """A seismogram in one part only would be a part of the sum, silently."""
    from cosim.specfem_io import collect_output_files

    out = _specfem3d_folder(str(tmp_path / "s3d"), kinds="v")
    _sem(os.path.join(out, "force", "OUTPUT_FILES"), "XX.R005.BXX.semv", np.ones(20))
    with pytest.raises(SpecfemFormatError, match=r"XX.R005..BXX \(vel\).*not in .*cmt/OUTPUT_FILES"):
        collect_output_files(out)


def test_collect_cli_quantity(tmp_path, capsys):
    from cosim.cli import main
    from cosim.writers import read_mseed

    out = _specfem3d_folder(str(tmp_path / "s3d"))
    mseed = str(tmp_path / "v.mseed")
    assert main(["collect", out, "--quantity", "vel", "--out", mseed]) == 0
    st = read_mseed(mseed)
    assert len(st) == 1 and np.allclose(st[0].data, 30.0) and st[0].stats.units == "M/S"
    assert main(["collect", out, "--quantity", "disp", "--out", str(tmp_path / "d.mseed")]) == 0
    st = read_mseed(str(tmp_path / "d.mseed"))
    assert len(st) == 1 and np.allclose(st[0].data, 3.0) and st[0].stats.units == "M"
    only_d = _specfem3d_folder(str(tmp_path / "only_d"), kinds="d")
    capsys.readouterr()
    assert main(["collect", only_d, "--quantity", "acc", "--out", str(tmp_path / "a.mseed")]) == 2
    err = capsys.readouterr().err
    assert "only_d/cmt/OUTPUT_FILES: no acc" in err and "--quantity disp" in err
    assert not (tmp_path / "a.mseed").exists()


def test_read_any_specfem_run_folder(tmp_path):
    """The folder cosim-py specfem3d wrote (README.txt, json, script, parts) reads as its summed traces."""
    out = _specfem3d_folder(str(tmp_path / "s3d"))
    st = read_any(out)
    assert len(st) == 2
    by_q = {tr.stats.cosim["quantity"]: tr for tr in st}
    assert np.allclose(by_q["disp"].data, 3.0) and np.allclose(by_q["vel"].data, 30.0)
    assert read_any(out, quantities=("vel",)).count() == 1


def test_read_any_folder_skips_files_that_are_not_traces(tmp_path):
    from obspy import Stream, Trace

    from cosim.writers import write_mseed

    d = tmp_path / "traces"
    d.mkdir()
    tr = Trace(np.arange(10.0), header={"station": "R005", "channel": "JHZ", "delta": 1e-5})
    tr.stats.units = "M/S"
    write_mseed(Stream([tr]), str(d / "a.mseed"))
    (d / "README.txt").write_text("what is here\n")
    (d / "cosim_processing.json").write_text("{}\n")
    (d / "run.log").write_text("ok\n")
    st = read_any(str(d))
    assert len(st) == 1 and st[0].stats.units == "M/S"
    # SU output of SPECFEM next to its logs, read from the run folder or from OUTPUT_FILES
    o = tmp_path / "su_run" / "OUTPUT_FILES"
    o.mkdir(parents=True)
    (o / "0_dz_SU").write_bytes(open(os.path.join(DATA, "0_dz_SU"), "rb").read())
    (o / "output_solver.txt").write_text("End of the simulation\n")
    (tmp_path / "su_run" / "README.txt").write_text("a run\n")
    assert read_any(str(o)).count() == 2
    assert read_any(str(tmp_path / "su_run")).count() == 2


def test_read_any_folder_without_traces_is_a_clear_error(tmp_path):
    d = tmp_path / "notes"
    d.mkdir()
    (d / "README.txt").write_text("nothing here\n")
    (d / "Par_file").write_text("NSTEP = 10\n")
    with pytest.raises(ValueError, match=r"notes: no trace files .*skipped.*Par_file.*README.txt"):
        read_any(str(d))


def test_collect_default_takes_the_one_quantity_held(tmp_path):
    """No quantity asked: the one the folder holds is taken; two held are refused by name."""
    out = tmp_path / "OUTPUT_FILES"
    out.mkdir()
    t = np.arange(5) * 1e-3
    np.savetxt(out / "XX.S1.BXZ.semd", np.column_stack([t, np.ones(5)]))
    st = collect_output_files(str(out))
    assert [tr.stats.cosim["quantity"] for tr in st] == ["disp"]
    np.savetxt(out / "XX.S1.BXZ.semv", np.column_stack([t, 2 * np.ones(5)]))
    with pytest.raises(SpecfemFormatError, match="hold disp, vel"):
        collect_output_files(str(out))
