"""A report a user can read first: ``RUN/report.md`` and its figures.

``cosim-py report RUN [--out DIR]`` reads a run folder that ``cosim run`` wrote
(``RUN/run.h5`` from the near field; ``RUN/far.h5`` with ``/source`` from the
far field when it ran; layouts in docs/run_file.md) and writes, into ``DIR``
(default ``RUN``):

``report.md``
    in this order: what ran and the headline numbers (impact outcome, energy
    error, equivalent source) in small tables, then the figures below, each
    with one line saying what it shows, then the checks the far stage
    recorded.  Whatever the run folder lacks (no ``far.h5``, no sensors, an
    older file without the impact-outcome attributes) is said in the report.
``report_waveforms.png``
    record section of the vertical velocity of every sensor, normalised, its
    peak written beside it; sensors on the vertical axis below the impact
    point and those off the axis (the shallow radial line) in two panels.
``report_peak_pressure.png``
    peak pressure against distance from the impact point (log-log): every
    target element (``/peak``) and every sensor, the elastic limit ``P_el``
    and the coupling surfaces.
``report_energy.png``
    the energy ledger (``/energy``) and the relative energy error.
``report_source.png``
    force and moment-tensor time functions of ``/source`` and their rate
    spectra (log-log), the valid band shaded (only when the far field ran).

Every file is written to a temporary name in ``DIR`` and renamed, the figures
first and ``report.md`` last, so a ``report.md`` that exists is complete and
its figures are there.  The PNGs carry no date or software version, so a rerun
on the same run folder gives the same bytes.  A missing or unreadable
``run.h5`` is an error (:class:`cosim.runfile.RunFileError`) naming the file.

>>> import os, tempfile
>>> from cosim.testing import write_synthetic_run
>>> d = tempfile.mkdtemp()
>>> write_synthetic_run(os.path.join(d, "run.h5"), n=100)
>>> out = write_report(d)
>>> os.path.basename(out["report"]), [os.path.basename(p) for p in out["figures"]]
('report.md', ['report_waveforms.png', 'report_peak_pressure.png', 'report_source.png'])
>>> for m in out["missing"]:
...     print(m)
energy ledger (/energy)
per-element peak pressure (/peak)
run statistics (root attribute `stats`)
impact outcome (bead_depth, crater_depth, crater_radius, beta, ejecta_share)
far.h5 (the far field did not write its file; /source read from run.h5)
>>> "**Missing from this run folder:** energy ledger (/energy)" in open(out["report"]).read()
True
"""

from .constants import AXIS_TOLERANCE, DPI, ENERGY_TERMS, FIGURES, OUTCOME, PNG_METADATA
from .document import write_report
from .figures import plot_energy, plot_peak_pressure, plot_source, plot_waveforms
from .numbers import fmt, rate_spectrum, relative_energy_error, split_sensors
from .reading import load_run

__all__ = [
    "AXIS_TOLERANCE", "DPI", "ENERGY_TERMS", "FIGURES", "OUTCOME", "PNG_METADATA", "fmt", "load_run",
    "plot_energy", "plot_peak_pressure", "plot_source", "plot_waveforms", "rate_spectrum",
    "relative_energy_error", "split_sensors", "write_report",
]
