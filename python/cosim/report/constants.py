"""Names and settings shared by the report's parts: its figures, the run file's
impact-outcome attributes and energy terms, the plotting resolution."""

#: the figures, in the report's order
FIGURES = ("report_waveforms.png", "report_peak_pressure.png", "report_energy.png", "report_source.png")
#: resolution of the PNGs
DPI = 180
#: PNG metadata: no ``Software`` entry (matplotlib's version), and matplotlib writes no date
PNG_METADATA = {"Software": None}
#: m: a sensor within this horizontal range of the impact point is on the vertical axis
AXIS_TOLERANCE = 1e-3
#: the impact-outcome root attributes of run.h5 (near_field/src/impact_outcome.rs)
OUTCOME = ("bead_depth", "crater_depth", "crater_radius", "beta", "ejecta_share")
#: /energy terms: (dataset, legend label, line style); ``total`` last
ENERGY_TERMS = [
    ("kinetic", "kinetic", "-"),
    ("internal", "internal (stress work)", "-"),
    ("viscous", "bulk viscosity", "-"),
    ("contact", "contact", "-"),
    ("friction_dissipated", "friction (part of contact)", ":"),
    ("debris_dissipated", "debris contacts' loss (part of contact)", ":"),
    ("dashpot_dissipated", "absorbing walls (dashpots)", "-"),
    ("gravity_work", "gravity work", "--"),
    ("total", "total", "-"),
]
#: the terms of the energy error's scale (near_field/src/energy.rs, ``Energy::scale``)
_SCALE_TERMS = ("kinetic", "internal", "viscous", "contact", "dashpot_dissipated", "gravity_work")
#: line styles, so that components that coincide (Mxx and Myy of an axisymmetric source) both show
_LS = ["-", "--", "-.", ":", (0, (5, 1, 1, 1)), (0, (1, 1))]
_MOMENT = [("Mxx", 0, 0), ("Myy", 1, 1), ("Mzz", 2, 2), ("Mxy", 0, 1), ("Mxz", 0, 2), ("Myz", 1, 2)]
