"""SPECFEM DATA/ writers, run scripts and OUTPUT_FILES collection, against docs/specfem.md.

SPECFEM itself is not needed: the files are parsed back and checked against the layouts
the solvers read; the run scripts run against fake executables on PATH.
"""

import json
import math
import os
import re
import subprocess

import h5py
import numpy as np
import pytest

from cosim.specfem2d import SOURCE_KEYS, write_specfem2d
from cosim.specfem3d import write_specfem3d
from cosim.specfem_common import load_model, resample, template_dir
from cosim.specfem_io import collect_output_files
from cosim.testing import RHO, VP, VS, cosim_binary, write_synthetic_run

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
MODELS = os.path.join(REPO, "specfem", "models")


def _run(tmp_path, **kw):
    d = tmp_path / "run"
    d.mkdir()
    write_synthetic_run(str(d / "run.h5"), n=200, **kw)
    with h5py.File(d / "run.h5", "r+") as f:  # the attributes the Rust far stage writes
        g = f["source"]
        g.attrs["lambda"] = RHO * VP**2 - 2 * RHO * VS**2
        g.attrs["mu"] = RHO * VS**2
        g.attrs["rho"] = RHO
        g.attrs["max_antisymmetry_ratio"] = 0.0
    return str(d)


def _par(path):
    """key -> value of a Par_file (comments and positional lines skipped)."""
    out = {}
    for line in open(path):
        s = line.split("#")[0].strip()
        m = re.match(r"^([A-Za-z_0-9]+)\s*=\s*(.*)$", s)
        if m:
            assert m.group(1) not in out, f"{path}: duplicate key {m.group(1)}"
            out[m.group(1)] = m.group(2).strip()
    return out


def _values(path):
    return [line.split() for line in open(path) if line.strip() and line.lstrip()[0] not in "#!"]


def _blocks(path, first):
    blocks, cur = [], None
    for line in open(path):
        if line.startswith(first):
            cur = [line.rstrip("\n")]
            blocks.append(cur)
        elif cur is not None and line.strip():
            cur.append(line.rstrip("\n"))
    return blocks


@pytest.fixture
def run3d(tmp_path):
    run = _run(tmp_path, moment_iso=2.0, force_z=3.0)
    out = str(tmp_path / "s3")
    return run, out, write_specfem3d(run, out)


def test_specfem3d_par_file_and_mesh(run3d):
    run, out, s = run3d
    assert s["parts"] == ["cmt", "force"]
    nstep, dt = s["mesh"]["nstep"], s["mesh"]["dt"]
    for part, force in (("cmt", ".false."), ("force", ".true.")):
        data = os.path.join(out, part, "DATA")
        p = _par(os.path.join(data, "Par_file"))
        assert p["USE_EXTERNAL_SOURCE_FILE"] == ".true."
        assert p["USE_SOURCES_RECEIVERS_Z"] == ".true."
        assert p["SUPPRESS_UTM_PROJECTION"] == ".true."
        assert p["USE_FORCE_POINT_SOURCE"] == force
        assert p["USE_RICKER_TIME_FUNCTION"] == ".false."
        assert int(p["NSTEP"]) == nstep and float(p["DT"]) == pytest.approx(dt, rel=1e-6)
        assert p["NGNOD"] == "8" and p["MODEL"] == "default"
        assert int(p["NPROC"]) == 1
        # every key has a comment line above it
        lines = open(os.path.join(data, "Par_file")).read().splitlines()
        keyed = [i for i, l in enumerate(lines) if re.match(r"^[A-Za-z_0-9]+\s*=", l)]
        for i in keyed:
            j = i - 1
            while j >= 0 and re.match(r"^[A-Za-z_0-9]+\s*=", lines[j]):
                j -= 1
            assert j >= 0 and lines[j].startswith("#"), f"key on line {i + 1} has no comment block"
        assert "{{" not in open(os.path.join(data, "Par_file")).read()
        # Mesh_Par_file: the order xmeshfem3D reads
        mp = os.path.join(data, "meshfem3D_files", "Mesh_Par_file")
        keys = [m.group(1) for m in (re.match(r"^([A-Z_0-9]+)\s*=", l) for l in open(mp)) if m]
        assert keys == ["LATITUDE_MIN", "LATITUDE_MAX", "LONGITUDE_MIN", "LONGITUDE_MAX", "DEPTH_BLOCK_KM",
                        "UTM_PROJECTION_ZONE", "SUPPRESS_UTM_PROJECTION", "INTERFACES_FILE", "CAVITY_FILE",
                        "NEX_XI", "NEX_ETA", "NPROC_XI", "NPROC_ETA", "USE_REGULAR_MESH", "NDOUBLINGS",
                        "NZ_DOUBLING_1", "NZ_DOUBLING_2", "CREATE_ABAQUS_FILES", "CREATE_DX_FILES",
                        "CREATE_VTK_FILES", "SAVE_MESH_AS_CUBIT", "LOCAL_PATH", "THICKNESS_OF_X_PML",
                        "THICKNESS_OF_Y_PML", "THICKNESS_OF_Z_PML", "NMATERIALS", "NREGIONS"]
        m = _par(mp)
        assert float(m["DEPTH_BLOCK_KM"].replace("d", "e")) == pytest.approx(s["mesh"]["depth"] / 1000)
        assert int(m["NEX_XI"]) % int(m["NPROC_XI"]) == 0
        assert m["LOCAL_PATH"] == p["LOCAL_PATH"]
        data_lines = [l.split() for l in open(mp) if l[:1].isdigit()]
        assert data_lines[0] == ["1", "1500", "400", "230.94", "9999", "9999", "0", "2"]
        assert data_lines[1] == ["1", m["NEX_XI"], "1", m["NEX_ETA"], "1", str(s["mesh"]["nz"][0]), "1"]


def test_specfem3d_stf_files_and_source_blocks(run3d):
    run, out, s = run3d
    nstep = s["mesh"]["nstep"]
    cmt = _blocks(os.path.join(out, "cmt", "DATA", "CMTSOLUTION"), "PDE")
    assert [b[1].split()[-1] for b in cmt] == ["cosim_impact_Mrr", "cosim_impact_Mtt", "cosim_impact_Mpp"]
    labels = ["PDE", "event name:", "time shift:", "half duration:", "latorUTM:", "longorUTM:", "depth:",
              "Mrr:", "Mtt:", "Mpp:", "Mrt:", "Mrp:", "Mtp:"]
    for k, b in enumerate(cmt):
        assert len(b) == 14
        for line, lab in zip(b, labels):
            assert line.startswith(lab)
        vals = [float(line.split()[1]) for line in b[7:13]]
        # isotropic 2 N m -> 2e7 dyne cm in the block's own component only
        assert vals[k] == pytest.approx(2.0e7) and sum(abs(v) for v in vals) == pytest.approx(2.0e7)
        stf = os.path.join(out, "cmt", b[13])
        assert b[13].startswith("DATA/stf_cmt_") and os.path.isfile(stf)
        rows = _values(stf)
        assert len(rows) == nstep and all(len(r) == 1 for r in rows)  # no time column, NSTEP lines
        v = np.array([float(r[0]) for r in rows])
        assert v[0] == pytest.approx(0.0, abs=1e-12) and v[-1] == pytest.approx(1.0, rel=1e-6)  # moment, step-like
    fs = _blocks(os.path.join(out, "force", "DATA", "FORCESOLUTION"), "FORCE")
    assert len(fs) == 1 and len(fs[0]) == 12
    flabels = ["FORCE", "time shift:", "hdurorf0:", "latorUTM:", "longorUTM:", "depth:", "source time function:",
               "factor force source:", "component dir vect source E:", "component dir vect source N:",
               "component dir vect source Z_UP:"]
    for line, lab in zip(fs[0], flabels):
        assert line.startswith(lab)
    assert float(fs[0][7].split(":")[1].replace("d", "e")) == pytest.approx(3.0)
    assert [float(fs[0][i].split(":")[1].replace("d", "e")) for i in (8, 9, 10)] == [0.0, 0.0, 1.0]
    rows = _values(os.path.join(out, "force", fs[0][11]))
    assert len(rows) == nstep and all(len(r) == 1 for r in rows)
    # STATIONS: STA NET y x elevation burial(z)
    st = [l.split() for l in open(os.path.join(out, "cmt", "DATA", "STATIONS"))]
    assert st[0] == ["R005", "XX", "0.000000", "0.050000", "0.0", "0.000000"]
    meta = json.load(open(os.path.join(out, "cosim_processing.json")))
    assert meta["source"]["target_dt_s"] == s["mesh"]["dt"] and meta["time_offset_s"] == 0.0


def test_cmt_component_mapping(tmp_path):
    """Mrr=Mzz, Mtt=Myy, Mpp=Mxx, Mrt=-Myz, Mrp=Mxz, Mtp=-Mxy (SPECFEM3D locate_source)."""
    run = _run(tmp_path, force_z=0.0)
    with h5py.File(os.path.join(run, "run.h5"), "r+") as f:
        m = f["source/moment"][()]
        s = m[:, 0, 0] * 0 + np.clip(np.arange(m.shape[0]) / 50.0, 0, 1)
        comp = {(0, 0): 1.0, (1, 1): 2.0, (2, 2): 3.0, (0, 1): 4.0, (0, 2): 5.0, (1, 2): 6.0}
        m[:] = 0
        for (i, j), v in comp.items():
            m[:, i, j] = m[:, j, i] = v * s
        f["source/moment"][...] = m
    s3 = write_specfem3d(run, str(tmp_path / "o"))
    assert s3["parts"] == ["cmt"]
    want = {"Mrr": 3.0, "Mtt": 2.0, "Mpp": 1.0, "Mrt": -6.0, "Mrp": 5.0, "Mtp": -4.0}
    for b in _blocks(str(tmp_path / "o" / "cmt" / "DATA" / "CMTSOLUTION"), "PDE"):
        name = b[1].split("_")[-1]
        k = ["Mrr", "Mtt", "Mpp", "Mrt", "Mrp", "Mtp"].index(name)
        peak = float(b[7 + k].split()[1]) / 1e7  # dyne cm -> N m
        v = np.array([float(r[0]) for r in _values(str(tmp_path / "o" / "cmt" / b[13]))])
        assert peak * v[-1] == pytest.approx(want[name], rel=1e-6), name


def test_layered_model_3d_and_2d(tmp_path):
    run = _run(tmp_path)
    model = os.path.join(MODELS, "layered.toml")
    s = write_specfem3d(run, str(tmp_path / "o3"), model=model, nproc=2)
    mp = str(tmp_path / "o3" / "force" / "DATA" / "meshfem3D_files" / "Mesh_Par_file")
    lines = [l.split() for l in open(mp) if l[:1].isdigit()]
    assert [l[0] for l in lines[:2]] == ["1", "2"] and lines[0][2] == "250"
    nz = s["mesh"]["nz"]
    # regions from the bottom: half-space (material 2) first
    assert lines[2][4:] == ["1", str(nz[1]), "2"] and lines[3][4:] == [str(nz[1] + 1), str(nz[0] + nz[1]), "1"]
    inter = _values(str(tmp_path / "o3" / "force" / "DATA" / "meshfem3D_files" / "interfaces.dat"))
    assert inter[0] == ["2"] and inter[-2:] == [[str(nz[1])], [str(nz[0])]]
    z1 = float(open(str(tmp_path / "o3" / "force" / "DATA" / "meshfem3D_files" / "interface_01.dat")).readline())
    assert z1 == pytest.approx(-0.05)
    assert _par(str(tmp_path / "o3" / "force" / "DATA" / "Par_file"))["NPROC"] == "2"
    s2 = write_specfem2d(run, str(tmp_path / "o2"), model=model)
    p = _par(str(tmp_path / "o2" / "DATA" / "Par_file"))
    assert p["nbmodels"] == "2" and p["nbregions"] == "2"
    name, layers, mesh = load_model(model)
    assert len(layers) == 2 and layers[1]["thickness"] == 0.0 and s2["model"]["name"] == name


def test_specfem2d_axisym(tmp_path):
    run = _run(tmp_path, moment_iso=2.0, force_z=3.0)
    out = str(tmp_path / "s2")
    s = write_specfem2d(run, out)
    data = os.path.join(out, "DATA")
    p = _par(os.path.join(data, "Par_file"))
    want = {"AXISYM": ".true.", "P_SV": ".true.", "xmin": "0.d0", "absorbleft": ".false.",
            "PML_BOUNDARY_CONDITIONS": ".true.", "STACEY_ABSORBING_CONDITIONS": ".false.",
            "ADD_PERIODIC_CONDITIONS": ".false.", "NOISE_TOMOGRAPHY": "0", "setup_with_binary_database": "0",
            "USE_TRICK_FOR_BETTER_PRESSURE": ".false.", "use_existing_STATIONS": ".true.", "NSOURCES": "1",
            "absorbtop": ".false.", "read_external_mesh": ".false."}
    for k, v in want.items():
        assert p[k] == v, k
    nstep, dt = int(p["NSTEP"]), float(p["DT"])
    assert nstep == s["mesh"]["nstep"]
    # SOURCE: 16 positional key = value lines in SPECFEM2D's order, no comments
    src = open(os.path.join(data, "SOURCE")).read().splitlines()
    assert len(src) == 16
    kv = [tuple(x.strip() for x in line.split("=", 1)) for line in src]
    assert [k for k, _ in kv] == SOURCE_KEYS
    d = dict(kv)
    assert d["source_type"] == "1" and d["time_function_type"] == "8"
    assert float(d["f0"]) > 0 and float(d["f0"]) == pytest.approx(1.2 / (10 * dt), rel=1e-6)
    # factor: the 3-D point force per radian, peak / (2 pi) (SPECFEM2D's AXISYM system is
    # integrated over r dr dz; measured against Lamb's problem in specfem/reference/)
    assert float(d["anglesource"]) == 180.0 and float(d["factor"]) == pytest.approx(3.0 / (2 * math.pi), rel=1e-6)
    assert d["xs"] == "0.000000"
    # STF: two columns at exactly DT, exactly NSTEP lines, no '#' header
    raw = open(os.path.join(data, "stf_Fz.txt")).read().splitlines()
    assert len(raw) == nstep and not any(l.lstrip().startswith("#") for l in raw)
    arr = np.array([[float(x) for x in l.split()] for l in raw])
    assert arr.shape == (nstep, 2)
    assert np.allclose(np.diff(arr[:, 0]), dt, rtol=1e-6)
    assert d["name_of_source_file"] == "./DATA/stf_Fz.txt"
    # STATIONS: no '#' lines, 6 fields, x = range
    st = open(os.path.join(data, "STATIONS")).read().splitlines()
    assert st and not any(l.lstrip().startswith("#") for l in st)
    assert [l.split()[:3] for l in st][0] == ["R005", "XX", "0.050000"] and all(len(l.split()) == 6 for l in st)
    # only the vertical force: the moment is reported as left out
    assert set(s["dropped"]) == {"Mxx", "Myy", "Mzz"} and "only the vertical force" in s["axisym_note"]
    meta = json.load(open(os.path.join(out, "cosim_processing.json")))
    assert meta["time_offset_s"] == pytest.approx(10 * dt)
    inter = _values(os.path.join(data, "interfaces.dat"))
    assert inter[0] == ["2"] and float(inter[2][0].replace("d", "e")) == 0.0


def test_resample_anti_alias():
    """Downsampling low-passes (a tone above the new Nyquist frequency is removed), steps are kept."""
    t = np.arange(4000) * 1e-6
    step = np.clip(t / 1e-3, 0, 1)
    tone = 0.1 * np.sin(2 * np.pi * 200e3 * t)  # 200 kHz, above 0.5 / 4e-6 = 125 kHz
    r = resample(t, step + tone, 0.0, 4e-6, 1000)
    ref = resample(t, step, 0.0, 4e-6, 1000)
    assert np.max(np.abs(r - ref)[20:-20]) < 0.01
    assert ref[-1] == pytest.approx(1.0) and abs(ref[0]) < 1e-3  # zero-phase: a little ringing before the ramp


def test_cli_and_collect(tmp_path, capsys):
    from cosim.cli import main
    from cosim.writers import read_mseed

    run = _run(tmp_path, moment_iso=1.0)
    out = str(tmp_path / "s3")
    assert main(["specfem3d", run, "--out", out]) == 0
    assert main(["specfem2d", run, "--out", str(tmp_path / "s2")]) == 0
    assert "only the vertical force F_z" in capsys.readouterr().out
    # fake SPECFEM output in both parts: the collector adds them
    s = json.load(open(os.path.join(out, "cosim_processing.json")))
    dt, n = s["mesh"]["dt"], 50
    for part, amp in (("cmt", 1.0), ("force", 2.0)):
        o = os.path.join(out, part, "OUTPUT_FILES")
        os.makedirs(o)
        tt = np.arange(n) * dt
        np.savetxt(os.path.join(o, "XX.R005.BXZ.semd"), np.column_stack([tt, amp * np.ones(n)]))
    mseed = str(tmp_path / "t.mseed")
    assert main(["collect", out, "--out", mseed]) == 0
    st = read_mseed(mseed)
    assert len(st) == 1 and np.allclose(st[0].data, 3.0)
    assert st[0].stats.coordinates["x"] == pytest.approx(0.05)
    assert collect_output_files(os.path.join(out, "cmt", "OUTPUT_FILES"))[0].data[0] == 1.0
    assert main(["specfem3d", run, "--out", out, "--model", str(tmp_path / "nope.toml")]) == 2


def _fake_bin(d, names, body='echo "fake $0 ok"'):
    os.makedirs(d, exist_ok=True)
    for n in names:
        p = os.path.join(d, n)
        with open(p, "w") as f:
            f.write(f"#!/bin/sh\n{body}\n")
        os.chmod(p, 0o755)


def _script_env(bin_dir):
    env = dict(os.environ)
    env["PATH"] = bin_dir + ":/usr/bin:/bin"
    env.pop("SPECFEM3D_BIN", None)
    env.pop("SPECFEM2D_BIN", None)
    return env


def test_run_script_3d_detection_and_error_scan(tmp_path):
    run = _run(tmp_path)
    out = str(tmp_path / "s3")
    write_specfem3d(run, out)
    script = os.path.join(out, "run_specfem3d.sh")
    empty = str(tmp_path / "empty")
    os.makedirs(empty)
    r = subprocess.run(["bash", script], env=_script_env(empty), capture_output=True, text=True, timeout=30)
    assert r.returncode == 2 and "not found on PATH" in r.stderr and "xspecfem3D" in r.stderr
    # fake SPECFEM and mpirun: mpirun -np N exe -> exe
    fb = str(tmp_path / "bin")
    _fake_bin(fb, ["mpirun"], body='shift 2; exec "$@"')
    _fake_bin(fb, ["xmeshfem3D", "xgenerate_databases"])
    _fake_bin(fb, ["xspecfem3D"], body='echo "Error reading Par_file parameter USE_SOURCES_RECEIVERS_Z"; exit 0')
    r = subprocess.run(["bash", script], env=_script_env(fb), capture_output=True, text=True, timeout=30)
    assert r.returncode == 1 and "SPECFEM reported an error" in r.stderr  # SPECFEM exits 0 on fatal errors
    _fake_bin(fb, ["xspecfem3D"], body='mkdir -p OUTPUT_FILES; echo "0 0" > OUTPUT_FILES/XX.R005.BXZ.semd; echo done')
    r = subprocess.run(["bash", script], env=_script_env(fb), capture_output=True, text=True, timeout=30)
    assert r.returncode == 0, r.stderr
    assert os.path.isfile(os.path.join(out, "force", "OUTPUT_FILES", "XX.R005.BXZ.semd"))


def test_run_script_2d_error_message_file(tmp_path):
    run = _run(tmp_path)
    out = str(tmp_path / "s2")
    write_specfem2d(run, out)
    script = os.path.join(out, "run_specfem2d.sh")
    r = subprocess.run(["bash", script], env=_script_env(str(tmp_path)), capture_output=True, text=True,
                       timeout=30)
    assert r.returncode == 2 and "xmeshfem2D" in r.stderr
    fb = str(tmp_path / "bin")
    _fake_bin(fb, ["mpirun"], body='shift 2; exec "$@"')
    _fake_bin(fb, ["xmeshfem2D"])
    _fake_bin(fb, ["xspecfem2D"], body="mkdir -p OUTPUT_FILES; echo 'bad SOURCE' > OUTPUT_FILES/error_message000000.txt")
    r = subprocess.run(["bash", script], env=_script_env(fb), capture_output=True, text=True, timeout=30)
    assert r.returncode == 1 and "error_message000000.txt" in r.stderr


@pytest.mark.skipif(cosim_binary(REPO) is None, reason="the cosim binary is not built")
def test_same_sources_as_rust_exporter(tmp_path):
    """Python and `cosim export --to specfem3d|specfem2d` write the same source values."""
    run = _run(tmp_path, moment_iso=2.0, force_z=3.0)
    s = write_specfem3d(run, str(tmp_path / "py"))
    dt, nstep = s["mesh"]["dt"], s["mesh"]["nstep"]
    rust = str(tmp_path / "rs")
    r = subprocess.run([cosim_binary(REPO), "export", run, "--to", "specfem3d", "--out", rust, "--dt", repr(dt),
                        "--nstep", str(nstep)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    py_cmt = _blocks(str(tmp_path / "py" / "cmt" / "DATA" / "CMTSOLUTION"), "PDE")
    rs_cmt = _blocks(os.path.join(rust, "CMTSOLUTION"), "PDE")
    assert len(py_cmt) == len(rs_cmt)
    for a, b in zip(py_cmt, rs_cmt):
        assert a[:7] == b[:7]  # header, event name, coordinates
        for la, lb in zip(a[7:13], b[7:13]):  # the six dyne-cm values (Rust prints 2.000000e7)
            assert la.split()[0] == lb.split()[0]
            assert float(la.split()[1]) == pytest.approx(float(lb.split()[1]), rel=1e-6)
        assert a[13] == b[13]  # both write DATA/<file> (relative to the run folder)
        va = np.array([float(x[0]) for x in _values(str(tmp_path / "py" / "cmt" / a[13]))])
        vb = np.array([float(x[0]) for x in _values(os.path.join(rust, os.path.basename(b[13])))])
        assert va.shape == vb.shape and np.allclose(va, vb, atol=1e-6)
    py_f = _blocks(str(tmp_path / "py" / "force" / "DATA" / "FORCESOLUTION"), "FORCE")
    rs_f = _blocks(os.path.join(rust, "FORCESOLUTION"), "FORCE")
    assert len(py_f) == len(rs_f)
    for a, b in zip(py_f, rs_f):
        assert [x.split(":")[0] for x in a[:11]] == [x.split(":")[0] for x in b[:11]]
        num = lambda x: float(x.split(":")[1].replace("d", "e"))  # noqa: E731
        assert [num(x) for x in a[1:6] + a[7:11]] == pytest.approx([num(x) for x in b[1:6] + b[7:11]])
        va = np.array([float(x[0]) for x in _values(str(tmp_path / "py" / "force" / a[11]))])
        vb = np.array([float(x[0]) for x in _values(os.path.join(rust, os.path.basename(b[11])))])
        assert va.shape == vb.shape and np.allclose(va, vb, atol=1e-6)
    # downsampling (anti-alias filter) agrees too
    from cosim.specfem_common import RunSource
    rd = str(tmp_path / "rsd")
    r = subprocess.run([cosim_binary(REPO), "export", run, "--to", "specfem3d", "--out", rd, "--dt", "4e-05",
                        "--nstep", "60"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    _, mine = RunSource(run).component(RunSource(run).force[:, 2], 4e-5, 60)
    theirs = np.array([float(x[0]) for x in _values(os.path.join(rd, "stf_force_Z_UP.txt"))])
    assert np.allclose(mine, theirs, atol=1e-6)
    r2 = str(tmp_path / "rs2")
    r = subprocess.run([cosim_binary(REPO), "export", run, "--to", "specfem2d", "--out", r2, "--dt", repr(dt),
                        "--nstep", str(nstep)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    write_specfem2d(run, str(tmp_path / "py2"))
    fz_rs = np.loadtxt(os.path.join(r2, "stf_Fz.txt"))
    fz_py = np.loadtxt(str(tmp_path / "py2" / "DATA" / "stf_Fz.txt"))
    assert fz_rs.shape == fz_py.shape and np.allclose(fz_rs, fz_py, atol=1e-6)


def test_templates_present():
    d = template_dir()
    for rel in ("specfem3d/Par_file.template", "specfem3d/Mesh_Par_file.template", "specfem2d/Par_file.template",
                "run_specfem3d.sh", "run_specfem2d.sh", "README.md", "models/halfspace.toml",
                "models/layered.toml"):
        assert os.path.isfile(os.path.join(d, rel)), rel


def test_run_script_runs_a_serial_build_without_mpirun(tmp_path):
    """A serial build (no MPI library linked: ldd lists no libmpi) is run directly, with no
    mpirun on PATH (it used to stop with exit 2, "mpirun not found"); with NPROC > 1 it is
    refused by name, since a serial build runs one process."""
    run = _run(tmp_path)
    out = str(tmp_path / "s2")
    write_specfem2d(run, out)
    script = os.path.join(out, "run_specfem2d.sh")
    fb = str(tmp_path / "bin")
    _fake_bin(fb, ["xmeshfem2D"])
    _fake_bin(fb, ["xspecfem2D"], body='mkdir -p OUTPUT_FILES; echo "0 0" > OUTPUT_FILES/XX.R005.BXZ.semd')
    r = subprocess.run(["bash", script], env=_script_env(fb), capture_output=True, text=True, timeout=30)
    assert r.returncode == 0, r.stderr
    assert os.path.isfile(os.path.join(out, "OUTPUT_FILES", "XX.R005.BXZ.semd"))
    par = os.path.join(out, "DATA", "Par_file")
    text = open(par).read()
    open(par, "w").write(re.sub(r"(?m)^NPROC(\s*)=\s*1", r"NPROC\1= 2", text))
    r = subprocess.run(["bash", script], env=_script_env(fb), capture_output=True, text=True, timeout=30)
    assert r.returncode == 2 and "serial build" in r.stderr, r.stderr


def test_specfem2d_interfaces_file_is_found_where_the_mesher_looks(tmp_path):
    """xmeshfem2D opens './DATA/' // interfacesfile (SPECFEM2D 8.1.0,
    shared/read_interfaces_file.f90): the Par_file's value joined that way must name the
    file written (the template's './DATA/interfaces.dat' made it look for
    './DATA/./DATA/interfaces.dat' and stop)."""
    run = _run(tmp_path)
    out = str(tmp_path / "s2")
    write_specfem2d(run, out)
    name = _par(os.path.join(out, "DATA", "Par_file"))["interfacesfile"]
    assert os.path.isfile(os.path.join(out, "DATA", name)), name
    assert not name.startswith("./DATA") and not name.startswith("DATA/")
