"""Read SPECFEM seismograms into obspy.

ASCII seismograms
    ``NET.STA.CHA.semd`` (displacement, m), ``.semv`` (m/s), ``.sema`` (m/s**2),
    ``.semp`` (pressure, Pa): two columns, time (s) and value.  SPECFEM3D and
    SPECFEM2D write them the same way; the time of the first sample is usually
    negative (``-t0``).  obspy has no reader for them, hence
    :func:`read_specfem_ascii`.  The suffix is the quantity: each trace carries
    it in ``stats.cosim["quantity"]`` (``disp``, ``vel``, ``acc``,
    ``pressure``) and ``stats.units``, since the channel code cannot tell
    (``BXZ`` for all four; its ``X`` is SPECFEM's instrument letter, not
    displacement).  :func:`collect_output_files` reads one quantity of a run
    and adds its parts (``cmt/``, ``force/``) per id and quantity.
SU (Seismic Unix)
    SPECFEM writes ``OUTPUT_FILES/<rank>_d_SU`` (3D, ``dx``/``dy``/``dz``
    variants) or ``U?_file_single.su`` (2D): 240-byte trace headers and float32
    samples in the machine's byte order (little endian on x86).  obspy reads the
    format; :func:`read_su` names the traces from a ``STATIONS`` file when given
    (traces are in STATIONS order) and keeps receiver coordinates (``gx``,
    ``gy``/``gelev`` scaled by ``scalco``) in ``stats.coordinates``.

>>> import os, tempfile
>>> import numpy as np
>>> d = tempfile.mkdtemp()
>>> p = os.path.join(d, "XX.S0001.BXZ.semd")
>>> t = -0.01 + 0.001 * np.arange(5)
>>> np.savetxt(p, np.column_stack([t, np.arange(5.0)]))
>>> tr = read_specfem_ascii(p)[0]
>>> tr.id, tr.stats.delta, tr.stats.units, float(tr.stats.starttime - DEFAULT_ORIGIN)
('XX.S0001..BXZ', 0.001, 'M', -0.01)
"""

import glob
import os
import re

import numpy as np
from obspy import Stream, Trace, read

from .history import add_history
from .runfile import DEFAULT_ORIGIN

UNITS = {"d": "M", "v": "M/S", "a": "M/S**2", "p": "PA"}
#: file suffix letter (``.sem<k>``) -> quantity, the names of :data:`cosim.codes.QUANTITIES`
QUANTITY = {"d": "disp", "v": "vel", "a": "acc", "p": "pressure"}
#: quantity -> file suffix letter
SUFFIX = {q: k for k, q in QUANTITY.items()}
_NAME = re.compile(r"^(?P<net>[^.]*)\.(?P<sta>[^.]+)\.(?P<cha>[^.]+)\.sem(?P<kind>[dvap])$")


class SpecfemFormatError(ValueError):
    """A file that is not a SPECFEM seismogram in the documented layout."""


def read_specfem_ascii(path, origin=DEFAULT_ORIGIN):
    """Read one ``NET.STA.CHA.sem[dvap]`` file into a one-trace Stream.

    The trace starts at ``origin + t[0]`` (``origin`` is the source time zero).
    """
    name = os.path.basename(path)
    m = _NAME.match(name)
    if not m:
        raise SpecfemFormatError(
            f"{path}: name is not NET.STA.CHA.semd|semv|sema|semp (SPECFEM's ASCII seismogram names)")
    try:
        arr = np.loadtxt(path, dtype=float, ndmin=2)
    except ValueError as err:
        raise SpecfemFormatError(f"{path}: not two numeric columns (time, value): {err}") from None
    if arr.shape[1] != 2 or arr.shape[0] < 2:
        raise SpecfemFormatError(
            f"{path}: expected two columns (time, value) and at least 2 lines, got shape {arr.shape}")
    t, v = arr[:, 0], arr[:, 1]
    dt = np.diff(t)
    delta = (t[-1] - t[0]) / (t.size - 1)
    # SPECFEM prints times with limited digits: accept jitter up to 1 % of a step
    if delta <= 0 or np.max(np.abs(dt - delta)) > 1e-2 * delta:
        raise SpecfemFormatError(f"{path}: time column is not uniformly increasing")
    tr = Trace(data=np.ascontiguousarray(v))
    tr.stats.network = m["net"]
    tr.stats.station = m["sta"]
    tr.stats.channel = m["cha"]
    tr.stats.sampling_rate = float(f"{1.0 / delta:.9g}")
    tr.stats.starttime = origin + float(t[0])
    tr.stats.units = UNITS[m["kind"]]
    tr.stats.cosim = {"quantity": QUANTITY[m["kind"]], "origin": str(origin)}
    add_history(tr, "read_specfem_ascii", path=path)
    return Stream([tr])


def read_stations(path):
    """Read a SPECFEM ``STATIONS`` file: list of (station, network, y_or_lat, x_or_lon, elevation, burial).

    Lines starting with ``#`` are skipped (3D allows them; 2D must not have them,
    see :mod:`cosim.specfem2d`).

    >>> import tempfile, os
    >>> p = os.path.join(tempfile.mkdtemp(), "STATIONS")
    >>> _ = open(p, "w").write("S0001 XX 10.0 20.0 0.0 0.0\\n")
    >>> read_stations(p)
    [('S0001', 'XX', 10.0, 20.0, 0.0, 0.0)]
    """
    out = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            s = line.split()
            if not s or s[0].startswith("#"):
                continue
            if len(s) < 6:
                raise SpecfemFormatError(f"{path}:{n}: a STATIONS line needs 6 fields "
                                         "(STA NET y x elevation burial), got {len(s)}")
            out.append((s[0], s[1]) + tuple(float(x) for x in s[2:6]))
    return out


def read_su(path, stations=None, channel="BXZ", units="M", origin=DEFAULT_ORIGIN):
    """Read a SPECFEM SU file into a Stream.

    :param stations: optional STATIONS file; trace i gets the i-th station's codes.
    :param channel: channel code for the traces (SU has no component field).
    """
    try:
        st = read(path, format="SU", byteorder="<", unpack_trace_headers=True)
    except Exception as err:  # obspy raises several types for a bad file
        raise SpecfemFormatError(f"{path}: not a little-endian SU file ({err})") from None
    names = read_stations(stations) if stations else None
    if names is not None and len(names) != len(st):
        raise SpecfemFormatError(f"{path}: {len(st)} traces but {len(names)} stations in {stations}")
    for i, tr in enumerate(st):
        h = tr.stats.su.trace_header
        scal = h.get("scalar_to_be_applied_to_all_coordinates", 0) or 1
        fac = float(scal) if scal > 0 else 1.0 / abs(scal)
        x = h.get("group_coordinate_x", 0) * fac
        y = h.get("group_coordinate_y", 0) * fac
        tr.stats.coordinates = {"x": x, "y": y, "z": 0.0, "distance": float(np.hypot(x, y))}
        if names is not None:
            tr.stats.station, tr.stats.network = names[i][0], names[i][1]
        else:
            tr.stats.station = f"S{i + 1:04d}"
            tr.stats.network = "XX"
        tr.stats.channel = channel
        tr.stats.units = units
        tr.stats.starttime = origin + (tr.stats.starttime - tr.stats.starttime.__class__(0))
        tr.data = tr.data.astype(np.float64)
        add_history(tr, "read_su", path=path, trace=i)
    return st


def read_output_files(folder, origin=DEFAULT_ORIGIN, kinds="dvap"):
    """All ASCII seismograms of a SPECFEM ``OUTPUT_FILES`` folder as one Stream (sorted)."""
    st = Stream()
    for p in sorted(glob.glob(os.path.join(folder, "*.sem[" + kinds + "]"))):
        if _NAME.match(os.path.basename(p)):
            st += read_specfem_ascii(p, origin=origin)
    if not len(st):
        raise SpecfemFormatError(
            f"{folder}: no NET.STA.CHA.sem[dvap] files (did SPECFEM run and write ASCII seismograms?)")
    return st.sort()


def _processing_json(folder):
    """The ``cosim_processing.json`` written next to (or above) a SPECFEM run folder, or None."""
    import json

    d = os.path.abspath(folder)
    for _ in range(3):
        p = os.path.join(d, "cosim_processing.json")
        if os.path.isfile(p):
            with open(p) as f:
                return json.load(f)
        d = os.path.dirname(d)
    return None


def _quantities_in(folder):
    """The quantities of the ``NET.STA.CHA.sem[dvap]`` files in ``folder`` (a sorted list)."""
    found = {m["kind"] for m in (_NAME.match(os.path.basename(p)) for p in glob.glob(os.path.join(folder, "*.sem?")))
             if m}
    return sorted(QUANTITY[k] for k in found)


def _output_folders(paths):
    """The OUTPUT_FILES folders named by ``paths`` (see :func:`collect_output_files`)."""
    folders = []
    for p in paths:
        cands = [os.path.join(p, "OUTPUT_FILES")] + [os.path.join(p, part, "OUTPUT_FILES") for part in ("cmt", "force")]
        found = [c for c in cands if os.path.isdir(c)]
        if os.path.basename(os.path.normpath(p)) == "OUTPUT_FILES" or not found:
            found = [p]
        folders += found
    return folders


def collect_output_files(paths, quantity=None):
    """Read SPECFEM ``OUTPUT_FILES`` folders into one Stream, summing parts of one run.

    ``paths``: ``OUTPUT_FILES`` folders, run folders holding one, or the folder written by
    ``cosim-py specfem3d`` (its ``cmt/`` and ``force/`` parts are read and added: SPECFEM
    takes one source kind a run and the medium is linear).  Times are put on cosim's
    axis (time zero = first contact) with ``time_offset_s`` of ``cosim_processing.json``
    when found; traces with the same id and quantity are summed sample by sample, and
    every part must hold the same seismograms.

    :param quantity: ``"disp"`` (``.semd``), ``"vel"`` (``.semv``), ``"acc"`` (``.sema``)
        or ``"pressure"`` (``.semp``); or a sequence of them (each folder must then hold
        at least one); None: the one quantity the folders hold (refused, naming them,
        when they hold several).  A folder without the quantity asked for is refused
        (:class:`SpecfemFormatError` naming the folder and what it holds).  Different
        quantities are never added; each trace carries its quantity in
        ``stats.cosim["quantity"]``, ``stats.units`` and its processing history.
    """
    if isinstance(paths, str):
        paths = [paths]
    folders = _output_folders(paths)
    if quantity is None:
        held = sorted(set().union(*(_quantities_in(f) for f in folders)))
        if len(held) > 1:
            raise SpecfemFormatError(f"{', '.join(folders)}: hold {', '.join(held)} seismograms; choose one "
                                     f"(--quantity {held[0]}): different quantities are never added")
        quantity = held or ("vel",)
    asked = (quantity,) if isinstance(quantity, str) else tuple(quantity)
    for q in asked:
        if q not in SUFFIX:
            raise ValueError(f"unknown quantity {q!r}; valid: disp (.semd), vel (.semv), acc (.sema), "
                             "pressure (.semp)")
    kinds = "".join(SUFFIX[q] for q in asked)
    for folder in folders:
        there = _quantities_in(folder)
        if not set(there) & set(asked):
            has = (", ".join(f"{q} (.sem{SUFFIX[q]})" for q in there) if there
                   else "no NET.STA.CHA.sem[dvap] files (did SPECFEM run and write ASCII seismograms?)")
            hint = f"; choose one of those (--quantity {there[0]})" if there else ""
            raise SpecfemFormatError(f"{folder}: no {' or '.join(asked)} seismograms "
                                     f"(*.sem{kinds}); it holds {has}{hint}")
    total, seen = {}, {}
    for folder in folders:
        meta = _processing_json(folder)
        offset = float(meta.get("time_offset_s", 0.0)) if meta else 0.0
        st = read_output_files(folder, origin=DEFAULT_ORIGIN + offset, kinds=kinds)
        coords = {}
        if meta:
            for s in meta.get("stations", []):
                x = s.get("x", s.get("r", 0.0))
                coords[s["name"]] = {"x": x, "y": s.get("y", 0.0), "z": s.get("z", 0.0),
                                     "distance": float(np.hypot(x, s.get("y", 0.0)))}
        for tr in st:
            q = tr.stats.cosim["quantity"]
            key = (tr.id, q)
            seen.setdefault(key, []).append(folder)
            if tr.stats.station in coords:
                tr.stats.coordinates = coords[tr.stats.station]
            add_history(tr, "collect_output_files", folder=folder, time_offset_s=offset, quantity=q)
            if key in total:
                ref = total[key]
                if ref.stats.npts != tr.stats.npts or abs(ref.stats.delta - tr.stats.delta) > 1e-9 * ref.stats.delta:
                    raise SpecfemFormatError(f"{folder}: {tr.id} ({q}) has another sampling than in an earlier part; "
                                             "parts of one run must share DT and NSTEP")
                ref.data = ref.data + tr.data
                add_history(ref, "sum_parts", added=folder, quantity=q)
            else:
                total[key] = tr
    for (tid, q), where in seen.items():
        missing = [f for f in folders if f not in where]
        if missing:
            raise SpecfemFormatError(f"{tid} ({q}) is in {', '.join(where)} but not in {', '.join(missing)}: "
                                     "the parts of one run must hold the same seismograms (a sum of some "
                                     "parts only is not the run's)")
    return Stream(list(total.values())).sort()
