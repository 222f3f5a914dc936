"""The decision rules: evidence in, :class:`Classification` out, no numerics.

:func:`decide` applies the data-only rules to :class:`SeriesEvidence`, :func:`decide_model`
the model rules to :class:`ModelEvidence`; the package docstring states both in order.
Every sentence names its thresholds with units and says "not computed" for missing
evidence, never "nan".
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields, replace

import numpy as np

from hipstudy.analysis.classify.periodicity import NOISY_RESIDUAL_MAX, SECTION_WINDOW
from hipstudy.analysis.classify.spectral import MAX_BROADBAND_FRACTION, N_LINES
from hipstudy.analysis.classify.zero_one import K_CHAOS, K_REGULAR, MIN_ZERO_ONE_SAMPLES
from hipstudy.variables import CHAOTIC, PERIODIC, QUASI_PERIODIC, RESPONSE_CLASSES, UNRESOLVED

LABELS = RESPONSE_CLASSES

MIN_SAMPLES = 256
"""Shortest series classified: below it neither a period of 32 nor a spectrum resolves."""
QUASI_PERIODIC_LINE_FRACTION = 0.9
"""Regular motion is quasi-periodic only with >= 90 % of its power in spectral lines (a few
incommensurate lines and their combinations); otherwise the regularity is unexplained."""
PURE_LINE_FRACTION = 0.995
"""A chaotic K is refused with >= 99.5 % of the power in 32 lines: that spectrum is not
broadband, and a little noise on a quasi-periodic series is known to raise K."""
LYAPUNOV_RELATIVE_THRESHOLD = 0.02
"""|lambda_1| below 0.02 / T_ref is "small": a finite-time estimate of a zero exponent
fluctuates by O(1 / record length), while chaos that matters separates by more than 2 %
per reference time (the forcing period, else the guarded sampling interval)."""
TRANSIENT_DECAY = 1e-4
"""Decay a start-up offset needs before the section can repeat: from the order of the
radial clearance (tens of um) to within the noise bound of the section (~5e-9 m: 100
tolerances at the default rtol 1e-6 and atol 1e-12 m, :data:`SECTION_NOISE_TOLERANCES`).
Used only to estimate the cycles a one-cycle run lacks."""
SECTION_NOISE_TOLERANCES = 100.0
"""Largest period-1 section scatter [section tolerances] read as the integration's noise on
a stable orbit: where lambda_1's interval is below 0 and |mu_max| < 1 but the section
does not repeat within one tolerance (:func:`settled_within_noise`). The tangent vectors' error
counts in the step control, so each cycle takes other steps and the section scatters by
the global error, not by round-off: measured at the default tolerances, 0.3-1.2
tolerances on the default and ``friction=low`` cases and 0.4-11 on five friction_map cases
that had settled (lambda_1 -2.6 to -51 1/s), against 3e-5 without the tangent vectors. 100
tolerances are 5e-9 m and 1e-6 m/s at the defaults; a subharmonic or a torus this small
is below what the solver resolves, and chaos has lambda_1 > 0."""
DEFAULT_VERDICT_CYCLES = 8
"""Cycles suggested when no exponent says how fast the motion settles: enough for a
section of period up to 4 to repeat twice."""


@dataclass(frozen=True, kw_only=True)
class _LyapunovFields:
    """The largest Lyapunov exponent, its interval and the "small" threshold."""

    lyapunov_exponent: float = float("nan")
    lyapunov_ci_halfwidth: float = float("nan")
    lyapunov_threshold: float = float("nan")


@dataclass(frozen=True, kw_only=True)
class _SeriesFields(_LyapunovFields):
    """Data-only evidence that a :class:`Classification` reports as it was gathered."""

    n_samples: int = 0
    dt: float = float("nan")
    k_01: float = float("nan")
    n_halvings: int = 0
    n_samples_01: int = 0
    line_fraction: float = float("nan")
    spectral_entropy: float = float("nan")
    n_lines: int = 0
    period: float = float("nan")
    period_points: int = 0
    period_source: str = ""
    recurrence_mismatch: float = float("nan")
    residual_predictability: float = float("nan")
    stroboscopic: bool = False
    n_strobe_points: int = 0
    strobe_distinct_points: int = 0
    strobe_spread: float = float("nan")
    fundamental_frequency: float = float("nan")
    n_harmonic_lines: int = 0
    n_harmonics_matched: int = 0
    highest_harmonic: int = 0
    broadband_fraction: float = float("nan")
    broadband_predictability: float = float("nan")
    k_per_c: np.ndarray = field(default_factory=lambda: np.empty(0), repr=False, compare=False)


@dataclass(frozen=True, kw_only=True)
class _SectionFields:
    """Model evidence that a :class:`Classification` reports as it was gathered."""

    n_cycles: int = 0
    n_section_points: int = 0
    section_period: int = 0
    section_contraction: float = float("nan")
    section_offset: float = float("nan")
    section_scatter: float = float("nan")
    floquet_multiplier: float = float("nan")


@dataclass(frozen=True, kw_only=True)
class SeriesEvidence(_SeriesFields):
    """Data-only evidence of a scalar series (see :class:`Classification` for the fields)."""

    finite: bool = True
    constant: bool = False
    forcing_period: float = float("nan")


@dataclass(frozen=True, kw_only=True)
class ModelEvidence(_SectionFields, _LyapunovFields):
    """Model evidence of one case: the stroboscopic section, the tangent-linear exponent,
    the Floquet multiplier and the data-only evidence of an observable (fields as
    :class:`Classification`)."""

    forcing_period: float = float("nan")
    series: SeriesEvidence | None = None


@dataclass(frozen=True)
class Classification(_SeriesFields, _SectionFields):
    """Response class and the evidence behind it.

    Attributes
    ----------
    label : str
        ``"periodic"``, ``"quasi-periodic"``, ``"chaotic"`` or ``"unresolved"``.
    reason : str
        One sentence saying which rule decided, with thresholds and units.
    n_samples : int
        Length of the classified series (0 if none).
    dt : float
        Sampling interval [time unit of the series; 1 for maps].
    k_01 : float
        0-1 test K; NaN if not computed: too few samples, a period found first (data-only
        rules), or, for a model trajectory, where the rule that decides does not read it
        (:func:`model_reads_zero_one`).
    n_halvings, n_samples_01 : int
        Halvings by the oversampling guard; samples the 0-1 test used.
    line_fraction : float
        Fraction of the power in the 32 strongest Hann-periodogram lines.
    spectral_entropy : float
        Normalised Shannon entropy of the periodogram (0: one line, 1: white noise).
    n_lines : int
        Spectral peaks above 1e-4 of the total power (-40 dB).
    period : float
        Period found [time unit] (NaN if none); gait cycles x forcing period for a model.
    period_points : int
        Period in section points or samples (0 if none, or if it came from the harmonic
        family and is not a whole number of samples).
    period_source : str
        ``"section"`` (model section at solver precision), ``"stroboscopic"``,
        ``"series"`` (integer lag), ``"harmonics"``, ``"constant"`` or ``""``.
    recurrence_mismatch : float
        Residual after the best integer period, rms over the series' std (NaN if not
        computed).
    residual_predictability : float
        Nearest-neighbour prediction ratio of that residual (1 noise, ~0 deterministic).
    stroboscopic : bool
        Whether periodicity was tested on the stroboscopic section of the series.
    n_strobe_points, strobe_distinct_points : int
        Section points; distinct points at the period (period if periodic, else all).
    strobe_spread : float
        Standard deviation of the section over that of the series.
    fundamental_frequency : float
        Fundamental of the best harmonic family [1/time unit] (NaN without lines); all
        lines are its harmonics when ``n_harmonics_matched == n_harmonic_lines``.
    n_harmonic_lines, n_harmonics_matched, highest_harmonic : int
        Significant lines of the harmonic test, how many are harmonics, the highest one.
    broadband_fraction : float
        Power outside the harmonics' main lobes over the total.
    broadband_predictability : float
        Nearest-neighbour prediction ratio of that broadband residual (NaN if not needed).
    lyapunov_exponent, lyapunov_ci_halfwidth : float
        lambda_1 and the half-width of its confidence interval [1/time unit] (NaN if not
        given).
    lyapunov_threshold : float
        |lambda_1| below it is "small" [1/time unit].
    n_cycles, n_section_points, section_period : int
        Model only: gait cycles simulated, section points, section period (0 if none).
    section_contraction : float
        Geometric-mean ratio of successive section differences (NaN if not contracting).
    section_offset : float
        Last successive section difference in tolerance units (NaN with < 3 points).
    cycles_needed : int
        Cycles estimated for a converged verdict of a transient (0 if not a transient).
    floquet_multiplier : float
        |mu_max| of the monodromy matrix (NaN if not given).
    """

    label: str
    reason: str
    cycles_needed: int = 0

    def as_dict(self) -> dict[str, object]:
        """Scalar evidence as a plain dict, label and reason first (without the per-c K
        values)."""
        out = asdict(self)
        out.pop("k_per_c")
        return {"label": out.pop("label"), "reason": out.pop("reason"), **out}


_CLASSIFICATION_FIELDS = {f.name for f in fields(Classification)}


def _result(label: str, reason: str, *evidence, **extra) -> Classification:
    values: dict[str, object] = {}
    for item in evidence:
        if item is None:
            continue
        values.update(
            {f.name: getattr(item, f.name) for f in fields(item)
             if f.name in _CLASSIFICATION_FIELDS}
        )
    values.update(extra)
    return Classification(label, reason, **values)


def _num(value: float, spec: str = ".3g") -> str:
    return format(value, spec) if math.isfinite(value) else "not computed"


def lyapunov_sign(exponent: float, halfwidth: float, threshold: float) -> str:
    """``"positive"``, ``"negative"``, ``"zero"`` or ``"not computed"``.

    Positive (negative) needs the whole interval exponent +- halfwidth above (below) 0 and
    the exponent beyond +-threshold; an exponent without an interval (NaN half-width) is
    never positive or negative, only "zero" when |exponent| <= threshold.
    """
    if not math.isfinite(exponent):
        return "not computed"
    h = halfwidth if math.isfinite(halfwidth) else float("inf")
    if exponent - h > 0 and exponent > threshold:
        return "positive"
    if exponent + h < 0 and exponent < -threshold:
        return "negative"
    if not math.isfinite(halfwidth) and abs(exponent) > threshold:
        return "no interval"
    return "zero"


def lyapunov_text(exponent: float, halfwidth: float, unit: str) -> str:
    """E.g. "lambda_1 = -25 +- 1 1/s", "lambda_1 = 0.1 1/s (interval not computed)"."""
    if not math.isfinite(exponent):
        return "λ₁ not computed"
    if not math.isfinite(halfwidth):
        return f"λ₁ = {exponent:.3g} {unit} (interval not computed)"
    return f"λ₁ = {exponent:.3g} ± {halfwidth:.2g} {unit}"


# ---------------------------------------------------------------------------------------
# Data-only rules


def decide(evidence: SeriesEvidence) -> Classification:
    """Data-only rules (package docstring, "Rules for a data series"), in order."""
    e = evidence
    unit = "1/time unit"
    lam = lyapunov_text(e.lyapunov_exponent, e.lyapunov_ci_halfwidth, unit)
    # Data-only: an exponent without an interval is compared with the threshold alone.
    halfwidth = e.lyapunov_ci_halfwidth if math.isfinite(e.lyapunov_ci_halfwidth) else 0.0
    sign = lyapunov_sign(e.lyapunov_exponent, halfwidth, e.lyapunov_threshold)
    threshold = f"{_num(e.lyapunov_threshold)} {unit}"
    if not e.finite or e.n_samples < MIN_SAMPLES:
        return _result(
            UNRESOLVED,
            f"needs a finite 1-D series of at least {MIN_SAMPLES} samples, got {e.n_samples}.",
            e,
        )
    if e.constant:
        return _result(PERIODIC, "constant series: an equilibrium (fixed point).", e)
    if e.period_source:
        if e.period_source == "harmonics":
            where = (
                f"all {e.n_harmonic_lines} spectral line(s) are harmonics (highest "
                f"{e.highest_harmonic}, folded) of f0 = {e.fundamental_frequency:.6g} and "
                f"{e.broadband_fraction:.1e} <= {MAX_BROADBAND_FRACTION} of the power is "
                f"broadband"
                + (
                    f" and unpredictable (prediction ratio {e.broadband_predictability:.2f})"
                    if math.isfinite(e.broadband_predictability)
                    else ""
                )
                + f": period {e.period:.6g} time units"
            )
        else:
            what = "stroboscopic section" if e.stroboscopic else "series"
            unit = "forcing period(s)" if e.stroboscopic else "sample(s)"
            noise = (
                "at the resolution of the data"
                if not math.isfinite(e.residual_predictability)
                else f"noise-like (prediction ratio {e.residual_predictability:.2f})"
            )
            where = (
                f"the {what} repeats with period {e.period_points} {unit} "
                f"({e.period:.6g} time units), residual "
                f"{e.recurrence_mismatch:.2g} of the std, {noise}"
            )
        if sign == "positive":
            return _result(UNRESOLVED, f"{where}, but {lam} is above {threshold}.", e)
        return _result(PERIODIC, f"{where}.", e)
    no_period = "no period"
    if math.isfinite(e.recurrence_mismatch) and e.recurrence_mismatch <= NOISY_RESIDUAL_MAX:
        no_period = (
            f"no period (best residual {e.recurrence_mismatch:.2g} of the std is structured, "
            f"prediction ratio {_num(e.residual_predictability, '.2f')})"
        )
    if e.n_samples_01 < MIN_ZERO_ONE_SAMPLES:
        return _result(
            UNRESOLVED,
            f"{no_period} and only {e.n_samples_01} samples after {e.n_halvings} halvings "
            f"(the 0-1 test needs {MIN_ZERO_ONE_SAMPLES}).",
            e,
        )
    k = e.k_01
    if k >= K_CHAOS:
        if e.line_fraction >= PURE_LINE_FRACTION:
            return _result(
                UNRESOLVED,
                f"{no_period}, 0-1 test K = {k:.2f} says chaotic but {e.line_fraction:.4f} >= "
                f"{PURE_LINE_FRACTION} of the power is in {N_LINES} spectral lines.",
                e,
            )
        if sign in ("negative", "zero"):
            return _result(
                UNRESOLVED,
                f"{no_period}, 0-1 test K = {k:.2f} says chaotic but {lam} is not above "
                f"{threshold}.",
                e,
            )
        return _result(CHAOTIC, f"{no_period}, 0-1 test K = {k:.2f} >= {K_CHAOS}.", e)
    if k <= K_REGULAR:
        if e.line_fraction < QUASI_PERIODIC_LINE_FRACTION:
            return _result(
                UNRESOLVED,
                f"{no_period}, 0-1 test K = {k:.2f} says regular but only "
                f"{e.line_fraction:.2f} < {QUASI_PERIODIC_LINE_FRACTION} of the power is in "
                "spectral lines.",
                e,
            )
        if _one_harmonic_family(e):
            return _result(
                UNRESOLVED,
                f"{no_period}, 0-1 test K = {k:.2f} says regular, but all {e.n_harmonic_lines} "
                f"spectral line(s) are harmonics of one fundamental "
                f"({e.fundamental_frequency:.6g}): one period plus a structured residual "
                "(small-amplitude dynamics beyond the period), not two frequencies.",
                e,
            )
        if sign in ("positive", "negative"):
            return _result(
                UNRESOLVED,
                f"{no_period}, 0-1 test K = {k:.2f} says quasi-periodic but {lam} is "
                f"{'above' if sign == 'positive' else 'below'} ±{threshold}.",
                e,
            )
        return _result(
            QUASI_PERIODIC,
            f"{no_period}, 0-1 test K = {k:.2f} <= {K_REGULAR}, {e.line_fraction:.3f} of the "
            "power in spectral lines.",
            e,
        )
    return _result(
        UNRESOLVED, f"{no_period} and the 0-1 test is inconclusive (K = {k:.2f}).", e
    )


# ---------------------------------------------------------------------------------------
# Model rules


def _cycles_word(n: int) -> str:
    return f"{n} gait cycle" + ("" if n == 1 else "s")


def settled_within_noise(e: ModelEvidence, sign: str) -> bool:
    """True if the section's period-1 scatter is the integration's noise on a stable orbit:
    no period at solver precision (a period p found there is kept: a small period-2 orbit
    past a period doubling is real), at least :data:`SECTION_WINDOW` points, the scatter
    at most :data:`SECTION_NOISE_TOLERANCES`, lambda_1's interval below 0, and |mu_max| < 1
    where it was computed. A section that contracts within the bound counts too: noise's
    last differences fall by chance one time in about 24."""
    stable = not math.isfinite(e.floquet_multiplier) or e.floquet_multiplier < 1.0
    return (sign == "negative" and stable and math.isfinite(e.forcing_period)
            and e.section_period == 0 and e.n_section_points >= SECTION_WINDOW
            and e.section_scatter <= SECTION_NOISE_TOLERANCES)


def decide_model(evidence: ModelEvidence) -> Classification:
    """Model rules (package docstring, "Rules for a model trajectory"), in order."""
    e = evidence
    s = e.series
    unit = "1/s"
    lam = lyapunov_text(e.lyapunov_exponent, e.lyapunov_ci_halfwidth, unit)
    sign = lyapunov_sign(e.lyapunov_exponent, e.lyapunov_ci_halfwidth, e.lyapunov_threshold)
    small = f"{_num(e.lyapunov_threshold)} 1/s"
    mu = _num(e.floquet_multiplier)
    stability = ""
    if math.isfinite(e.floquet_multiplier):
        stability = " (stable)" if e.floquet_multiplier < 1.0 else " (unstable: >= 1)"
    period_time = (
        e.section_period * e.forcing_period if math.isfinite(e.forcing_period) else float("nan")
    )

    # 0. A stable period-1 orbit whose section scatters by the integration's noise only.
    if settled_within_noise(e, sign):
        multiplier = ("|μ_max| < 1" if math.isfinite(e.floquet_multiplier)
                      else "|μ_max| not computed")
        return _result(
            PERIODIC,
            f"periodic, period 1 gait cycle within the integration's noise: the section "
            f"repeats to {e.section_scatter:.2g} tolerances (<= {SECTION_NOISE_TOLERANCES:g} "
            f"with λ₁'s interval below 0 and {multiplier}), |μ_max| = {mu}{stability}, "
            f"{lam}.",
            s, e, period=e.forcing_period, period_points=1, period_source="section",
            section_period=1,
        )

    # 1. The section repeats at solver precision.
    if e.section_period:
        where = (
            f"the section repeats at solver precision with period "
            f"{_cycles_word(e.section_period)}"
        )
        if sign == "positive":
            return _result(
                UNRESOLVED,
                f"{where}, but {lam} is above 0 (|λ₁| > {small}): the evidence disagrees.",
                s, e,
                period=period_time, period_points=e.section_period, period_source="section",
            )
        return _result(
            PERIODIC,
            f"periodic, period {_cycles_word(e.section_period)}, |μ_max| = {mu}{stability}, "
            f"{lam}.",
            s, e, period=period_time, period_points=e.section_period, period_source="section",
        )

    # 2. No section: the first gait cycle only, or an unforced gait.
    if e.n_section_points < 2:
        if not math.isfinite(e.forcing_period):
            if s is None:
                return _result(UNRESOLVED, f"unforced and no series given; {lam}.", e)
            data = decide(
                _with_lyapunov(s, e.lyapunov_exponent, e.lyapunov_ci_halfwidth,
                               e.lyapunov_threshold)
            )
            return _result(
                data.label, f"unforced gait, from the series: {data.reason}", s, e,
                **_decided_period(data),
            )
        needed = _cycles_from_exponent(e.lyapunov_exponent, e.forcing_period, sign)
        return _result(
            UNRESOLVED,
            f"transient: the first gait cycle, {lam}; run solver.cycles={needed} for a "
            "verdict.",
            s, e, cycles_needed=needed,
        )

    no_repeat = (
        f"the section does not repeat at solver precision over {e.n_section_points} points"
    )
    # 3. Converging towards a periodic orbit.
    if sign == "negative" and math.isfinite(e.section_contraction):
        remaining = 0
        if e.section_offset > 1.0:
            remaining = math.ceil(math.log(e.section_offset) / -math.log(e.section_contraction))
        needed = e.n_cycles + remaining + SECTION_WINDOW
        return _result(
            UNRESOLVED,
            f"transient: {_cycles_word(e.n_cycles)}, converging at {lam} (contraction "
            f"{e.section_contraction:.2g} per cycle, last step {e.section_offset:.3g} "
            f"tolerances); run solver.cycles >= {needed} for a converged verdict.",
            s, e, cycles_needed=needed,
        )

    k = s.k_01 if s is not None else float("nan")
    k_text = f"0-1 test K = {_num(k, '.2f')}"
    # 4. Chaotic: lambda_1 above 0, no repeat, and the 0-1 test agrees.
    if sign == "positive":
        if k >= K_CHAOS:
            return _result(
                CHAOTIC, f"chaotic: {lam} > 0, {no_repeat}, {k_text} >= {K_CHAOS}.", s, e
            )
        return _result(
            UNRESOLVED,
            f"{lam} > 0 and {no_repeat}, but {k_text} is not >= {K_CHAOS}.",
            s, e,
        )
    # 5. Quasi-periodic: lambda_1 zero or small, regular 0-1 test, line spectrum.
    if sign == "zero":
        if math.isfinite(e.section_contraction):
            return _result(
                UNRESOLVED,
                f"{no_repeat} but it contracts ({e.section_contraction:.2g} per cycle) while "
                f"{lam} is compatible with 0: a slow transient or a weak exponent; run more "
                f"than {_cycles_word(e.n_cycles)}.",
                s, e,
            )
        lines = s.line_fraction if s is not None else float("nan")
        one_family = s is not None and _one_harmonic_family(s)
        if k <= K_REGULAR and lines >= QUASI_PERIODIC_LINE_FRACTION and one_family:
            return _result(
                UNRESOLVED,
                f"{no_repeat} and {lam} is compatible with 0, {k_text} says regular, but all "
                f"{s.n_harmonic_lines} spectral line(s) are harmonics of one fundamental: not "
                "two frequencies.",
                s, e,
            )
        if k <= K_REGULAR and lines >= QUASI_PERIODIC_LINE_FRACTION:
            return _result(
                QUASI_PERIODIC,
                f"quasi-periodic: {no_repeat}, {lam} (|λ₁| <= {small} or the interval "
                f"includes 0), {k_text} <= {K_REGULAR}, {lines:.3f} of the power in lines.",
                s, e,
            )
        return _result(
            UNRESOLVED,
            f"{no_repeat} and {lam} is compatible with 0, but {k_text} (quasi-periodic needs "
            f"<= {K_REGULAR}) and {_num(lines)} of the power in lines (needs >= "
            f"{QUASI_PERIODIC_LINE_FRACTION}).",
            s, e,
        )
    # 6. Anything else: say what disagrees.
    if sign == "negative":
        return _result(
            UNRESOLVED,
            f"{lam} says the motion settles, but {no_repeat} and its differences do not "
            f"contract geometrically; run more than {_cycles_word(e.n_cycles)}.",
            s, e,
        )
    missing = "no class rests on λ₁ without its interval" if sign == "no interval" else (
        "the section alone cannot tell chaos from quasi-periodicity"
    )
    return _result(UNRESOLVED, f"{lam}, {no_repeat}, {k_text}: {missing}.", s, e)


def model_reads_lines(evidence: ModelEvidence) -> bool:
    """Whether :func:`decide_model` reads the observable's spectral lines (line fraction,
    harmonic family) on this evidence: only rule 5 (a section that neither repeats nor
    contracts while λ₁ is compatible with 0) and an unforced gait without a section (the
    data-only rules). ``evidence.series`` is not looked at.
    """
    sign = _section_verdict_or_lyapunov_sign(evidence)
    if isinstance(sign, bool):
        return sign
    return sign == "zero" and not math.isfinite(evidence.section_contraction)


def model_reads_zero_one(evidence: ModelEvidence) -> bool:
    """Whether :func:`decide_model` reads the observable's 0-1 test K on this evidence.

    Not in rules 1-3 (a repeating section, the first gait cycle of a forced gait, a
    converging section), nor in rule 5's contracting branch or rule 6's "λ₁ negative"
    branch: there the label and the reason are the same for any K. Everywhere else it does
    (rule 4, rule 5 without contraction, rule 6 without a usable λ₁, and an unforced gait
    decided from its series). ``evidence.series`` is not looked at.
    """
    sign = _section_verdict_or_lyapunov_sign(evidence)
    if isinstance(sign, bool):
        return sign
    if sign == "negative":
        return False
    return not (sign == "zero" and math.isfinite(evidence.section_contraction))


def _section_verdict_or_lyapunov_sign(e: ModelEvidence) -> bool | str:
    """What :func:`model_reads_lines` and :func:`model_reads_zero_one` share: False after a
    repeating section (rule 1 reads no series), without a section whether the gait is
    unforced (the data-only rules read everything), else the λ₁ sign the later rules
    branch on."""
    if e.section_period:
        return False
    if e.n_section_points < 2:
        return not math.isfinite(e.forcing_period)
    return lyapunov_sign(e.lyapunov_exponent, e.lyapunov_ci_halfwidth, e.lyapunov_threshold)


def _one_harmonic_family(s: SeriesEvidence) -> bool:
    """All significant lines are harmonics of one fundamental."""
    return bool(
        math.isfinite(s.fundamental_frequency) and s.n_harmonics_matched == s.n_harmonic_lines
    )


def _with_lyapunov(
    s: SeriesEvidence, exponent: float, halfwidth: float, threshold: float
) -> SeriesEvidence:
    return replace(s, lyapunov_exponent=exponent, lyapunov_ci_halfwidth=halfwidth,
                   lyapunov_threshold=threshold)


def _decided_period(c: Classification) -> dict[str, object]:
    return {"period": c.period, "period_points": c.period_points, "period_source": c.period_source}


def _cycles_from_exponent(exponent: float, forcing_period: float, sign: str) -> int:
    """Cycles for an offset to decay by TRANSIENT_DECAY at the rate lambda_1 (then the
    section window), or DEFAULT_VERDICT_CYCLES when lambda_1 is not negative."""
    if sign != "negative":
        return DEFAULT_VERDICT_CYCLES
    decay_cycles = math.log(TRANSIENT_DECAY) / (exponent * forcing_period)
    return max(2, math.ceil(decay_cycles)) + SECTION_WINDOW
