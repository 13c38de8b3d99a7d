"""The readers on a ``run.h5`` that ``cosim run`` wrote (not a synthetic one).

The run is the session fixture ``cosim_run`` (conftest.py): the Rust live-stream
test case ``tests/data/live_tiny.toml`` run for 1 ms, both stages, by the debug
binary the test command builds.  Without the binary these tests fail.
"""

import h5py
import numpy as np
import obspy
import pytest

from cosim.runfile import read_run, read_source

#: components a sensor records: 3 each of acc, vel, disp, 1 of pressure (docs/run_file.md)
COMPONENTS = {"acc": 3, "vel": 3, "disp": 3, "pressure": 1}


@pytest.fixture(scope="module")
def run(cosim_run):
    return cosim_run


def test_the_run_is_complete(run):
    with h5py.File(run["run"]) as f:
        assert int(f.attrs["complete"]) == 1, f.attrs["stop_reason"]
        assert "cosim_version" in f.attrs
        names = sorted(f["sensors"])
        components = sum(COMPONENTS[q] for n in names for q in COMPONENTS if q in f["sensors"][n])
    assert names == sorted(s["name"] for s in run["config"]["sensor"])
    assert components == len(names) * sum(COMPONENTS.values())


def test_read_run_one_trace_per_sensor_component(run):
    st = read_run(run["run"])
    sensors = run["config"]["sensor"]
    assert len(st) == len(sensors) * sum(COMPONENTS.values())
    interval = run["config"]["output"]["sensor_interval"]
    for tr in st:
        assert tr.stats.delta == pytest.approx(interval, rel=1e-9)
        assert tr.stats.sampling_rate == pytest.approx(1.0 / interval, rel=1e-9)
        assert tr.stats.endtime - tr.stats.starttime == pytest.approx(run["config"]["time"]["end"], abs=interval)
        assert np.all(np.isfinite(tr.data)), tr.id
        assert tr.stats.processing[-1].startswith("cosim ")
    by_name = {s["name"]: s["position"] for s in sensors}
    for tr in st:
        pos = by_name[tr.stats.cosim["sensor"]]
        assert [tr.stats.coordinates[k] for k in "xyz"] == pytest.approx(pos)


def test_a_wave_arrives_at_the_nearest_sensor_first(run):
    st = read_run(run["run"], quantities=("vel",))
    sensors = run["config"]["sensor"]
    nearest = min(sensors, key=lambda s: np.linalg.norm(s["position"]))["name"]
    end = run["config"]["time"]["end"]

    def arrival(tr):
        """first time |v| exceeds 5 % of its peak (s after first contact)"""
        a = np.abs(tr.data)
        return float(np.argmax(a > 0.05 * a.max())) * tr.stats.delta

    z = {tr.stats.cosim["sensor"]: tr for tr in st if tr.stats.channel.endswith("Z")}
    near = z[nearest]
    # at rest before the impact, then a motion well above rounding (the bead hits at 980 m/s)
    assert near.data[0] == 0.0
    assert np.abs(near.data).max() > 1e-2, f"{nearest}: peak vertical velocity {np.abs(near.data).max():.3g} m/s"
    t_near = arrival(near)
    assert 0.0 < t_near < end
    moving = [n for n, tr in z.items() if np.abs(tr.data).max() > 0]
    assert all(arrival(z[n]) >= t_near for n in moving), {n: arrival(z[n]) for n in moving}


def test_obspy_read_gives_the_read_run_traces(run):
    st = obspy.read(run["run"])
    ref = read_run(run["run"])
    assert len(st) == len(ref)
    for a, b in zip(st, ref):
        assert a.stats._format == "COSIM_RUN"
        sa = dict(a.stats)
        sa.pop("_format")
        assert sa == dict(b.stats)
        np.testing.assert_array_equal(a.data, b.data)


def test_read_source(run):
    src = read_source(run["run"])
    assert sorted(tr.stats.channel for tr in src) == sorted(
        ["FX", "FY", "FZ", "MXX", "MYY", "MZZ", "MXY", "MXZ", "MYZ"])
    interval = run["config"]["coupling"]["interval"]
    for tr in src:
        assert tr.stats.delta == pytest.approx(interval, rel=1e-9)
        assert np.all(np.isfinite(tr.data)), tr.id
        assert tr.stats.cosim["seismic_moment"] > 0
    # the impact pushes the target down: the vertical force is not zero
    fz = src.select(channel="FZ")[0].data
    assert np.abs(fz).max() > 0
    # the same traces through obspy.read(..., source=True)
    st = obspy.read(run["run"], quantities=(), source=True)
    assert [tr.id for tr in st] == [tr.id for tr in src]
