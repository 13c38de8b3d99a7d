"""obspy waveform plugins: :func:`obspy.read` reads cosim run files and SPECFEM ASCII seismograms.

Two formats are registered with obspy (entry points in ``python/pyproject.toml``,
groups ``obspy.plugin.waveform`` and ``obspy.plugin.waveform.<FORMAT>``), so that
``obspy.read`` detects them like its own:

=================  ==================================  ==========================================
format             files                               read by
=================  ==================================  ==========================================
``COSIM_RUN``      ``run.h5`` written by ``cosim run`` :func:`cosim.runfile.read_run`
``SPECFEM_ASCII``  ``NET.STA.CHA.sem[dvap]``           :func:`cosim.specfem_io.read_specfem_ascii`
=================  ==================================  ==========================================

The traces are the ones those readers return: the same ``stats`` (codes,
``coordinates``, ``units``, ``cosim``) and the same ``processing`` entry, plus
obspy's ``stats._format``.  What obspy does next (``filter``, ``trim``, ...)
is appended to ``processing`` as usual.  Keyword arguments of ``obspy.read``
reach the reader: ``quantities``, ``sensors``, ``origin`` and ``source`` (also
read ``/source``, :func:`cosim.runfile.read_source`) for a run file,
``origin`` for a SPECFEM seismogram.  ``headonly=True`` gives the traces
without their samples.

>>> import os, tempfile
>>> import numpy as np
>>> import obspy
>>> from cosim.testing import write_synthetic_run
>>> d = tempfile.mkdtemp()
>>> write_synthetic_run(os.path.join(d, "run.h5"), n=100)
>>> st = obspy.read(os.path.join(d, "run.h5"), quantities=("vel",))
>>> len(st), st[0].stats._format, st[0].stats.units
(9, 'COSIM_RUN', 'M/S')
>>> _ = st.filter("lowpass", freq=1000.0)
>>> [p.split(":")[0] for p in st[0].stats.processing]
['cosim 0.1.0', 'ObsPy ...']

A SPECFEM seismogram is found by its name (``.semd`` displacement, ``.semv``
velocity, ``.sema`` acceleration, ``.semp`` pressure) and its two columns:

>>> p = os.path.join(d, "XX.S0001.BXZ.semv")
>>> np.savetxt(p, np.column_stack([-1e-3 + 1e-4 * np.arange(20), np.ones(20)]))
>>> tr = obspy.read(p)[0]
>>> tr.id, tr.stats._format, tr.stats.units, tr.stats.cosim["quantity"]
('XX.S0001..BXZ', 'SPECFEM_ASCII', 'M/S', 'vel')

The checks are cheap and never raise; other files are left to obspy's formats:

>>> is_cosim_run(p), is_specfem_ascii(p), is_specfem_ascii(os.path.join(d, "run.h5"))
(False, True, False)
"""

import io
import os

from obspy import Stream, Trace

from .runfile import DEFAULT_ORIGIN, read_run, read_source
from .specfem_io import read_specfem_ascii

#: the first 8 bytes of an HDF5 file (the superblock at offset 0, as cosim writes it)
HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"
#: SPECFEM ASCII seismogram endings (lower case): displacement, velocity, acceleration, pressure
SPECFEM_SUFFIXES = (".semd", ".semv", ".sema", ".semp")
#: lines of a SPECFEM file that :func:`is_specfem_ascii` parses
_CHECK_LINES = 3
#: bytes read for that check
_HEAD_BYTES = 4096


def _name(f):
    """The file name of a path or an open file (its ``name``), or None."""
    if isinstance(f, (str, os.PathLike)):
        return os.fspath(f)
    name = getattr(f, "name", None)
    return name if isinstance(name, str) else None


def _head(f, n):
    """The first ``n`` bytes of a path or a readable binary file (position restored)."""
    if isinstance(f, (str, os.PathLike)):
        with open(f, "rb") as fh:
            return fh.read(n)
    pos = f.tell()
    try:
        data = f.read(n)
    finally:
        f.seek(pos)
    return data if isinstance(data, bytes) else data.encode()


def is_cosim_run(filename):
    """Whether ``filename`` (a path or an open binary file) is a cosim run file.

    True for an HDF5 file whose root has the ``cosim_version`` attribute that
    ``cosim run`` writes (docs/run_file.md) and a ``/sensors`` group.  Never raises.

    >>> is_cosim_run("no/such/file.h5")
    False
    """
    pos = None
    try:
        if _head(filename, 8) != HDF5_SIGNATURE:
            return False
        import h5py

        if not isinstance(filename, (str, os.PathLike)):
            pos = filename.tell()
        with h5py.File(filename, "r") as f:
            return "cosim_version" in f.attrs and isinstance(f.get("sensors"), h5py.Group)
    except Exception:
        return False
    finally:
        if pos is not None:
            try:
                filename.seek(pos)
            except Exception:
                pass


def read_cosim_run(filename, headonly=False, quantities=("acc", "vel", "disp", "pressure"), sensors=None,
                   origin=DEFAULT_ORIGIN, source=False, **kwargs):
    """Read a run file into a Stream (obspy's ``readFormat`` of ``COSIM_RUN``).

    :param quantities: which of ``acc``, ``vel``, ``disp``, ``pressure`` to read.
    :param sensors: sensor names to read (default all).
    :param origin: :class:`~obspy.core.utcdatetime.UTCDateTime` of the impact (time zero).
    :param source: also read the equivalent source ``/source`` (station ``SRC``).
    :param kwargs: obspy's other arguments (``starttime``, ``endtime``, ...),
        applied by :func:`obspy.read` itself.
    """
    path = _path_for_reader(filename)
    st = read_run(path, quantities=quantities, origin=origin, sensors=sensors)
    if source:
        st += read_source(path, origin=origin)
    return _headonly(st) if headonly else st


def is_specfem_ascii(filename):
    """Whether ``filename`` is a SPECFEM ASCII seismogram.

    True when the name ends in ``.semd``, ``.semv``, ``.sema`` or ``.semp`` and
    the first lines are two numbers each (time, value).  Never raises.

    >>> is_specfem_ascii("XX.S0001.BXZ.semd")  # no such file
    False
    """
    try:
        name = _name(filename)
        if not name or not name.lower().endswith(SPECFEM_SUFFIXES):
            return False
        head = _head(filename, _HEAD_BYTES)
        lines = head.decode("ascii").splitlines()
        if len(head) == _HEAD_BYTES:
            lines = lines[:-1]  # the last line read may be cut
        lines = lines[:_CHECK_LINES]
        if len(lines) < 2:
            return False
        for line in lines:
            cols = line.split()
            if len(cols) != 2:
                return False
            float(cols[0]), float(cols[1])  # a ValueError (not numbers) is a False below
        return True
    except Exception:
        return False


def read_specfem(filename, headonly=False, origin=DEFAULT_ORIGIN, **kwargs):
    """Read one ``NET.STA.CHA.sem[dvap]`` file (obspy's ``readFormat`` of ``SPECFEM_ASCII``).

    The codes come from the file name, so the file must be given by its name.

    :param origin: :class:`~obspy.core.utcdatetime.UTCDateTime` of the source time zero.
    """
    st = read_specfem_ascii(_path_for_reader(filename), origin=origin)
    return _headonly(st) if headonly else st


def _path_for_reader(filename):
    """A path to read; a TypeError for an open file, on which obspy retries with
    a temporary copy (the readers take file names)."""
    if isinstance(filename, (str, os.PathLike)):
        return os.fspath(filename)
    if isinstance(filename, io.IOBase) or hasattr(filename, "read"):
        raise TypeError("the cosim readers take a file name, not an open file")
    raise TypeError(f"not a file name: {filename!r}")


def _headonly(st):
    """The traces with their stats (``npts`` kept) and no samples."""
    return Stream([Trace(header=tr.stats) for tr in st])
