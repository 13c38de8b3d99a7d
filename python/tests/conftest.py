import os
import re
import subprocess
import time

import pytest

DATA = os.path.join(os.path.dirname(__file__), "data")
REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
#: the config of the real run: the Rust live-stream test case (the quick pumice
#: example cut to a 0.3 m sector, coarse mesh, no gravity), run for TINY_END
TINY_CONFIG = os.path.join(REPO, "tests", "data", "live_tiny.toml")
#: s, time.end of the real run: long enough for the wave to reach the sensors
#: near the impact (the case's own 0.2 ms is cut for the live stream); about a
#: second in a debug build
TINY_END = 1.0e-3


@pytest.fixture
def run_file(tmp_path):
    from cosim.testing import write_synthetic_run

    p = tmp_path / "run.h5"
    write_synthetic_run(str(p), n=200)
    return str(p)


@pytest.fixture(scope="session")
def require_pyfk():
    """pyfk is part of the set-up (scripts/setup.sh installs it or fails): its tests
    fail without it, they do not skip."""
    from cosim import fk

    if not fk.HAVE_PYFK:
        pytest.fail(f"{fk.PYFK_ERROR}. pyfk is required: its tests fail rather than skip", pytrace=False)


@pytest.fixture(scope="session")
def cosim_run(tmp_path_factory):
    """A run that ``cosim run`` (both stages) wrote: ``{"dir", "run", "config", "binary", "stdout",
    "stderr"}`` with ``config`` the parsed TOML.  Fails (does not skip) without the binary:
    the test command builds it (``cargo test --workspace``) before pytest."""
    import tomllib

    from cosim.testing import cosim_binary

    binary = cosim_binary(REPO, debug_first=True)
    if binary is None:
        pytest.fail(f"no cosim binary in {REPO}/target/debug or target/release (or $COSIM_BIN, PATH): build it "
                    "with `cargo build` (scripts/test.sh builds it before pytest)", pytrace=False)
    d = tmp_path_factory.mktemp("cosim_run")
    with open(TINY_CONFIG) as f:
        text = f.read()
    text, n = re.subn(r"(?m)^end = .*$", f"end = {TINY_END!r}", text)
    assert n == 1, f"{TINY_CONFIG}: no single `end = ` line (time.end) to set"
    config = d / "tiny.toml"
    config.write_text(text)
    env = dict(os.environ, IOX2_LOG_LEVEL=os.environ.get("IOX2_LOG_LEVEL", "Error"))
    t0 = time.monotonic()
    r = subprocess.run([binary, "run", "--config", str(config), "--out", str(d / "out")], cwd=d, env=env,
                       capture_output=True, text=True, timeout=300)
    if r.returncode != 0:
        pytest.fail(f"{binary} run --config {config} failed ({r.returncode}) after {time.monotonic() - t0:.1f} s:\n"
                    f"{r.stderr[-3000:]}", pytrace=False)
    run = d / "out" / "run.h5"
    assert run.is_file(), f"{binary} run wrote no {run}"
    with open(config, "rb") as f:
        cfg = tomllib.load(f)
    return {"dir": str(d / "out"), "run": str(run), "config": cfg, "binary": binary,
            "stdout": r.stdout, "stderr": r.stderr}
