"""The per-case output contract: every variable of a case's Dataset, declared once.

Each :class:`Output` row gives a variable's name, per-case dims, dtype, ``units`` and
``long_name`` attrs and, for results shown to a reader, the results-table column, its
label, display unit, scale from SI and number format. Everything else reads this table:

* the kernel's output columns (:data:`KERNEL_CHANNELS`, in the order of the rows whose
  ``source`` is ``"kernel"``; ``hipstudy.solver.kernel`` takes its column indices from it),
* the per-case Dataset (:func:`attrs` in ``hipstudy.solver.dataset`` and
  ``hipstudy.analysis.case``),
* the store (its schema is that Dataset's; :data:`BOOKKEEPING` adds the study's strings),
* the report's results table and ``summary.csv`` (:data:`RESULT_COLUMNS`),
* the CLI's one-case summary (:func:`display`).

Adding an output is one row here plus its computation; ``tests/test_variables.py`` checks
that the Dataset, the store and the report agree with the table.

This module imports nothing of hipstudy (the kernel imports it before numba compiles).
"""

from __future__ import annotations

from dataclasses import dataclass

RESPONSE_CLASSES = ("periodic", "quasi-periodic", "chaotic", "unresolved")
"""Labels of the response classifier, in the order reports list them."""
PERIODIC, QUASI_PERIODIC, CHAOTIC, UNRESOLVED = RESPONSE_CLASSES
# The labels by name, for the classifier's rules and the reports.

MODELS = ("planar", "spatial")
"""The models (config group ``model``); each case's Dataset has the rows of its model."""
PLANAR = ("planar",)
SPATIAL = ("spatial",)


@dataclass(frozen=True)
class Output:
    """One per-case output variable.

    Attributes
    ----------
    name : str
        Variable name in the per-case Dataset and the store.
    dims : tuple of str
        Per-case dims (``()`` for a scalar).
    dtype : str
        ``float64``, ``int64``, ``bool`` or ``str``.
    units : str or None
        ``units`` attr (SI; ``"1"`` dimensionless; None for strings and flags).
    long_name : str or None
        ``long_name`` attr (None: the variable carries no attrs).
    source : str
        Who computes it: ``kernel`` (a kernel output column), ``solver``, ``analysis``.
    column : str or None
        Results-table / ``summary.csv`` column (unit in the name), None if not listed.
    label : str or None
        What a reader sees as its header, without the unit.
    display_units : str or None
        Unit of the shown value ("-" for dimensionless).
    scale : float
        Factor from the SI value to the shown value.
    fmt : str or None
        Number format of the shown value in tables.
    models : tuple of str
        The models whose cases have this output (:data:`MODELS`).
    """

    name: str
    dims: tuple[str, ...]
    dtype: str
    units: str | None
    long_name: str | None
    source: str
    column: str | None = None
    label: str | None = None
    display_units: str | None = None
    scale: float = 1.0
    fmt: str | None = None
    models: tuple[str, ...] = MODELS

    @property
    def attrs(self) -> dict[str, str]:
        """The ``units`` and ``long_name`` attrs of the variable."""
        out = {}
        if self.units is not None:
            out["units"] = self.units
        if self.long_name is not None:
            out["long_name"] = self.long_name
        return out

    @property
    def header(self) -> str:
        """Table header: label and display unit, e.g. ``max penetration [µm]``."""
        return f"{self.label} [{self.display_units}]" if self.display_units else str(self.label)


T = ("time",)
_ = ()


def _kernel(name: str, units: str, long_name: str, models: tuple[str, ...] = MODELS) -> Output:
    return Output(name, T, "float64", units, long_name, "kernel", models=models)


def _spatial(name: str, units: str, long_name: str) -> Output:
    return Output(name, T, "float64", units, long_name, "spatial_kernel", models=SPATIAL)


OUTPUTS: tuple[Output, ...] = (
    # Time series written by the kernel, one output column each, in column order.
    _kernel("x", "m", "head-centre horizontal position"),
    _kernel("y", "m", "head-centre vertical position (towards the cup dome)"),
    _kernel("vx", "m/s", "head-centre horizontal velocity"),
    _kernel("vy", "m/s", "head-centre vertical velocity"),
    _kernel("ax", "m/s^2", "head-centre horizontal acceleration (from the right-hand side)"),
    _kernel("ay", "m/s^2", "head-centre vertical acceleration (from the right-hand side)"),
    _kernel("penetration", "m", "penetration depth r - c (negative: gap)"),
    _kernel("penetration_rate", "m/s", "penetration rate n . dq/dt"),
    _kernel("normal_force", "N", "Lankarani-Nikravesh normal contact force"),
    _kernel("friction_force", "N", "friction force mu(v_t) f_n along -t"),
    _kernel("friction_coefficient", "1", "signed friction coefficient"),
    _kernel("sliding_velocity", "m/s", "relative tangential velocity v_t"),
    _kernel("load_x", "N", "external horizontal load f_x", PLANAR),
    _kernel("axial_load", "N", "external vertical (axial) load f_y"),
    _kernel("flexion_rate", "rad/s", "prescribed flexion/extension rate omega", PLANAR),
    # Time series of the spatial kernel only (pelvis frame P: x anterior, y superior,
    # z lateral; x, y, vx, ... above are its in-plane components).
    _spatial("z", "m", "head-centre lateral position"),
    _spatial("vz", "m/s", "head-centre lateral velocity"),
    _spatial("az", "m/s^2", "head-centre lateral acceleration (from the right-hand side)"),
    _spatial("load_z", "N", "lateral load on the head (ISO 14242-4 microseparation spring)"),
    _spatial("omega_x", "rad/s", "head angular velocity about x (ISO 14242-1 rotations)"),
    _spatial("omega_y", "rad/s", "head angular velocity about y"),
    _spatial("omega_z", "rad/s", "head angular velocity about z"),
    _spatial("contact_polar_angle", "degree",
             "polar angle of the head-centre direction from the cup pole"),
    Output("rim_contact", T, "bool", None, "head in contact with the rim fillet", "solver",
           models=SPATIAL),
    # Solver results.
    Output("in_contact", T, "bool", None, "head in contact", "solver"),
    Output("accepted_steps", _, "int64", "1", "accepted solver steps", "solver"),
    Output("rejected_steps", _, "int64", "1", "rejected solver steps (error or contact onset)",
           "solver"),
    Output("rhs_evaluations", _, "int64", "1", "right-hand-side evaluations", "solver"),
    Output("wall_time", _, "float64", "s", "wall-clock time of the integration", "solver"),
    Output("n_impacts", _, "int64", "1", "contact onsets", "solver", "n_impacts", "impacts",
           "-", 1.0, "{:.0f}"),
    Output("status", _, "str", None, None, "solver"),
    Output("error", _, "str", None, None, "solver"),
    Output("section_time", ("cycle",), "float64", "s",
           "time t = nT of the section point (NaN: padding)", "solver"),
    Output("section_x", ("cycle",), "float64", "m",
           "stroboscopic section: x at the gait-cycle start t = nT", "solver"),
    Output("section_y", ("cycle",), "float64", "m", "stroboscopic section: y at t = nT",
           "solver"),
    Output("section_vx", ("cycle",), "float64", "m/s", "stroboscopic section: vx at t = nT",
           "solver"),
    Output("section_vy", ("cycle",), "float64", "m/s", "stroboscopic section: vy at t = nT",
           "solver"),
    Output("section_z", ("cycle",), "float64", "m", "stroboscopic section: z at t = nT",
           "solver", models=SPATIAL),
    Output("section_vz", ("cycle",), "float64", "m/s", "stroboscopic section: vz at t = nT",
           "solver", models=SPATIAL),
    Output("lyapunov_exponent", _, "float64", "1/s",
           "largest Lyapunov exponent (tangent-linear, Benettin)", "solver",
           "lyapunov_exponent_per_s", "λ₁", "1/s", 1.0, "{:.3g}"),
    Output("lyapunov_ci_halfwidth", _, "float64", "1/s",
           "95 % confidence half-width of the largest Lyapunov exponent (batch means, "
           "Student t)", "solver", "lyapunov_ci_per_s", "± (95 %)", "1/s", 1.0, "{:.2g}"),
    Output("lyapunov_spectrum", ("exponent",), "float64", "1/s",
           "leading Lyapunov exponents, largest first", "solver"),
    Output("floquet_multiplier", _, "float64", "1",
           "largest Floquet multiplier |mu_max| of the last gait cycle's stroboscopic map "
           "(stable when < 1)", "solver", "floquet_multiplier", "|μ_max|", "-", 1.0, "{:.3g}"),
    Output("floquet_exponent", _, "float64", "1/s", "ln|mu_max| / T of the last gait cycle",
           "solver"),
    Output("floquet_multiplier_of_period", ("period",), "float64", "1",
           "|mu_max| of the map over the last p gait cycles", "solver"),
    # Analysis results.
    Output("stick", T, "bool", None, "stick: in contact and |v_t| < threshold", "analysis"),
    Output("peak_frequency", ("peak",), "float64", "Hz", "squeak peak frequency", "analysis",
           None, "squeak peak", "Hz", 1.0, "{:.0f}"),
    Output("peak_amplitude", ("peak",), "float64", "m/s^2",
           "RMS acceleration of the squeak peak", "analysis"),
    Output("dominant_frequency", _, "float64", "Hz",
           "strongest squeak peak of the head acceleration", "analysis",
           "dominant_frequency_hz", "dominant frequency", "Hz", 1.0, "{:.0f}"),
    Output("squeak_amplitude", _, "float64", "m/s^2",
           "RMS acceleration of the strongest squeak peak", "analysis",
           "squeak_amplitude_m_s2", "squeak amplitude", "m/s² RMS", 1.0, "{:.3g}"),
    Output("dominant_frequency_x", _, "float64", "Hz", "strongest squeak peak of ax",
           "analysis"),
    Output("dominant_frequency_y", _, "float64", "Hz", "strongest squeak peak of ay",
           "analysis"),
    Output("max_penetration", _, "float64", "m", "maximum penetration", "analysis",
           "max_penetration_um", "max penetration", "µm", 1e6, "{:.3g}"),
    Output("peak_normal_force", _, "float64", "N", "peak normal contact force", "analysis",
           "peak_normal_force_n", "peak normal force", "N", 1.0, "{:.0f}"),
    Output("contact_fraction", _, "float64", "1", "fraction of time in contact", "analysis",
           "contact_fraction", "contact fraction", "-", 1.0, "{:.3f}"),
    Output("mean_contact_duration", _, "float64", "s", "mean duration of a contact episode",
           "analysis"),
    Output("stick_fraction", _, "float64", "1", "stick fraction of contact time", "analysis",
           "stick_fraction", "stick fraction", "-", 1.0, "{:.3f}"),
    Output("slip_fraction", _, "float64", "1", "slip fraction of contact time", "analysis"),
    Output("response_class", _, "str", None, " / ".join(RESPONSE_CLASSES), "analysis"),
    Output("classification_reason", _, "str", None, None, "analysis"),
    Output("k_01", _, "float64", "1",
           "Gottwald-Melbourne 0-1 test K of the tangential acceleration (NaN where the "
           "deciding rule does not read it: a repeating or converging section, the first "
           "gait cycle)", "analysis",
           "k_01", "0-1 K", "-", 1.0, "{:.2f}"),
    Output("section_period", _, "float64", "1",
           "period of the stroboscopic section [gait cycles] at solver precision (NaN: none "
           "found)", "analysis"),
    Output("cycles_needed", _, "float64", "1",
           "gait cycles estimated for a converged verdict (transients)", "analysis"),
    Output("rim_contact_fraction", _, "float64", "1", "fraction of time in rim contact",
           "analysis", "rim_contact_fraction", "rim fraction", "-", 1.0, "{:.3f}",
           models=SPATIAL),
    Output("rim_contact_duration", _, "float64", "s", "longest rim-contact episode",
           "analysis", "rim_contact_duration_ms", "longest rim episode", "ms", 1e3, "{:.3g}",
           models=SPATIAL),
    Output("peak_rim_force", _, "float64", "N", "peak normal force in rim contact",
           "analysis", "peak_rim_force_n", "peak rim force", "N", 1.0, "{:.0f}",
           models=SPATIAL),
    Output("max_contact_polar_angle", _, "float64", "degree",
           "largest polar angle of the head-centre direction in contact", "analysis",
           "max_contact_polar_angle_deg", "max polar angle", "°", 1.0, "{:.1f}",
           models=SPATIAL),
)
"""Every per-case output, in Dataset order."""

VARIABLES: dict[str, Output] = {v.name: v for v in OUTPUTS}
"""The rows of :data:`OUTPUTS` by name."""
ANALYSIS_TEXTS = tuple(v.name for v in OUTPUTS if v.dtype == "str" and v.source == "analysis")
"""The analysis's text results (the response class and its reason)."""

KERNEL_CHANNELS: tuple[str, ...] = tuple(
    v.name for v in OUTPUTS if v.source == "kernel" and "planar" in v.models)
"""The planar kernel's output columns, in column order."""


def outputs_of(model: str) -> tuple[Output, ...]:
    """The rows of :data:`OUTPUTS` a case of ``model`` has, in Dataset order."""
    return tuple(v for v in OUTPUTS if model in v.models)


SPATIAL_CHANNELS: dict[str, str] = {
    "x": "ex", "y": "ey", "z": "ez", "vx": "vx", "vy": "vy", "vz": "vz", "ax": "ax",
    "ay": "ay", "az": "az", "penetration": "penetration",
    "penetration_rate": "penetration_rate", "normal_force": "normal_force",
    "friction_force": "friction_force", "friction_coefficient": "friction_coefficient",
    "sliding_velocity": "sliding_velocity", "axial_load": "load_y", "load_z": "load_z",
    "omega_x": "omega_x", "omega_y": "omega_y", "omega_z": "omega_z",
    "contact_polar_angle": "contact_polar_angle",
}
"""Time series of a spatial case: output name → spatial-kernel channel
(``hipstudy.solver.spatial_kernel.CHANNELS``)."""

TIME_SERIES: tuple[str, ...] = tuple(v.name for v in OUTPUTS if v.dims == T)
"""Variables on ``time``."""

PER_CASE_DIMS: tuple[str, ...] = (*dict.fromkeys(d for v in OUTPUTS for d in v.dims),)
"""Dims that belong to one case (``time``, ``cycle``, ``exponent``, ``period``, ``peak``);
every other dim of a study Dataset is a grid axis."""

OPTIONAL: tuple[str, ...] = ("dominant_frequency_x", "dominant_frequency_y")
"""Outputs present only when the run is long enough for a spectrum."""

RESULT_COLUMNS: dict[str, Output] = {v.column: v for v in OUTPUTS if v.column is not None}
"""Numeric columns of the report's results table and ``summary.csv``, by column name
(a column of a model-specific output only in that model's studies)."""

BOOKKEEPING: dict[str, str] = {
    "case_id": "hash of the canonical resolved physics config",
    "status": "'ok' or 'failed' once the case is committed, '' before",
    "config_yaml": "resolved configuration of the case (YAML)",
    "overrides": "Hydra overrides of the case (JSON list)",
    "host": "host of the worker that ran the case",
    "run_id": "id of the hipstudy run that wrote the case",
    "started_at": "start of the case on its worker (ISO 8601, UTC)",
    "finished_at": "end of the simulation and analysis (ISO 8601, UTC)",
}
"""String variables the store adds per case, with their ``long_name`` (no ``units``)."""

CASE_WALL_TIME = Output("case_wall_time", _, "float64", "s",
                        "simulation and analysis wall time on the worker", "study")
"""The store's per-case wall time (simulation and analysis on the worker)."""


def attrs(name: str, **extra: object) -> dict[str, object]:
    """The attrs of output ``name`` from the table, plus per-case ``extra`` attrs."""
    return {**VARIABLES[name].attrs, **extra}


def display(name: str, value: float, fmt: str | None = None) -> str:
    """A value of output ``name`` in its display unit, e.g. ``2.14 µm``.

    Parameters
    ----------
    name : str
        An output with a display unit.
    value : float
        The SI value.
    fmt : str, optional
        Number format; default the table's.
    """
    spec = VARIABLES[name]
    text = (fmt or spec.fmt or "{:.5g}").format(value * spec.scale)
    return f"{text} {spec.display_units}" if spec.display_units not in (None, "-") else text
