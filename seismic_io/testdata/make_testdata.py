"""Write the obspy-made test files in this folder (see README.md).

Run once with the project's venv: .venv/bin/python seismic_io/testdata/make_testdata.py
"""

import io
import os

import numpy as np
from obspy import Trace, UTCDateTime

HERE = os.path.dirname(os.path.abspath(__file__))


def rnd(x):
    """Round half away from zero, as Rust's f64::round."""
    return np.sign(x) * np.floor(np.abs(x) + 0.5)


def main():
    i = np.arange(500)
    steim1 = rnd(10.0 ** (2 + 3 * (i // 200)) * np.sin(i / 7)).astype(np.int32)
    tr = Trace(steim1, header={"network": "XX", "station": "OBSPY", "location": "00", "channel": "LHZ",
                               "sampling_rate": 0.25, "starttime": UTCDateTime("2024-02-29T12:34:56.789012Z")})
    tr.write(os.path.join(HERE, "obspy_steim1.mseed"), format="MSEED", encoding="STEIM1", reclen=512,
             byteorder=">")

    i = np.arange(300)
    f32 = (np.sin(i / 10) * np.exp(-i / 100)).astype(np.float32)
    tr = Trace(f32, header={"network": "XX", "station": "OBSPY", "location": "01", "channel": "HHN",
                            "sampling_rate": 100.0, "starttime": UTCDateTime("2023-12-31T23:59:58.5Z")})
    tr.write(os.path.join(HERE, "obspy_float32_le.mseed"), format="MSEED", encoding="FLOAT32", reclen=512,
             byteorder="<")

    # Little-endian Steim1 and Steim2 (libmseed keeps 8- and 16-bit differences
    # in memory order), two channels in one file, concatenated.
    i = np.arange(400)
    le = rnd(10.0 ** (1 + i // 100) * np.sin(i / 3)).astype(np.int32)
    parts = []
    for cha, enc in (("HH1", "STEIM1"), ("HH2", "STEIM2")):
        tr = Trace(le.copy(), header={"network": "XX", "station": "OBSPY", "channel": cha, "sampling_rate": 50.0,
                                      "starttime": UTCDateTime("2025-01-01T00:00:00Z")})
        buf = io.BytesIO()
        tr.write(buf, format="MSEED", encoding=enc, reclen=512, byteorder="<")
        parts.append(buf.getvalue())
    with open(os.path.join(HERE, "obspy_steim_le.mseed"), "wb") as f:
        f.write(b"".join(parts))

    i = np.arange(200)
    sac = (0.5 * np.cos(i / 5)).astype(np.float32)
    tr = Trace(sac, header={"network": "XX", "station": "OBSPY", "location": "10", "channel": "BHZ",
                            "delta": 0.01, "starttime": UTCDateTime("2024-12-31T23:59:59.990123Z")})
    tr.write(os.path.join(HERE, "obspy_be.sac"), format="SAC", byteorder=">")


if __name__ == "__main__":
    main()
