"""Shared pieces of the SPECFEM ``DATA/`` writers (:mod:`cosim.specfem3d`, :mod:`cosim.specfem2d`).

One code path per file type: every SPECFEM input file (Par_file, Mesh_Par_file,
interfaces, CMTSOLUTION, FORCESOLUTION, SOURCE, the external source time
functions, STATIONS) is written by this package from ``run.h5``, following
``docs/specfem.md`` (how the solvers really read them).  The source
conventions are the ones of the Rust exporter (``far_field/src/export/``):

* the same moment choice (``auto``: the effective surface source
  ``(Mxx - k Mzz, Myy - k Mzz, Mxy)`` when ``/source`` has ``free_surface = 1``,
  the full tensor otherwise; ``k = lambda / (lambda + 2 mu)``),
* the same resampling (:func:`resample`: a zero-phase Hann-windowed sinc
  low-pass, cutoff 0.8 of the target Nyquist frequency, half-length 8 target
  steps, before C1 cubic Hermite interpolation; held before and after),
* one block (3-D) or source (2-D) a non-zero component, its file holding
  ``values / peak`` and the block the peak,
* SPECFEM3D's spherical components ``Mrr = Mzz, Mtt = Myy, Mpp = Mxx,
  Mrt = -Myz, Mrp = Mxz, Mtp = -Mxy`` (SPECFEM3D ``locate_source``:
  r -> z, theta -> -y, phi -> x), in dyne cm (1 N m = 1e7 dyne cm).

``tests/test_specfem_writers.py`` checks the files against the notes and, when
the ``cosim`` binary is built, against ``cosim export``.

Templates live in the repository's ``specfem/`` folder (or ``$COSIM_SPECFEM_DIR``).
"""

import json
import math
import os
import re
import shutil

import numpy as np
from scipy.interpolate import CubicHermiteSpline

from . import __version__
from .runfile import RunFileError, _open, station_codes

#: N m to dyne cm
NM_TO_DYNE_CM = 1e7
#: smallest GLL spacing of an NGLL = 5 element, as a fraction of its size ((1 - sqrt(3/7)) / 2)
GLL_MIN_FRACTION = (1.0 - math.sqrt(3.0 / 7.0)) / 2.0
#: Courant number used for DT
COURANT = 0.3
#: A component whose peak is at most this fraction of the largest peak of its kind (a force
#: component against the largest force component, a moment component against the largest moment
#: component) is zero to rounding: it gets no block and no time-function file, and
#: ``cosim_processing.json`` names it.  1e-9 is far above f64 round-off of the summed surface
#: integrals (a component that vanishes by symmetry comes out at ~1e-16 of its kind: peaks ~1e-14
#: against ~1e2 in the runs) and far below any physical component (1e-9 of the largest radiates
#: 180 dB below it).  The same value as ``far_field::export::ZERO_RELATIVE`` (Rust).
ZERO_RELATIVE = 1e-9
ZERO_RULE = (f"a component whose peak is at most {ZERO_RELATIVE:g} x the largest peak of its kind (forces against "
             "the largest force component, moments against the largest moment component) is zero to rounding "
             "and is not written")
#: Run-time model of the plan: seconds per spectral element per time step on one core.
#: Measured with a serial gfortran -O3 build of SPECFEM3D_Cartesian 4.1.1 on the
#: project's 2-core development machine (NGLL = 5, elastic, Stacey): 115.5 s of solver for
#: 28,899 elements x 660 steps (the quick example's reference, specfem/reference/).
SECONDS_PER_ELEMENT_STEP_3D = 6.0e-6
#: The same for SPECFEM2D 8.1.0 (elastic AXISYM, PML): 12.6 s for 5,625 elements x 2,546
#: steps.  Small meshes cost more per element (a fixed cost per step).
SECONDS_PER_ELEMENT_STEP_2D = 9.0e-7
#: the default record lasts the source duration plus this many S travel times to the farthest receiver
S_PASS_FACTOR = 1.5


class SpecfemSetupError(ValueError):
    """A model file, station file or option that cannot make a SPECFEM run."""


def template_dir():
    """The ``specfem/`` folder with the templates and run scripts."""
    env = os.environ.get("COSIM_SPECFEM_DIR")
    cands = [env] if env else []
    cands.append(os.path.join(os.path.dirname(__file__), "..", "..", "specfem"))
    for c in cands:
        if c and os.path.isfile(os.path.join(c, "specfem3d", "Par_file.template")):
            return os.path.abspath(c)
    raise SpecfemSetupError(
        "cannot find the SPECFEM templates (specfem/specfem3d/Par_file.template): "
        "set COSIM_SPECFEM_DIR to the repository's specfem/ folder")


_FIELD = re.compile(r"\{\{([A-Z0-9_]+)\}\}")


def fill(text, values, name="template"):
    """Replace ``{{KEY}}`` fields; every field must have a value.

    >>> fill("A = {{A}}", {"A": 1})
    'A = 1'
    """
    missing = sorted(set(_FIELD.findall(text)) - set(values))
    if missing:
        raise SpecfemSetupError(f"{name}: no value for {', '.join(missing)}")
    return _FIELD.sub(lambda m: str(values[m.group(1)]), text)


def read_template(*parts):
    with open(os.path.join(template_dir(), *parts)) as f:
        return f.read()


def copy_script(name, out):
    dst = os.path.join(out, name)
    shutil.copyfile(os.path.join(template_dir(), name), dst)
    os.chmod(dst, 0o755)
    return dst


def fortran(v):
    """A real in SPECFEM's Fortran style.

    >>> fortran(1234.5), fortran(-2e-7)
    ('1.234500d+03', '-2.000000d-07')
    """
    m, e = f"{v:.6e}".split("e")
    return f"{m}d{int(e):+03d}"


# ----------------------------------------------------------------------------- model


class Layer(dict):
    """thickness (m, 0 = half-space), vp, vs (m/s), rho (kg/m^3), qp, qs, what."""


def run_medium(run):
    """(vp, vs, rho) of the run's medium: ``/source`` attrs lambda, mu, rho, else ``/coupling/*``."""
    path, f = _open(run)
    with f:
        cands = []
        if "source" in f:
            cands.append(f["source"].attrs)
        if "coupling" in f:
            cands += [f["coupling"][k].attrs for k in sorted(f["coupling"])]
        for a in cands:
            if all(k in a for k in ("lambda", "mu", "rho")):
                lam, mu, rho = (float(np.asarray(a[k]).reshape(-1)[0]) for k in ("lambda", "mu", "rho"))
                return math.sqrt((lam + 2 * mu) / rho), math.sqrt(mu / rho), rho
    raise RunFileError(f"{path}: no lambda, mu, rho attributes on /source or /coupling/*: "
                       "give the medium with --model FILE")


def load_model(path=None, run=None):
    """(name, layers, mesh options) from a model TOML, or the run's medium as a half-space.

    The TOML has ``[[layer]]`` tables (top to bottom; ``thickness`` m, 0 for the
    half-space at the bottom; ``vp``, ``vs`` m/s; ``rho`` kg/m^3; optional ``qp``,
    ``qs``, ``what``) and an optional ``[mesh]`` table (see specfem/README.md).
    """
    if path is None:
        if run is None:
            raise SpecfemSetupError("no model: give --model FILE or a run with its medium")
        vp, vs, rho = run_medium(run)
        return "the run's medium (half-space)", [Layer(thickness=0.0, vp=vp, vs=vs, rho=rho, qp=9999.0,
                                                       qs=9999.0, what="half-space")], {}
    import tomllib

    try:
        with open(path, "rb") as f:
            data = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as err:
        raise SpecfemSetupError(f"{path}: cannot read the model TOML ({err})") from None
    raw = data.get("layer")
    if not isinstance(raw, list) or not raw:
        raise SpecfemSetupError(f"{path}: needs at least one [[layer]] table (thickness, vp, vs, rho)")
    layers = []
    for i, lay in enumerate(raw, 1):
        for k in ("thickness", "vp", "vs", "rho"):
            if k not in lay:
                raise SpecfemSetupError(f"{path}: layer {i} lacks '{k}' (valid keys: thickness, vp, vs, rho, qp, qs, what)")
        unknown = set(lay) - {"thickness", "vp", "vs", "rho", "qp", "qs", "what"}
        if unknown:
            raise SpecfemSetupError(f"{path}: layer {i}: unknown key(s) {sorted(unknown)} "
                                    "(valid: thickness, vp, vs, rho, qp, qs, what)")
        L = Layer(thickness=float(lay["thickness"]), vp=float(lay["vp"]), vs=float(lay["vs"]),
                  rho=float(lay["rho"]), qp=float(lay.get("qp", 9999.0)), qs=float(lay.get("qs", 9999.0)),
                  what=str(lay.get("what", f"layer {i}")))
        if L["vp"] <= 0 or L["vs"] <= 0 or L["rho"] <= 0 or L["vs"] >= L["vp"]:
            raise SpecfemSetupError(f"{path}: layer {i}: need vp > vs > 0 and rho > 0 (an elastic solid)")
        if L["thickness"] < 0 or (L["thickness"] == 0 and i != len(raw)):
            raise SpecfemSetupError(f"{path}: layer {i}: thickness must be > 0 (only the last layer, "
                                    "the half-space, may have 0)")
        layers.append(L)
    mesh = data.get("mesh", {})
    known = {"half_width", "depth", "element_size", "fmax", "nproc", "duration", "dt"}
    if set(mesh) - known:
        raise SpecfemSetupError(f"{path}: [mesh]: unknown key(s) {sorted(set(mesh) - known)} (valid: {sorted(known)})")
    return str(data.get("name", os.path.basename(path))), layers, dict(mesh)


# ----------------------------------------------------------------------------- stations


def read_station_file(path):
    """Receivers from a file of ``NAME NET x y z`` lines (m; ``#`` comments), as ``cosim export --stations``."""
    out = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            s = line.split()
            if not s or s[0].startswith("#"):
                continue
            try:
                if len(s) != 5:
                    raise ValueError
                out.append((s[0], s[1], float(s[2]), float(s[3]), float(s[4])))
            except ValueError:
                raise SpecfemSetupError(f"{path}:{n}: expected `NAME NET x y z` (m), got {line.strip()!r}") from None
    if not out:
        raise SpecfemSetupError(f"{path}: no stations")
    return out


def run_stations(run):
    """Receivers at the run's sensors: (station code, 'XX', x, y, z)."""
    path, f = _open(run)
    with f:
        if "sensors" not in f:
            return []
        names = sorted(f["sensors"])
        codes = station_codes(names)
        out = []
        for n in names:
            pos = np.asarray(f["sensors"][n].attrs.get("position", [0, 0, 0]), dtype=float).reshape(-1)
            out.append((codes[n], "XX", float(pos[0]), float(pos[1]), float(pos[2])))
        return out


# ----------------------------------------------------------------------------- source


def lowpass(v, dt, fc, half):
    """Zero-phase Hann-windowed sinc low-pass (cutoff ``fc`` Hz, half-length ``half`` s), unit DC gain.

    The same filter as ``far_field::resample::lowpass``; the ends are padded with the end values.
    """
    m = int(math.ceil(half / dt))
    k = np.arange(-m, m + 1)
    x = k * dt
    with np.errstate(invalid="ignore", divide="ignore"):
        sinc = np.where(k == 0, 2.0 * fc, np.sin(2 * np.pi * fc * x) / (np.pi * np.where(k == 0, 1.0, x)))
    w = sinc * 0.5 * (1.0 + np.cos(np.pi * k / (m + 1.0)))
    w /= w.sum()
    padded = np.concatenate([np.full(m, v[0]), v, np.full(m, v[-1])])
    return np.convolve(padded, w[::-1], mode="valid")


def resample(t, v, t_start, dt, n):
    """``v(t)`` (uniform ``t``) at ``t_start + i dt``, i < n; anti-alias filtered when ``dt`` is coarser.

    Same algorithm as ``far_field::resample::resample``: low-pass (cutoff 0.8 of the
    target Nyquist frequency, 8 target steps of half-length) when downsampling, then
    C1 cubic Hermite interpolation with centred slopes; held outside the samples.

    >>> t = np.arange(5) * 1.0
    >>> [float(x) for x in resample(t, t * 2, 0.0, 0.5, 3)]
    [0.0, 1.0, 2.0]
    """
    t = np.asarray(t, dtype=float)
    v = np.asarray(v, dtype=float)
    src_dt = (t[-1] - t[0]) / (t.size - 1)
    filtered = lowpass(v, src_dt, 0.8 * 0.5 / dt, 8.0 * dt) if dt > src_dt * 1.000001 else v
    slopes = np.gradient(filtered, t, edge_order=1)
    spline = CubicHermiteSpline(t, filtered, slopes)
    tt = t_start + np.arange(n) * dt
    out = spline(np.clip(tt, t[0], t[-1]))
    out[tt <= t[0]] = filtered[0]
    out[tt >= t[-1]] = filtered[-1]
    return out


def _check_valid(g, path, allow):
    """Refuse a ``/source`` that failed its own checks (``valid`` = 0, or no
    validity record), as ``cosim export`` does, unless ``allow``; then return
    the line to record in what is written (else None)."""
    valid = g.attrs.get("valid")
    if valid is not None and int(np.asarray(valid).reshape(-1)[0]) == 1:
        return None
    if valid is None:
        why = ("the source carries no validity record (written before the checks existed): replay the far "
               "stage, `cosim run --stage far --replay RUN/run.h5 --out RUN`")
    else:
        record = g.attrs.get("validity_json", b"{}")
        record = json.loads(record.decode() if isinstance(record, bytes) else str(record))
        why = "; ".join(f"{c['name']}: {c['detail']}" for c in record.get("checks", [])
                        if not c.get("passed")) or "the source is marked not valid"
    if not allow:
        raise RunFileError(f"{path}: /source is not valid by its own checks, so it is refused: {why}. Give "
                           "--allow-invalid-source (allow_invalid=True) to take it anyway (recorded in what is "
                           "written)")
    return f"INVALID SOURCE taken on with --allow-invalid-source: {why}"


class RunSource:
    """The run's ``/source``: time (T), force (T,3), moment6 (T,6: xx yy zz xy xz yz, N m), attrs."""

    def __init__(self, run, moment="auto", allow_invalid=False):
        path, f = _open(run)
        self.path = path
        with f:
            if "source" not in f:
                raise RunFileError(f"{path}: no /source group (run `cosim run --stage far` first)")
            g = f["source"]
            self.allowed_invalid = _check_valid(g, path, allow_invalid)
            for k in ("time", "force", "moment"):
                if k not in g:
                    raise RunFileError(f"{path}: /source lacks the '{k}' dataset")
            self.time = np.asarray(g["time"][()], dtype=float)
            self.force = np.asarray(g["force"][()], dtype=float)
            m = np.asarray(g["moment"][()], dtype=float)
            self.attrs = {}
            for k, v in g.attrs.items():
                try:
                    self.attrs[k] = float(np.asarray(v).reshape(-1)[0])
                except (TypeError, ValueError):
                    pass
        nt = self.time.size
        if nt < 2 or self.force.shape != (nt, 3) or m.shape != (nt, 3, 3):
            raise RunFileError(f"{path}: /source needs time (T), force (T,3), moment (T,3,3) with T >= 2")
        dts = np.diff(self.time)
        self.dt = (self.time[-1] - self.time[0]) / (nt - 1)
        if self.dt <= 0 or np.max(np.abs(dts - self.dt)) > 1e-6 * self.dt:
            raise RunFileError(f"{path}: /source/time is not uniformly sampled")
        sym = 0.5 * (m + m.transpose(0, 2, 1))
        full = np.stack([sym[:, 0, 0], sym[:, 1, 1], sym[:, 2, 2], sym[:, 0, 1], sym[:, 0, 2], sym[:, 1, 2]], axis=1)
        free = self.attrs.get("free_surface", 0.0) == 1.0
        if moment not in ("auto", "full", "surface"):
            raise SpecfemSetupError(f"moment {moment!r}: use auto, full or surface")
        self.moment_choice = ("surface" if free else "full") if moment == "auto" else moment
        if self.moment_choice == "surface":
            lam, mu = self.attrs.get("lambda"), self.attrs.get("mu")
            if lam is None or mu is None:
                raise RunFileError(f"{path}: the surface moment needs /source attributes lambda and mu")
            k = lam / (lam + 2 * mu)
            s = np.zeros_like(full)
            s[:, 0] = full[:, 0] - k * full[:, 2]
            s[:, 1] = full[:, 1] - k * full[:, 2]
            s[:, 3] = full[:, 3]
            self.moment6 = s
        else:
            self.moment6 = full

    @property
    def t0(self):
        return float(self.time[0])

    @property
    def duration(self):
        return float(self.time[-1] - self.time[0])

    def component(self, values, dt, nstep):
        """(peak of the original values, resampled values / peak) — the Rust exporter's rule."""
        values = np.asarray(values, dtype=float)
        r = resample(self.time, values, self.t0, dt, nstep)
        peak = float(np.max(np.abs(values))) if values.size else 0.0
        return peak, (r / peak if peak > 0 else r)

    def processing(self, dt, nstep):
        down = dt > self.dt * 1.000001
        return {
            "source_file": self.path,
            "source_dt_s": self.dt,
            "source_samples": int(self.time.size),
            "target_dt_s": dt,
            "nstep": int(nstep),
            "moment_choice": self.moment_choice,
            "resampling": (
                "zero-phase Hann-windowed sinc low-pass, cutoff 0.8 x target Nyquist = "
                f"{0.8 * 0.5 / dt:.6g} Hz, half-length 8 DT, ends padded; then C1 cubic Hermite "
                "interpolation; held before the first and after the last sample"
                if down else "C1 cubic Hermite interpolation (no filter: DT is not coarser than the source)"),
            "anti_alias_filter": bool(down),
            "normalisation": "each file holds values / peak |value| of its component; the peak is in the source block",
            "frame": "x east, y north, z up; source at the origin",
            "cosim_version": __version__,
            "valid_band_hz": [self.attrs.get("band_low_hz"), self.attrs.get("band_high_hz")],
            "allowed_invalid": self.allowed_invalid,
        }


# ----------------------------------------------------------------------------- mesh plan


def plan(layers, mesh, src, stations, nproc=None, pml_elements=0, round_to=1, overrides=None,
         position=(0.0, 0.0, 0.0)):
    """Mesh size, DT and NSTEP for a model, a source and receivers (all overridable by ``mesh``).

    ``mesh`` is the model file's ``[mesh]`` table; ``overrides`` (``fmax``, ``duration``; the
    command line's ``--fmax``, ``--duration``; None values ignored) win over it, and a given
    ``fmax`` replaces the file's ``element_size`` (the element size follows from it).

    * ``fmax`` (Hz): 2 x the source's corner frequency (or 1 / (20 source dt));
    * ``element_size`` (m): min vs / fmax (5 GLL points per shortest S wavelength);
    * ``half_width`` (m): 1.5 x the farthest receiver range + 2 elements (at least 10 elements);
    * ``depth`` (m): the half-width, and at least the finite layers + 2 elements;
    * ``dt`` (s): 0.3 x the smallest GLL spacing / max vp, rounded down to 2 digits;
    * ``duration`` (s): the source duration + 1.5 x the farthest receiver distance (from
      ``position``, at least one element) / min vs, so that the S wave has passed every receiver;
      NSTEP covers it and the source.

    The result also says what set ``fmax`` and ``duration`` (``fmax_set_by``,
    ``duration_set_by``) and the resolved frequency ``fmax_resolved`` = min(fmax, min vs / element size).
    """
    overrides = {k: v for k, v in (overrides or {}).items() if v is not None}
    unknown = set(overrides) - {"fmax", "duration"}
    if unknown:
        raise SpecfemSetupError(f"plan overrides {sorted(unknown)}: only fmax and duration")
    for k, v in overrides.items():
        if not (math.isfinite(float(v)) and float(v) > 0):
            raise SpecfemSetupError(f"--{k} {v}: must be positive")
    notes = []
    mesh = dict(mesh)
    if "fmax" in overrides and "element_size" in mesh:
        notes.append(f"--fmax replaces the model file's [mesh] element_size = {mesh['element_size']} m")
        del mesh["element_size"]
    given = {**mesh, **overrides}

    def set_by(key, default):
        return f"--{key}" if key in overrides else (f"[mesh] {key} in the model file" if key in mesh else default)

    vs_min = min(L["vs"] for L in layers)
    vp_max = max(L["vp"] for L in layers)
    fc = src.attrs.get("corner_frequency", float("nan"))
    if math.isfinite(fc) and fc > 0:
        fmax_default, fmax_why = 2.0 * fc, f"2 x the source's corner frequency {fc:.4g} Hz"
    else:
        fmax_default, fmax_why = 1.0 / (20.0 * src.dt), "1 / (20 source dt)"
    fmax = float(given.get("fmax", fmax_default))
    fmax_set_by = set_by("fmax", fmax_why)
    h = float(given.get("element_size", vs_min / fmax))
    rmax = max([math.hypot(s[2], s[3]) for s in stations] + [0.0])
    px, py, pz = position
    far = max(((math.sqrt((s[2] - px) ** 2 + (s[3] - py) ** 2 + (s[4] - pz) ** 2), s[0]) for s in stations),
              default=(0.0, None))
    dmax, far_name = far
    half_width = float(given.get("half_width", max(1.5 * rmax + 2 * h, 10 * h)))
    finite = sum(L["thickness"] for L in layers if L["thickness"] > 0)
    depth = float(given.get("depth", max(half_width, finite + 2 * h)))
    if depth <= finite:
        raise SpecfemSetupError(f"mesh depth {depth} m must exceed the finite layers ({finite} m): "
                                "the bottom layer is the half-space")
    if rmax >= half_width:
        raise SpecfemSetupError(f"a receiver at range {rmax} m lies outside the box (half_width {half_width} m)")
    dt = given.get("dt")
    if dt is None:
        raw = COURANT * GLL_MIN_FRACTION * h / vp_max
        e = math.floor(math.log10(raw))
        dt = math.floor(raw / 10 ** (e - 1)) * 10 ** (e - 1)
    dt = float(f"{float(dt):.6g}")
    reach = max(dmax, h)
    default_duration = src.duration + S_PASS_FACTOR * reach / vs_min
    if far_name is not None and dmax >= h:
        why = (f"the S wave past the farthest receiver {far_name} at {dmax:.4g} m (source {src.duration:.4g} s + "
               f"{S_PASS_FACTOR:g} x {dmax:.4g} m / {vs_min:.4g} m/s)")
    else:
        why = (f"the source duration {src.duration:.4g} s + {S_PASS_FACTOR:g} x one element {h:.4g} m / "
               f"{vs_min:.4g} m/s (no receiver farther than an element)")
    duration = float(given.get("duration", default_duration))
    duration_set_by = set_by("duration", why)
    if duration < src.duration:
        notes.append(f"the duration {duration:.6g} s is shorter than the source ({src.duration:.6g} s): "
                     "NSTEP covers the source")
    nstep = max(int(math.ceil(duration / dt)) + 1, int(math.ceil(src.duration / dt)) + 1, 2)
    n = int(nproc if nproc is not None else given.get("nproc", 1))
    if n < 1:
        raise SpecfemSetupError(f"nproc = {n}: must be at least 1")
    # vertical elements per layer, top to bottom (the half-space takes the rest of the depth)
    nz = []
    for L in layers:
        th = L["thickness"] if L["thickness"] > 0 else depth - finite
        nz.append(max(1, int(round(th / h))))
    return {"fmax": fmax, "element_size": h, "half_width": half_width, "depth": depth, "dt": dt,
            "duration": duration, "nstep": nstep, "nproc": n, "nz": nz, "vs_min": vs_min, "vp_max": vp_max,
            "courant": COURANT, "pml_elements": pml_elements, "fmax_set_by": fmax_set_by,
            "duration_set_by": duration_set_by, "fmax_resolved": min(fmax, vs_min / h), "plan_notes": notes}


def rounding_zeros(peaks):
    """The names in ``peaks`` (``{name: peak}``, one kind) that are zero to rounding (:data:`ZERO_RELATIVE`),
    exact zeros included.

    >>> sorted(rounding_zeros({"a": 2.0, "b": 1e-14, "c": 0.0, "d": 1e-6}))
    ['b', 'c']
    """
    top = max(peaks.values(), default=0.0)
    return {k for k, v in peaks.items() if v <= ZERO_RELATIVE * top}


def rounding_record(skipped):
    """What ``cosim_processing.json`` records of the components skipped as zero to rounding."""
    return {"skipped": dict(skipped), "threshold_relative": ZERO_RELATIVE, "rule": ZERO_RULE}


def _human_seconds(s):
    if s < 120:
        return f"{s:.3g} s"
    if s < 7200:
        return f"{s / 60:.3g} min"
    return f"{s / 3600:.3g} h"


def plan_record(p, code, elements, seconds_per_element_step):
    """The plan of a run as printed and recorded: ``p`` from :func:`plan`, ``elements`` a dict of the
    element counts with ``total``; estimated run time = seconds_per_element_step x elements x NSTEP / nproc."""
    total = int(elements["total"])
    est = seconds_per_element_step * total * p["nstep"] / p["nproc"]
    return {
        "code": code,
        "elements": {k: int(v) for k, v in elements.items()},
        "element_size_m": p["element_size"],
        "dt_s": p["dt"],
        "nstep": int(p["nstep"]),
        "record_s": (p["nstep"] - 1) * p["dt"],
        "duration_s": p["duration"],
        "duration_set_by": p["duration_set_by"],
        "fmax_hz": p["fmax"],
        "fmax_set_by": p["fmax_set_by"],
        "fmax_resolved_hz": p["fmax_resolved"],
        "nproc": int(p["nproc"]),
        "seconds_per_element_step": seconds_per_element_step,
        "seconds_per_element_step_note": "measured with serial SPECFEM builds on a 2-core development machine (one core); scale for yours",
        "estimated_run_s": est,
        "notes": list(p.get("plan_notes", [])),
    }


def format_plan(r):
    """The plan (:func:`plan_record`) as a few lines for the user."""
    e = r["elements"]
    dims = " x ".join(str(e[k]) for k in e if k != "total")
    lines = [f"{r['code']} plan: {dims} = {e['total']:,} elements (element {r['element_size_m']:.4g} m), "
             f"{r['nproc']} process{'es' if r['nproc'] > 1 else ''}",
             f"  DT = {r['dt_s']:e} s, NSTEP = {r['nstep']:,}, record {r['record_s']:.6g} s "
             f"(duration {r['duration_s']:.6g} s, set by {r['duration_set_by']})",
             f"  fmax = {r['fmax_hz']:.6g} Hz (set by {r['fmax_set_by']}); resolved {r['fmax_resolved_hz']:.6g} Hz "
             "(min of fmax and vs_min / element size)",
             f"  estimated run time {_human_seconds(r['estimated_run_s'])} "
             f"({r['seconds_per_element_step']:.1e} s per element-step on one core, as measured on a 2-core development machine; "
             f"/ {r['nproc']} process{'es' if r['nproc'] > 1 else ''})"]
    lines += [f"  note: {n}" for n in r.get("notes", [])]
    return "\n".join(lines)


def write_json(path, obj):
    with open(path, "w") as f:
        json.dump(obj, f, indent=2, sort_keys=True)
        f.write("\n")
