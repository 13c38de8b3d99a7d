"""cosim: obspy tools for the cosim co-simulation of hypervelocity impacts.

Every output of the Rust co-simulation becomes an obspy object here:

* :mod:`cosim.runfile` reads ``run.h5`` sensors and the equivalent source,
* :mod:`cosim.specfem_io` reads SPECFEM ASCII seismograms and SU files,
* :mod:`cosim.writers` writes MiniSEED (with a StationXML side file) and SAC,
* :mod:`cosim.compare` compares two sets of traces (``cosim-compare``),
* :mod:`cosim.specfem3d` / :mod:`cosim.specfem2d` write SPECFEM ``DATA/`` folders,
* :mod:`cosim.fk` drives pyfk (layered half-space point-source synthetics),
* :mod:`cosim.lamb` is the analytic Lamb's-problem reference used to test it,
* :mod:`cosim.pointcheck` and :mod:`cosim.mars` are the two propagator uses.
* :mod:`cosim.report` writes a run folder's ``report.md`` and figures (``cosim-py report``).

>>> import cosim
>>> cosim.__version__
'0.1.0'
"""

__version__ = "0.1.0"
