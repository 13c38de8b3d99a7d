"""Read any trace source this package knows into one Stream.

=============================  ==========================================
what                           read by
=============================  ==========================================
``run.h5`` or a run folder     :func:`cosim.runfile.read_run`
``*.sem[dvap]``                :func:`cosim.specfem_io.read_specfem_ascii`
a folder of them, one with     :func:`cosim.specfem_io.collect_output_files`
``OUTPUT_FILES/``, or the      (parts summed per quantity, cosim's time
folder ``cosim-py specfem3d``  axis from ``cosim_processing.json``)
or ``specfem2d`` wrote
``*_SU``, ``*.su``             :func:`cosim.specfem_io.read_su`
``*.mseed`` (+ ``.xml``)       :func:`cosim.writers.read_mseed`
``*.sac``                      :func:`cosim.writers.read_sac`
anything else                  :func:`obspy.read` (format detected)
=============================  ==========================================

Globs (``'out/*.sac'``) and folders of MiniSEED/SAC/SU files work too.  In a
folder (and its ``OUTPUT_FILES/``) only the files named as traces
(:data:`TRACE_FILES`) are read; others (``README.txt``,
``cosim_processing.json``, ``Par_file``, logs, StationXML side files) are
skipped, and a folder with no trace file at all is an error.  A file named
explicitly or by a glob is always read (by :func:`obspy.read` when its name
says nothing).

>>> import os, tempfile
>>> d = tempfile.mkdtemp()
>>> _ = open(os.path.join(d, "README.txt"), "w").write("no traces here")
>>> read_any(d)  # doctest: +ELLIPSIS
Traceback (most recent call last):
ValueError: ...: no trace files (...); skipped: README.txt
"""

import glob
import os

from obspy import Stream, read

from .history import add_history
from .runfile import read_run
from .specfem_io import collect_output_files, read_specfem_ascii, read_su
from .writers import read_mseed, read_sac


#: file name endings (lower case) read from a folder; other files there are skipped
TRACE_FILES = (".h5", ".hdf5", ".semd", ".semv", ".sema", ".semp", "_su", ".su",
               ".mseed", ".miniseed", ".ms", ".sac")


def _read_file(p, quantities):
    low = p.lower()
    if low.endswith((".h5", ".hdf5")):
        return read_run(p, quantities=quantities)
    if low.endswith((".semd", ".semv", ".sema", ".semp")):
        return read_specfem_ascii(p)
    if low.endswith(("_su", ".su")):
        return read_su(p)
    if low.endswith((".mseed", ".miniseed", ".ms")):
        return read_mseed(p)
    if low.endswith(".sac"):
        return read_sac(p)
    if low.endswith(".xml"):
        return Stream()
    try:
        st = read(p)
    except Exception as err:
        raise ValueError(f"{p}: not a readable trace file ({err}); valid: run.h5, NET.STA.CHA.sem[dvap], "
                         "SU, MiniSEED, SAC or any format obspy.read detects") from None
    for tr in st:
        add_history(tr, "read", path=p)
    return st


def _has_specfem_ascii(path):
    """Whether a folder holds SPECFEM ASCII seismograms, itself or in the places
    :func:`cosim.specfem_io.collect_output_files` looks (``OUTPUT_FILES/``, ``cmt/``, ``force/``)."""
    places = [path, os.path.join(path, "OUTPUT_FILES")]
    places += [os.path.join(path, part, "OUTPUT_FILES") for part in ("cmt", "force")]
    return any(glob.glob(os.path.join(d, "*.sem[dvap]")) for d in places)


def read_any(path, quantities=("acc", "vel", "disp", "pressure")):
    """Read a file, folder or glob into one Stream.

    :param quantities: what to read from run files and SPECFEM ASCII folders
        (``acc``, ``vel``, ``disp``, ``pressure``).
    """
    if os.path.isdir(path):
        if os.path.exists(os.path.join(path, "run.h5")):
            return read_run(path, quantities=quantities)
        if _has_specfem_ascii(path):
            return collect_output_files(path, quantity=tuple(quantities))
        places = [path] + [d for d in (os.path.join(path, "OUTPUT_FILES"),) if os.path.isdir(d)]
        entries = sorted(p for d in places for p in glob.glob(os.path.join(d, "*")) if os.path.isfile(p))
        files = [p for p in entries if p.lower().endswith(TRACE_FILES)]
        if not files:
            names = sorted(os.path.basename(p) for p in entries)
            skipped = ", ".join(names[:8]) + (f", ... ({len(names)} files)" if len(names) > 8 else "")
            skipped = skipped or "nothing (an empty folder)"
            raise ValueError(f"{path}: no trace files (run.h5, NET.STA.CHA.sem[dvap], *_SU or *.su, "
                             f"*.mseed, *.sac); skipped: {skipped}")
    else:
        files = sorted(glob.glob(path)) if any(c in path for c in "*?[") else [path]
    if not files:
        raise ValueError(f"{path}: nothing to read (no such file, or a glob that matches nothing)")
    st = Stream()
    for p in files:
        if not os.path.exists(p):
            raise ValueError(f"{p}: no such file")
        st += _read_file(p, quantities)
    return st
