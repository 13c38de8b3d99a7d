"""Write the small SPECFEM-layout test files in this folder (run: python make_data.py).

Provenance: synthetic, written by this script (no SPECFEM run), in the layouts
SPECFEM3D_Cartesian 4.1.1 / SPECFEM2D 8.1.0 write (see docs/specfem.md):

* ``OUTPUT_FILES/NET.STA.CHA.semd``: two ASCII columns, time (s) and value, the
  first time negative (-t0 = -2e-4 s), dt = 1e-5 s, 64 samples, a Gaussian of
  peak 1e-9 m (S0001 BXZ), 2e-9 (S0001 BXX), 0.5e-9 (S0002 BXZ);
* ``0_dz_SU``: a little-endian SU file of two traces (64 float32 samples, dt
  10 microseconds in the header, receiver x in ``gx`` with ``scalco = -1000``,
  i.e. millimetres), peaks 1 and 0.5;
* ``STATIONS``: ``STA NET y x elevation burial``, the two stations.
"""

import os

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    out = os.path.join(HERE, "OUTPUT_FILES")
    os.makedirs(out, exist_ok=True)
    dt, n, t0 = 1e-5, 64, -2e-4
    t = t0 + dt * np.arange(n)
    g = np.exp(-(((t - 1e-4) / 5e-5) ** 2))
    for name, amp in (("XX.S0001.BXZ.semd", 1e-9), ("XX.S0001.BXX.semd", 2e-9), ("XX.S0002.BXZ.semd", 0.5e-9)):
        with open(os.path.join(out, name), "w") as f:
            for ti, v in zip(t, amp * g):
                f.write(f"{ti:14.6e} {v:14.6e}\n")
    with open(os.path.join(HERE, "STATIONS"), "w") as f:
        f.write("S0001 XX 0.0 0.1 0.0 0.0\nS0002 XX 0.0 0.2 0.0 0.0\n")
    from obspy import Stream, Trace
    from obspy.core import AttribDict

    st = Stream()
    for i, (x, amp) in enumerate(((0.1, 1.0), (0.2, 0.5))):
        tr = Trace(np.require(amp * g, dtype=np.float32), header={"delta": dt})
        tr.stats.su = AttribDict()
        h = AttribDict()
        h.trace_sequence_number_within_line = i + 1
        h.scalar_to_be_applied_to_all_coordinates = -1000
        h.group_coordinate_x = int(round(x * 1000))
        h.group_coordinate_y = 0
        tr.stats.su.trace_header = h
        st.append(tr)
    st.write(os.path.join(HERE, "0_dz_SU"), format="SU", byteorder="<")


if __name__ == "__main__":
    main()
