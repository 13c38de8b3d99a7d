"""``cosim-py report``: ``report.md`` and its figures for a run folder.

The run is the session fixture ``cosim_run`` (conftest.py): the Rust live-stream
test case run for 1 ms, both stages, by the debug binary.  Each test copies
what it needs of that folder into its own ``tmp_path`` (the fixture's folder is
shared and stays as the run wrote it).
"""

import json
import os
import re
import shutil
import struct

import h5py
import numpy as np
import pytest

from cosim import report as rp
from cosim.cli import main
from cosim.runfile import RunFileError

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
NUMBER = re.compile(r"[-+]?(?:inf|\d+\.?\d*(?:[eE][-+]?\d+)?)")


def copy_run(cosim_run, dest, files=None):
    """Copy the run folder (or only ``files`` of it) into ``dest``; returns ``dest`` as str."""
    os.makedirs(dest, exist_ok=True)
    for name in files or sorted(os.listdir(cosim_run["dir"])):
        src = os.path.join(cosim_run["dir"], name)
        if os.path.isfile(src):
            shutil.copy2(src, os.path.join(dest, name))
    return str(dest)


def png_size(path):
    """(width, height) from a PNG's IHDR chunk; fails unless the file is a PNG."""
    with open(path, "rb") as f:
        head = f.read(33)
    assert head[:8] == PNG_SIGNATURE, f"{path} is not a PNG"
    assert head[12:16] == b"IHDR", f"{path}: no IHDR chunk first"
    return struct.unpack(">II", head[16:24])


def table_rows(md):
    """``{from-cell: (quantity, value)}`` of every three-column table row of the report."""
    rows = {}
    for line in md.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split(" | ")]
        if line.startswith("| ") and len(cells) == 3 and cells[0] != "quantity":
            rows[cells[2]] = (cells[0], cells[1])
    return rows


def numbers(text):
    return [float(x) for x in NUMBER.findall(text)]


def referenced_pngs(md):
    return re.findall(r"\]\(([^)\s]+\.png)\)", md)


@pytest.fixture(scope="module")
def reported(cosim_run, tmp_path_factory):
    """The real run folder copied, and ``cosim-py report`` run on it (report into the folder)."""
    d = copy_run(cosim_run, tmp_path_factory.mktemp("report") / "run")
    assert main(["report", d]) == 0
    with open(os.path.join(d, "report.md"), encoding="utf-8") as f:
        md = f.read()
    return {"dir": d, "md": md}


def test_the_report_shows_every_figure_and_each_exists(reported):
    d, md = reported["dir"], reported["md"]
    refs = referenced_pngs(md)
    for name in rp.FIGURES:
        assert f"]({name})" in md, f"report.md does not show {name}"
    for ref in refs:
        path = ref if os.path.isabs(ref) else os.path.join(d, ref)
        assert os.path.isfile(path), f"report.md refers to {ref}, which is not there"
        w, h = png_size(path)
        assert 600 <= w <= 4000 and 300 <= h <= 4000, f"{ref}: {w} x {h} px"
        assert os.path.getsize(path) > 20_000, f"{ref}: only {os.path.getsize(path)} bytes"
    leftovers = [n for n in os.listdir(d) if n.endswith(".partial")]
    assert not leftovers, f"temporary files left behind: {leftovers}"


def test_sections_in_order_and_one_caption_line_per_figure(reported):
    md = reported["md"]
    heads = ["# Run report", "## Summary", "### Impact outcome", "### Energy error", "### Equivalent source",
             "## Waveforms", "## Peak pressure", "## Energy", "## Source", "## Checks"]
    at = [md.index("\n" + h) if i else md.index(h) for i, h in enumerate(heads)]
    assert at == sorted(at), "sections out of order"
    lines = md.splitlines()
    for name in rp.FIGURES:
        i = lines.index(f"![{name}]({name})")
        assert lines[i + 1] == "" and lines[i + 2].startswith("*") and lines[i + 2].endswith("*")
        assert lines[i + 3] == "", f"{name}: more than one caption line"


def test_header_numbers_are_the_files_attributes(reported):
    d, md = reported["dir"], reported["md"]
    rows = table_rows(md)
    with h5py.File(os.path.join(d, "run.h5")) as f:
        root = {k: f.attrs[k] for k in f.attrs}
    stats = json.loads(root["stats"])
    with h5py.File(os.path.join(d, "far.h5")) as f:
        src = {k: f["source"].attrs[k] for k in f["source"].attrs}

    def check(where, expected):
        assert where in rows, f"no header row from {where}; rows: {sorted(rows)}"
        got = numbers(rows[where][1])
        assert got, f"{where}: no number in {rows[where][1]!r}"
        assert got[0] == pytest.approx(float(expected), rel=1e-3, abs=1e-12), (where, rows[where])
        return got

    for k in rp.OUTCOME:
        check(f"run.h5 `{k}`", root[k])
    check("run.h5 stats.outcome `bead_depth_max`", stats["outcome"]["bead_depth_max"])
    check("run.h5 stats `max_energy_error`", stats["max_energy_error"])
    for k in ("seismic_moment", "peak_scalar_moment", "corner_frequency", "seismic_efficiency",
              "horizontal_over_vertical", "momentum_ratio", "radiated_energy"):
        check(f"far.h5 /source `{k}`", src[k])
    lo, hi = check("far.h5 /source `band_low_hz`, `band_high_hz`", src["band_low_hz"])[:2]
    assert hi == pytest.approx(float(src["band_high_hz"]), rel=1e-3)
    surface, radius = rows["far.h5 /source `coupling_surface`, `coupling_radius`"][1].split(", ")
    assert surface == src["coupling_surface"]
    assert numbers(radius)[0] == pytest.approx(float(src["coupling_radius"]), rel=1e-3)
    verdict = rows["far.h5 /source `valid`"][1]
    assert verdict.startswith("valid by" if int(src["valid"]) == 1 else "NOT valid"), verdict
    # the energy error computed from /energy is the file's too
    with h5py.File(os.path.join(d, "run.h5")) as f:
        energy = {k: f["energy"][k][()] for k in f["energy"]}
    err = np.max(np.abs(rp.relative_energy_error(energy)))
    check("run.h5 /energy", err)
    # what ran: the config's hash and the run's state
    import hashlib

    assert hashlib.sha256(root["config"].encode()).hexdigest()[:16] in md
    assert ("complete (" + root["stop_reason"]) in md


def test_checks_are_the_ones_the_far_stage_recorded(reported):
    d, md = reported["dir"], reported["md"]
    with h5py.File(os.path.join(d, "far.h5")) as f:
        checks = json.loads(f["source"].attrs["validity_json"])["checks"]
    section = md[md.index("\n## Checks"):]
    assert [c["name"] for c in checks] == ["linearity", "radius invariance", "valid band"]
    for c in checks:
        line = f"- **{c['name']}: {'passed' if c['passed'] else 'FAILED'}**: {c['detail']}"
        assert line in section, f"checks lack {line!r}"


def test_a_rerun_gives_the_same_bytes(reported, tmp_path):
    out = tmp_path / "again"
    r = rp.write_report(reported["dir"], out=str(out))
    assert len(r["figures"]) == 4
    for name in rp.FIGURES:
        with open(os.path.join(reported["dir"], name), "rb") as a, open(out / name, "rb") as b:
            assert a.read() == b.read(), f"{name} differs on a rerun"
    # the report itself differs only where it names another output folder's link to source.png
    text = (out / "report.md").read_text()
    assert text.replace(os.path.join(reported["dir"], "source.png"), "source.png") == reported["md"]


def test_without_far_h5_the_report_says_so(cosim_run, tmp_path):
    d = copy_run(cosim_run, tmp_path / "run", files=["run.h5"])
    r = rp.write_report(d)
    md = open(r["report"]).read()
    assert any(m.startswith("far.h5 (") for m in r["missing"]), r["missing"]
    assert "**Missing from this run folder:** " in md and "far.h5 (the far field did not write its file" in md
    # a two-stage run copies /source into run.h5: the source comes from there, named as such
    assert "run.h5 /source `seismic_moment`" in table_rows(md)
    for ref in referenced_pngs(md):
        png_size(os.path.join(d, ref))


def test_without_any_source_the_far_field_did_not_run(cosim_run, tmp_path):
    d = copy_run(cosim_run, tmp_path / "run")
    rp.write_report(d)
    assert os.path.exists(os.path.join(d, "report_source.png"))
    os.remove(os.path.join(d, "far.h5"))
    with h5py.File(os.path.join(d, "run.h5"), "a") as f:
        del f["source"]
    r = rp.write_report(d)
    md = open(r["report"]).read()
    assert "The far field did not run" in md
    assert "report_source.png" not in md
    assert not os.path.exists(os.path.join(d, "report_source.png")), "a stale figure of the last report stayed"
    assert "no checks: the far field did not run" in md
    assert [os.path.basename(p) for p in r["figures"]] == list(rp.FIGURES[:3])


def test_without_sensors_or_outcome_the_report_says_what_is_missing(cosim_run, tmp_path):
    d = copy_run(cosim_run, tmp_path / "run", files=["run.h5"])
    with h5py.File(os.path.join(d, "run.h5"), "a") as f:
        del f["sensors"]
        for k in rp.OUTCOME:
            del f.attrs[k]
    r = rp.write_report(d)
    md = open(r["report"]).read()
    assert "sensors (/sensors)" in r["missing"]
    assert "No waveforms: the run file records no sensors" in md
    assert "report_waveforms.png" not in md
    # the outcome falls back on the stats JSON, said so
    assert "run.h5 stats.outcome `beta`" in table_rows(md)
    assert "the outcome is shown from `stats.outcome`" in md
    # the peak-pressure figure still comes from /peak
    assert "](report_peak_pressure.png)" in md
    with h5py.File(os.path.join(d, "run.h5"), "a") as f:
        stats = json.loads(f.attrs["stats"])
        del stats["outcome"]
        f.attrs["stats"] = json.dumps(stats)
    r = rp.write_report(d)
    md = open(r["report"]).read()
    assert "The impact outcome is not recorded in run.h5" in md
    assert any(m.startswith("impact outcome (") for m in r["missing"])


@pytest.mark.parametrize("case", ["absent", "partial", "garbage"])
def test_a_bad_run_h5_is_an_error_naming_the_file(tmp_path, capsys, case):
    run = tmp_path / "run.h5"
    if case == "partial":
        (tmp_path / "run.h5.partial").write_bytes(b"")
    elif case == "garbage":
        run.write_text("not hdf5\n")
    with pytest.raises(RunFileError, match=re.escape(str(run))):
        rp.write_report(str(tmp_path))
    assert main(["report", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("cosim-py report: error: ") and str(run) in err
    if case == "partial":
        assert "run.h5.partial" in err
    assert not (tmp_path / "report.md").exists()


def test_a_failure_half_way_leaves_no_report(cosim_run, tmp_path, monkeypatch):
    d = copy_run(cosim_run, tmp_path / "run", files=["run.h5", "far.h5"])

    def boom(*args, **kwargs):
        raise RuntimeError("drawing failed")

    # write_report draws through the names its module imported
    monkeypatch.setattr(rp.document, "plot_energy", boom)
    with pytest.raises(RuntimeError, match="drawing failed"):
        rp.write_report(d)
    assert not os.path.exists(os.path.join(d, "report.md"))
    assert not [n for n in os.listdir(d) if n.endswith(".partial")]


def test_out_folder_leaves_the_run_folder_alone(cosim_run, tmp_path):
    d = copy_run(cosim_run, tmp_path / "run", files=["run.h5", "far.h5"])
    before = sorted(os.listdir(d))
    out = tmp_path / "elsewhere" / "report"
    assert main(["report", d, "--out", str(out)]) == 0
    assert sorted(os.listdir(d)) == before
    assert sorted(os.listdir(out)) == sorted(["report.md", *rp.FIGURES])
