"""Comparison: zero misfit for identical traces; a known shift and gain are recovered."""

import numpy as np
import pytest
from obspy import Stream, Trace

from cosim.cli import compare_main
from cosim.compare import compare_streams, compare_traces
from cosim.writers import write_mseed


def _pulse(shift=0.0, gain=1.0, dt=1e-5, n=2000):
    t = np.arange(n) * dt
    x = gain * np.sin(2 * np.pi * 3000 * (t - 0.008 - shift)) * np.exp(-(((t - 0.008 - shift) / 6e-4) ** 2))
    return Trace(x, header={"delta": dt, "station": "R005", "channel": "JHZ", "network": "XX"})


def test_identical_traces():
    r = compare_traces(_pulse(), _pulse())
    assert r["lag"] == 0.0 and r["l2"] == 0.0 and r["envelope"] == 0.0 and r["phase"] == 0.0
    assert r["cc"] == pytest.approx(1.0, abs=1e-12)


def test_known_shift_and_gain():
    shift, gain = 3.7e-4, 0.6  # 37 samples, and a gain
    r = compare_traces(_pulse(shift, gain), _pulse())
    print(f"shift error {r['lag'] - shift:.3e} s, gain error {r['gain'] - gain:.3e}")
    assert r["lag"] == pytest.approx(shift, abs=1e-7)
    assert r["gain"] == pytest.approx(gain, rel=1e-3)
    assert r["cc"] > 0.999
    # a pure gain: envelope misfit (global norm) = gain - 1, phase misfit 0
    g = compare_traces(_pulse(0.0, 1.5), _pulse())
    assert g["envelope"] == pytest.approx(0.5, abs=0.02)
    assert abs(g["phase"]) < 1e-6
    assert g["l2"] == pytest.approx(0.5, rel=1e-9)


def test_cli_on_files(tmp_path, capsys):
    a, b = str(tmp_path / "a.mseed"), str(tmp_path / "b.mseed")
    write_mseed(Stream([_pulse(2e-4, 1.2)]), a)
    write_mseed(Stream([_pulse()]), b)
    assert compare_main([a, b, "--out", str(tmp_path / "out")]) == 0
    assert "R005" in capsys.readouterr().out
    assert (tmp_path / "out" / "R005.JHZ.png").exists()
    assert (tmp_path / "out" / "table.csv").read_text().startswith("station,channel")


def test_no_match_is_a_clear_error():
    a = Stream([_pulse()])
    b = Stream([_pulse()])
    b[0].stats.station = "OTHER"
    with pytest.raises(ValueError, match="no traces match"):
        compare_streams(a, b)


def _tagged(channel, quantity=None, units=None, station="R005", data=None):
    tr = _pulse() if data is None else Trace(np.asarray(data, float), header={"delta": 1e-5})
    tr.stats.update({"station": station, "channel": channel, "network": "XX"})
    if quantity:
        tr.stats.cosim = {"quantity": quantity}
    if units:
        tr.stats.units = units
    return tr


def test_specfem_x_y_meet_run_e_n():
    """SPECFEM3D_Cartesian X, Y, Z (east, north, up) are the run's E, N, Z."""
    from cosim.compare import match

    a = Stream([_tagged(c, units="M/S") for c in ("BXX", "BXY", "BXZ")])
    b = Stream([_tagged(i + o, q) for q, i in (("acc", "JN"), ("vel", "JH"), ("disp", "JX"))
                for o in "ENZ"])
    pairs = [(x.stats.channel, y.stats.channel) for x, y in match(a, b)]
    assert pairs == [("BXX", "JHE"), ("BXY", "JHN"), ("BXZ", "JHZ")]


def test_collect_output_against_run_file(tmp_path, capsys):
    """SPECFEM velocity collected to MiniSEED against run.h5: all three components, the velocity ones.

    Before: only Z was compared, and the X of BXZ was read as displacement (JXZ)."""
    import os

    from cosim.cli import main
    from cosim.testing import write_synthetic_run

    def disp(t, r):
        g = np.exp(-(((t - 5e-4) / 1e-4) ** 2))
        return np.column_stack([1e-6 * g, -0.5e-6 * np.roll(g, 20), 0.3e-6 * np.roll(g, 40)])

    run = str(tmp_path / "run.h5")
    write_synthetic_run(run, n=200, ranges=(0.05,), sensor_disp=disp)
    o = tmp_path / "s3d" / "OUTPUT_FILES"
    o.mkdir(parents=True)
    t = np.arange(200) * 1e-5
    d = disp(t, 0.05)
    v = np.gradient(d, 1e-5, axis=0)
    for i, c in enumerate("XYZ"):
        np.savetxt(str(o / f"XX.R005.BX{c}.semd"), np.column_stack([t, d[:, i]]))
        np.savetxt(str(o / f"XX.R005.BX{c}.semv"), np.column_stack([t, v[:, i]]))
    mseed = str(tmp_path / "s3d.mseed")
    assert main(["collect", str(tmp_path / "s3d"), "--out", mseed, "--quantity", "vel"]) == 0
    assert compare_main([mseed, run, "--out", str(tmp_path / "cmp")]) == 0
    rows = [r.split(",") for r in (tmp_path / "cmp" / "table.csv").read_text().split("\n")[1:] if r]
    assert [(r[1], r[2]) for r in rows] == [("BXX", "JHE"), ("BXY", "JHN"), ("BXZ", "JHZ")]
    for r in rows:
        assert float(r[3]) > 0.9999 and float(r[5]) == pytest.approx(1.0, rel=1e-6), r
    assert os.path.exists(tmp_path / "cmp" / "R005.BXY.png")


def test_quantity_never_from_the_channel_letter():
    """A velocity in channel BXZ (instrument letter X) against a displacement JXZ: refused, both named."""
    a = Stream([_tagged("BXZ", units="M/S")])
    b = Stream([_tagged("JXZ", "disp", "M")])
    with pytest.raises(ValueError, match=r"XX.R005..BXZ \(vel\).*XX.R005..JXZ \(disp\)"):
        compare_streams(a, b)


def test_unknown_quantity_is_refused():
    a = Stream([_tagged("BXZ")])  # no recorded quantity, no units
    b = Stream([_tagged("JHZ", "vel", "M/S")])
    with pytest.raises(ValueError, match=r"XX.R005..BXZ \(quantity unknown\).*XX.R005..JHZ \(vel\)"):
        compare_streams(a, b)


def test_same_channel_code_pairs_by_quantity(tmp_path):
    """.semd and .semv of one station share a channel code; each meets its own quantity."""
    from cosim.compare import match
    from cosim.readers import read_any

    t = np.arange(100) * 1e-5
    for folder, kinds in (("a", "dv"), ("b", "v")):
        (tmp_path / folder).mkdir()
        for k in kinds:
            np.savetxt(str(tmp_path / folder / f"XX.R005.BXZ.sem{k}"),
                       np.column_stack([t, np.sin(2e3 * t) * (1.0 if k == "v" else 1e-3)]))
    pairs = match(read_any(str(tmp_path / "a")), read_any(str(tmp_path / "b")))
    assert [(x.stats.cosim["quantity"], y.stats.cosim["quantity"]) for x, y in pairs] == [("vel", "vel")]


def test_same_code_unknown_quantity_warns(tmp_path, capsys):
    with pytest.warns(UserWarning, match=r"quantity of XX.R005..JHZ .*cannot be told"):
        compare_streams(Stream([_pulse()]), Stream([_pulse()]))
    a, b = str(tmp_path / "a.mseed"), str(tmp_path / "b.mseed")
    write_mseed(Stream([_pulse()]), a)
    write_mseed(Stream([_pulse()]), b)
    assert compare_main([a, b]) == 0
    assert "cosim-compare: warning: quantity of XX.R005..JHZ" in capsys.readouterr().err
