"""SPECFEM run plans (mesh, DT, NSTEP, record length, run-time estimate), components
zero to rounding, and the agreement of the Python writers with ``cosim export`` on them.

The ``cosim export`` tests need the ``cosim`` binary (``cargo build --release --bin
cosim``, or ``COSIM_BIN``) and are skipped without it.
"""

import json
import math
import os
import re
import subprocess

import h5py
import numpy as np
import pytest

from cosim import specfem_common
from cosim.specfem2d import write_specfem2d
from cosim.specfem3d import write_specfem3d
from cosim.testing import RHO, VP, VS, cosim_binary, write_synthetic_run
from test_specfem_writers import _blocks  # the source-block splitter of the writer tests

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def _run(tmp_path, rounding=False, **kw):
    """A synthetic run (source 2e-3 s long at 1e-5 s) with the attributes the Rust far stage writes;
    with ``rounding``, M_xy, M_yz and F_x carry 1e-14 of noise, as the summed surface integrals leave them."""
    d = tmp_path / "run"
    d.mkdir()
    write_synthetic_run(str(d / "run.h5"), n=200, **kw)
    with h5py.File(d / "run.h5", "r+") as f:
        g = f["source"]
        g.attrs["lambda"] = RHO * VP**2 - 2 * RHO * VS**2
        g.attrs["mu"] = RHO * VS**2
        g.attrs["rho"] = RHO
        g.attrs["max_antisymmetry_ratio"] = 0.0
        g.attrs["coupling_radius"] = 0.03
        g.attrs["valid"] = np.int32(1)
        if rounding:
            n = g["time"].shape[0]
            r = 1e-14 * np.sin(0.7 * np.arange(n))
            m = g["moment"][()]
            m[:, 0, 1] = m[:, 1, 0] = r
            m[:, 1, 2] = m[:, 2, 1] = -r
            g["moment"][...] = m
            fo = g["force"][()]
            fo[:, 0] = 3 * r
            g["force"][...] = fo
    return str(d)


def _stations(tmp_path, rows):
    p = tmp_path / "stations.txt"
    p.write_text("".join(f"{n} XX {x} {y} {z}\n" for n, x, y, z in rows))
    return str(p)


# ----------------------------------------------------------------------------- zero to rounding


def test_zero_relative_is_the_rust_value():
    """The Python writers and the Rust exporter use the same threshold."""
    text = open(os.path.join(REPO, "far_field", "src", "export", "mod.rs")).read()
    m = re.search(r"pub const ZERO_RELATIVE: f64 = ([0-9.eE+-]+);", text)
    assert m and float(m.group(1)) == specfem_common.ZERO_RELATIVE == 1e-9


def test_specfem3d_skips_components_zero_to_rounding(tmp_path):
    run = _run(tmp_path, rounding=True, moment_iso=2.0, force_z=3.0)
    out = tmp_path / "s3"
    s = write_specfem3d(run, str(out))
    names = [b[1].split()[-1] for b in _blocks(str(out / "cmt" / "DATA" / "CMTSOLUTION"), "PDE")]
    assert names == ["cosim_impact_Mrr", "cosim_impact_Mtt", "cosim_impact_Mpp"]
    assert len(_blocks(str(out / "force" / "DATA" / "FORCESOLUTION"), "FORCE")) == 1
    for f in ("stf_cmt_Mrt.txt", "stf_cmt_Mtp.txt"):
        assert not (out / "cmt" / "DATA" / f).exists()
    assert not (out / "force" / "DATA" / "stf_force_E.txt").exists()
    meta = json.load(open(out / "cosim_processing.json"))
    z = meta["source"]["zero_to_rounding"]
    assert set(z["skipped"]) == {"Mrt", "Mtp", "F_E"}
    assert all(0 < v < 1e-13 for v in z["skipped"].values())
    assert z["threshold_relative"] == 1e-9 and "largest" in z["rule"]
    assert set(meta["source"]["peaks"]) == {"Mrr", "Mtt", "Mpp", "F_Z_UP"}
    assert s["source"]["zero_to_rounding"]["skipped"] == z["skipped"]


def test_specfem2d_dropped_excludes_components_zero_to_rounding(tmp_path):
    run = _run(tmp_path, rounding=True, moment_iso=2.0, force_z=3.0)
    s = write_specfem2d(run, str(tmp_path / "s2"))
    assert set(s["dropped"]) == {"Mxx", "Myy", "Mzz"}
    assert set(s["zero_to_rounding"]["skipped"]) == {"Mxy", "Myz", "F_x"}
    assert "Mxy" not in s["axisym_note"].split("zero to rounding")[0]
    meta = json.load(open(tmp_path / "s2" / "cosim_processing.json"))
    assert set(meta["zero_to_rounding"]["skipped"]) == {"Mxy", "Myz", "F_x"}


# ----------------------------------------------------------------------------- plans


def test_plan_default_record_passes_the_s_wave(tmp_path):
    run = _run(tmp_path, moment_iso=2.0, force_z=3.0)
    st = _stations(tmp_path, [("A", 0.1, 0.0, 0.0), ("B", 0.0, 0.3, -0.02)])
    s = write_specfem3d(run, str(tmp_path / "s3"), stations=st)
    p = s["plan"]
    dist = math.sqrt(0.3**2 + 0.02**2)
    need = 2e-3 - 1e-5 + 1.5 * dist / VS
    assert p["duration_s"] == pytest.approx(need, rel=1e-9)
    assert (p["nstep"] - 1) * p["dt_s"] >= need - 1e-12
    assert "S wave" in p["duration_set_by"] and "B" in p["duration_set_by"]
    nex, ney, nz = p["elements"]["nex"], p["elements"]["ney"], p["elements"]["nz"]
    assert p["elements"]["total"] == nex * ney * nz
    assert p["estimated_run_s"] == pytest.approx(
        specfem_common.SECONDS_PER_ELEMENT_STEP_3D * nex * ney * nz * p["nstep"] / p["nproc"])
    meta = json.load(open(tmp_path / "s3" / "cosim_processing.json"))
    assert meta["plan"] == p


def test_plan_cli_overrides_win_over_the_model_file(tmp_path, capsys):
    from cosim.cli import main

    run = _run(tmp_path, moment_iso=2.0, force_z=3.0)
    model = tmp_path / "m.toml"
    model.write_text(f"[[layer]]\nthickness = 0.0\nvp = {VP}\nvs = {VS}\nrho = {RHO}\n"
                     "[mesh]\nfmax = 4000.0\nduration = 0.05\n")
    out = tmp_path / "s3"
    assert main(["specfem3d", run, "--out", str(out), "--model", str(model), "--plan-only"]) == 0
    text = capsys.readouterr().out
    assert not out.exists(), "--plan-only writes nothing"
    assert "4000 Hz" in text and "[mesh] fmax" in text and "0.05" in text
    assert main(["specfem3d", run, "--out", str(out), "--model", str(model), "--plan-only",
                 "--fmax", "1000", "--duration", "0.01"]) == 0
    text = capsys.readouterr().out
    assert not out.exists()
    for word in ("elements", "NSTEP", "DT", "1000 Hz", "--fmax", "--duration", "estimated run time"):
        assert word in text, (word, text)
    # the plan is printed before the folder is written, and recorded in it
    assert main(["specfem3d", run, "--out", str(out), "--model", str(model), "--fmax", "1000",
                 "--duration", "0.01"]) == 0
    text = capsys.readouterr().out
    assert text.index("estimated run time") < text.index("run folders in")
    p = json.load(open(out / "cosim_processing.json"))["plan"]
    assert p["fmax_hz"] == 1000.0 and p["duration_s"] == 0.01
    assert p["fmax_set_by"] == "--fmax" and p["duration_set_by"] == "--duration"


def test_plan_coarser_fmax_is_a_smaller_run(tmp_path):
    run = _run(tmp_path, moment_iso=2.0, force_z=3.0)
    a = write_specfem3d(run, str(tmp_path / "a"), plan_only=True)["plan"]
    b = write_specfem3d(run, str(tmp_path / "b"), plan_only=True, fmax=a["fmax_hz"] / 2)["plan"]
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()
    assert b["element_size_m"] == pytest.approx(2 * a["element_size_m"]) and b["dt_s"] > 1.9 * a["dt_s"]
    assert b["elements"]["total"] < a["elements"]["total"] / 3  # the box has at least 20 elements across
    assert b["estimated_run_s"] < a["estimated_run_s"] / 6


def test_plan_specfem2d(tmp_path, capsys):
    from cosim.cli import main

    run = _run(tmp_path, moment_iso=2.0, force_z=3.0)
    out = tmp_path / "s2"
    assert main(["specfem2d", run, "--out", str(out), "--plan-only", "--fmax", "2000", "--nproc", "2"]) == 0
    text = capsys.readouterr().out
    assert not out.exists() and "estimated run time" in text and "2000 Hz" in text
    s = write_specfem2d(run, str(out), fmax=2000.0, nproc=2)
    p = s["plan"]
    assert p["elements"]["total"] == p["elements"]["nx"] * p["elements"]["nz"]
    assert p["estimated_run_s"] == pytest.approx(
        specfem_common.SECONDS_PER_ELEMENT_STEP_2D * p["elements"]["total"] * p["nstep"] / 2)
    assert json.load(open(out / "cosim_processing.json"))["plan"] == p


# ----------------------------------------------------------------------------- cosim export


needs_cosim = pytest.mark.skipif(cosim_binary(REPO) is None, reason="the cosim binary is not built")


def _export(*args):
    return subprocess.run([cosim_binary(REPO), "export", *args], capture_output=True, text=True, timeout=60)


def _keys(path):
    out = {}
    for line in open(path):
        m = re.match(r"^([A-Z_]+)\s*=\s*(\S+)", line)
        if m:
            out[m.group(1)] = m.group(2)
    return out


@needs_cosim
def test_export_default_record_passes_the_s_wave(tmp_path):
    run = _run(tmp_path, moment_iso=2.0, force_z=3.0)
    st = _stations(tmp_path, [("N25", 0.0, 0.25, 0.0), ("A10", 0.1, 0.0, 0.0)])
    r = _export(run, "--to", "specfem3d", "--out", str(tmp_path / "e"), "--stations", st)
    assert r.returncode == 0, r.stderr
    k = _keys(tmp_path / "e" / "PAR_FILE_KEYS.txt")
    dt, nstep = float(k["DT"]), int(k["NSTEP"])
    need = 2e-3 - 1e-5 + 1.5 * 0.25 / VS
    assert dt == pytest.approx(1e-5)
    assert (nstep - 1) * dt >= need - 1e-12 and (nstep - 2) * dt < need
    assert "NSTEP = " in r.stderr and "S wave" in r.stderr and "N25" in r.stderr
    assert "highest frequency" in r.stderr
    # without receivers: the source duration
    r = _export(run, "--to", "specfem3d", "--out", str(tmp_path / "f"))
    assert r.returncode == 0, r.stderr
    assert int(_keys(tmp_path / "f" / "PAR_FILE_KEYS.txt")["NSTEP"]) == 200
    assert "source duration" in r.stderr


@needs_cosim
def test_export_duration_fmax_options(tmp_path):
    run = _run(tmp_path, moment_iso=2.0, force_z=3.0)
    r = _export(run, "--to", "specfem3d", "--out", str(tmp_path / "e"), "--duration", "0.01", "--nstep", "5")
    assert r.returncode != 0 and "--duration" in r.stderr and "--nstep" in r.stderr
    r = _export(run, "--to", "specfem3d", "--out", str(tmp_path / "e"), "--duration", "0.01", "--fmax", "3000")
    assert r.returncode == 0, r.stderr
    k = _keys(tmp_path / "e" / "PAR_FILE_KEYS.txt")
    assert float(k["DT"]) == pytest.approx(3.3e-5) and int(k["NSTEP"]) == math.ceil(0.01 / 3.3e-5) + 1
    assert "3000 Hz" in r.stderr
    # never finer than the source's step unless --dt asks
    r = _export(run, "--to", "specfem3d", "--out", str(tmp_path / "g"), "--fmax", "1e6")
    assert r.returncode == 0, r.stderr
    assert float(_keys(tmp_path / "g" / "PAR_FILE_KEYS.txt")["DT"]) == pytest.approx(1e-5)


@needs_cosim
def test_export_and_python_agree_on_rounding_zeros(tmp_path):
    run = _run(tmp_path, rounding=True, moment_iso=2.0, force_z=3.0)
    s = write_specfem3d(run, str(tmp_path / "py"))
    r = _export(run, "--to", "specfem3d", "--out", str(tmp_path / "rs"), "--dt", repr(s["mesh"]["dt"]),
                "--nstep", str(s["mesh"]["nstep"]))
    assert r.returncode == 0, r.stderr
    py = [b[1].split()[-1] for b in _blocks(str(tmp_path / "py" / "cmt" / "DATA" / "CMTSOLUTION"), "PDE")]
    rs = [b[1].split()[-1] for b in _blocks(str(tmp_path / "rs" / "CMTSOLUTION"), "PDE")]
    assert py == rs == ["cosim_impact_Mrr", "cosim_impact_Mtt", "cosim_impact_Mpp"]
    assert len(_blocks(str(tmp_path / "rs" / "FORCESOLUTION"), "FORCE")) == 1
    keys = open(tmp_path / "rs" / "PAR_FILE_KEYS.txt").read()
    assert "zero to rounding" in keys and "Mrt" in keys and "F_E" in keys
    validity = open(tmp_path / "rs" / "SOURCE_VALIDITY.txt").read()
    assert "zero to rounding" in validity and "M_xy" in validity


@needs_cosim
def test_export_and_python_specfem2d_stations_at_range(tmp_path):
    """A receiver at (0, 0.35, 0) lands at r = 0.35, one at (-0.3, 0, 0) at r = 0.3, in both writers."""
    run = _run(tmp_path, moment_iso=2.0, force_z=3.0)
    st = _stations(tmp_path, [("N35", 0.0, 0.35, 0.0), ("W30", -0.3, 0.0, 0.0)])
    write_specfem2d(run, str(tmp_path / "py"), stations=st)
    r = _export(run, "--to", "specfem2d", "--out", str(tmp_path / "rs"), "--stations", st)
    assert r.returncode == 0, r.stderr
    py = [l.split() for l in open(tmp_path / "py" / "DATA" / "STATIONS")]
    rs = [l.split() for l in open(tmp_path / "rs" / "STATIONS")]
    assert py == rs
    assert [(row[0], float(row[2])) for row in rs] == [("N35", 0.35), ("W30", 0.3)]
