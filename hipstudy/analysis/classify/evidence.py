"""Entry points: gather the evidence, then apply the rules of :mod:`.rules`.

:func:`classify_series` classifies any scalar series from its samples alone (the public
validation suite); :func:`classify_model` classifies a model trajectory from its
stroboscopic section at solver precision, its tangent-linear exponent and Floquet
multiplier, and the data-only evidence of an observable.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from hipstudy.analysis.classify.periodicity import (
    MIN_STROBE_POINTS,
    SMOOTH_E1,
    find_series_period,
    recurrence_mismatch,
    section_contraction,
    section_period,
    section_scatter,
    stroboscopic_section,
)
from hipstudy.analysis.classify.rules import (
    LYAPUNOV_RELATIVE_THRESHOLD,
    MIN_SAMPLES,
    Classification,
    ModelEvidence,
    SeriesEvidence,
    decide,
    decide_model,
    model_reads_lines,
    model_reads_zero_one,
)
from hipstudy.analysis.classify.spectral import harmonic_family, spectral_lines
from hipstudy.analysis.classify.zero_one import (
    MAX_ZERO_ONE_SAMPLES,
    MIN_ZERO_ONE_SAMPLES,
    _zero_one_k,
    oversampling_guard,
)

CONSTANT_RTOL = 1e-12
"""A series whose std is below 1e-12 of its largest magnitude is constant (rounding)."""
MAX_HARMONIC_SAMPLES = 2**15
"""The harmonic test uses at most the last 32768 samples: 1/32768 of the sampling rate
resolves any suite fundamental to < 1e-3 of itself, and one FFT stays ~1 ms."""


def _float(value: float | None) -> float:
    return float("nan") if value is None else float(value)


def _periodicity(x: np.ndarray, dt: float, forcing_period: float | None,
                 scale: float) -> dict[str, object]:
    """Periodicity evidence of a series (``scale``: its std): on its stroboscopic section
    when there are enough forcing periods, else on the series at integer lags (the
    harmonic family, for an autonomous series, is the caller's)."""
    found: dict[str, object] = {}
    section = None
    if forcing_period is not None:
        section = stroboscopic_section(x, dt, float(forcing_period))
        found["n_strobe_points"] = int(section.size)
        found["strobe_spread"] = float(np.std(section) / scale)
        if section.size < MIN_STROBE_POINTS:
            section = None
    if section is not None:
        judged = find_series_period(section, scale, smooth=False)
        found["stroboscopic"] = True
        found["strobe_distinct_points"] = judged.period or int(section.size)
        step = float(forcing_period)
        source = "stroboscopic"
    else:
        smooth = bool(recurrence_mismatch(x, 1, scale)[1] < SMOOTH_E1)
        judged = find_series_period(x, scale, smooth=smooth)
        step = float(dt)
        source = "series"
    found["recurrence_mismatch"] = judged.residual
    found["residual_predictability"] = judged.predictability
    if judged.period:
        found.update(period=judged.period * step, period_points=judged.period,
                     period_source=source)
    return found


def _harmonic_family(x: np.ndarray, dt: float, forcing_period: float | None,
                     found: dict[str, object]) -> dict[str, object]:
    """The harmonic-family fields of a series, and its period from them when it is
    autonomous and ``found`` (the periodicity evidence) has none."""
    # The harmonic family is evidence for every series (a structured residual under the
    # lines of one period is not quasi-periodicity); it decides a period only when the
    # series is autonomous, because a forced series has its section.
    family = harmonic_family(x[-MAX_HARMONIC_SAMPLES:])
    out: dict[str, object] = dict(
        n_harmonic_lines=family.n_lines,
        n_harmonics_matched=family.n_matched,
        highest_harmonic=family.harmonic,
        broadband_fraction=family.broadband_fraction,
        broadband_predictability=family.predictability,
        fundamental_frequency=family.fundamental / dt,
    )
    if not found.get("period_points") and forcing_period is None and family.periodic:
        out.update(period=float(dt) / family.fundamental, period_source="harmonics")
    return out


def gather_series_evidence(values: np.ndarray, dt: float, forcing_period: float | None = None,
                           lyapunov_exponent: float | None = None,
                           lyapunov_ci_halfwidth: float | None = None,
                           lyapunov_threshold: float | None = None,
                           always_zero_one: bool = False,
                           periodicity: bool = True, lines: bool = True,
                           zero_one: bool = True) -> SeriesEvidence:
    """All data-only evidence of a series (arguments as :func:`classify_series`).

    The 0-1 test is skipped once a period is found (it misbehaves on periodic
    stroboscopic series), unless ``always_zero_one``: a model trajectory's periodicity is
    judged on its own section at solver precision, and its observable's data-only "period"
    (a chaotic stroboscopic series can pass as period + noise) must not suppress K.
    Without ``periodicity`` the series is not searched for a period (no ``period``,
    ``recurrence_mismatch``, ``residual_predictability`` or stroboscopic fields): the
    model rules of a forced case never read them, and the search cost as much as the
    rest of the series evidence. Without ``lines`` neither the harmonic family nor the
    spectral lines are measured (their fields keep their defaults): the model rules read
    them in one rule only (:func:`~.rules.model_reads_lines`). Without ``zero_one`` the
    0-1 test is not run (``k_01`` NaN, ``n_samples_01`` 0): the model rules do not read K
    where the section repeats or converges or only the first cycle was run
    (:func:`~.rules.model_reads_zero_one`), and the test was ~60 % of a one-cycle case's
    analysis.
    """
    x = np.asarray(values, dtype=float)
    if not dt > 0:
        raise ValueError(f"dt must be > 0, got {dt}.")
    n = int(x.size)
    base = {
        "n_samples": n,
        "dt": float(dt),
        "forcing_period": _float(forcing_period),
        "lyapunov_exponent": _float(lyapunov_exponent),
        "lyapunov_ci_halfwidth": _float(lyapunov_ci_halfwidth),
    }
    if x.ndim != 1 or n < MIN_SAMPLES or not np.all(np.isfinite(x)):
        return SeriesEvidence(**base, finite=bool(np.all(np.isfinite(x))))
    scale = float(np.std(x))
    if scale <= CONSTANT_RTOL * max(float(np.max(np.abs(x))), np.finfo(float).tiny):
        return SeriesEvidence(
            **base, constant=True, period=float(dt), period_points=1,
            period_source="constant", recurrence_mismatch=0.0,
        )
    found: dict[str, object] = {}

    if periodicity:
        found.update(_periodicity(x, dt, forcing_period, scale))
    if lines:
        found.update(_harmonic_family(x, dt, forcing_period, found))

    # 0-1 test after the oversampling guard, and the spectral lines.
    guarded, n_halvings = oversampling_guard(x)
    guarded = guarded[-MAX_ZERO_ONE_SAMPLES:]
    found["n_halvings"] = n_halvings
    if lines:
        found["line_fraction"], found["spectral_entropy"], found["n_lines"] = spectral_lines(
            x[-MAX_ZERO_ONE_SAMPLES * 2**n_halvings :]
        )
    reference_time = (
        float(forcing_period) if forcing_period is not None else float(dt) * 2**n_halvings
    )
    found["lyapunov_threshold"] = (
        LYAPUNOV_RELATIVE_THRESHOLD / reference_time
        if lyapunov_threshold is None
        else float(lyapunov_threshold)
    )
    if zero_one and (always_zero_one or not found.get("period_source")) and \
            guarded.size >= MIN_ZERO_ONE_SAMPLES:
        k, k_per_c = _zero_one_k(guarded, 100, 0)
        found.update(k_01=k, n_samples_01=int(guarded.size), k_per_c=k_per_c)
    return SeriesEvidence(**base, **found)


def classify_series(values: np.ndarray, dt: float, forcing_period: float | None = None,
                    lyapunov_exponent: float | None = None,
                    lyapunov_threshold: float | None = None,
                    lyapunov_ci_halfwidth: float | None = None) -> Classification:
    """Classify a uniformly sampled scalar series (data-only entry point).

    Parameters
    ----------
    values : numpy.ndarray
        The observable after transients, uniformly sampled.
    dt : float
        Sampling interval [time unit]; 1 for maps.
    forcing_period : float, optional
        Period of the forcing [time unit] (e.g. the gait period), for the stroboscopic
        section. Without it the series is treated as autonomous: a period may then also
        come from the harmonic family of its spectral lines.
    lyapunov_exponent : float, optional
        Largest Lyapunov exponent [1/time unit].
    lyapunov_threshold : float, optional
        |exponent| below it is small [1/time unit]; default ``0.02 / T_ref``.
    lyapunov_ci_halfwidth : float, optional
        Half-width of the exponent's confidence interval [1/time unit]; without it the
        exponent is compared with the threshold alone.

    Returns
    -------
    Classification
        :func:`decide` applied to :func:`gather_series_evidence`: the label, the reason and
        the series evidence (the rules are in the package docstring).
    """
    evidence = gather_series_evidence(values, dt, forcing_period, lyapunov_exponent,
                                      lyapunov_ci_halfwidth, lyapunov_threshold)
    return decide(evidence)


def gather_model_evidence(section: np.ndarray | None, section_tolerance: np.ndarray | None,
                          lyapunov_exponent: float | None, lyapunov_ci_halfwidth: float | None,
                          floquet_multiplier: float | None, series: np.ndarray | None,
                          dt: float | None, forcing_period: float | None,
                          n_cycles: int) -> ModelEvidence:
    """All evidence of a model trajectory (arguments as :func:`classify_model`)."""
    period = _float(forcing_period)
    points = np.empty((0, 0)) if section is None else np.atleast_2d(np.asarray(section, float))
    if points.size == 0:
        points = np.empty((0, 0))
    found: dict[str, object] = {"n_section_points": int(points.shape[0])}
    if points.shape[0] >= 2:
        if section_tolerance is None:
            raise ValueError("section_tolerance is required with a section of >= 2 points.")
        tol = np.broadcast_to(np.asarray(section_tolerance, float), (points.shape[1],))
        if not np.all(tol > 0):
            raise ValueError(f"section_tolerance must be > 0 per component, got {tol}.")
        found["section_period"] = section_period(points, tol)
        found["section_contraction"], found["section_offset"] = section_contraction(points, tol)
        found["section_scatter"] = section_scatter(points, tol)
    evidence = ModelEvidence(
        n_cycles=int(n_cycles),
        forcing_period=period,
        floquet_multiplier=_float(floquet_multiplier),
        lyapunov_exponent=_float(lyapunov_exponent),
        lyapunov_ci_halfwidth=_float(lyapunov_ci_halfwidth),
        lyapunov_threshold=LYAPUNOV_RELATIVE_THRESHOLD / period,
        **found,
    )
    if series is None or dt is None:
        return evidence
    # A forced model's period is its section's, and its rules read the observable's lines
    # in one rule only and its 0-1 test K in rules 4-6 only; an unforced one is decided
    # from the series by the data-only rules, which need all of it.
    forced = forcing_period is not None
    series_evidence = gather_series_evidence(
        series, dt, forcing_period, always_zero_one=True, periodicity=not forced,
        lines=not forced or model_reads_lines(evidence),
        zero_one=model_reads_zero_one(evidence))
    reference = period if forced else float(dt) * 2**series_evidence.n_halvings
    return replace(evidence, lyapunov_threshold=LYAPUNOV_RELATIVE_THRESHOLD / reference,
                   series=series_evidence)


def classify_model(section: np.ndarray | None, section_tolerance: np.ndarray | None,
                   lyapunov_exponent: float | None, lyapunov_ci_halfwidth: float | None,
                   floquet_multiplier: float | None, series: np.ndarray | None,
                   dt: float | None, forcing_period: float | None,
                   n_cycles: int) -> Classification:
    """Classify a model trajectory (model entry point).

    Parameters
    ----------
    section : numpy.ndarray or None
        Stroboscopic section, shape (n_points, n_state): the state at each gait-cycle
        start over the last cycles [SI]. None or empty with fewer than 2 cycles or an
        unforced gait.
    section_tolerance : numpy.ndarray or None
        Per-component absolute tolerance [state units], e.g. from
        :func:`~hipstudy.analysis.classify.periodicity.section_tolerance`.
    lyapunov_exponent, lyapunov_ci_halfwidth : float or None
        lambda_1 from the tangent-linear equations and its confidence half-width [1/s].
    floquet_multiplier : float or None
        |mu_max| of the monodromy matrix [-].
    series : numpy.ndarray or None
        An observable (e.g. the head acceleration), uniformly sampled, for the 0-1 test
        and the spectral lines.
    dt : float or None
        Its sampling interval [s].
    forcing_period : float or None
        Gait period [s]; None for an unforced gait.
    n_cycles : int
        Gait cycles simulated.

    Returns
    -------
    Classification
        :func:`decide_model` applied to :func:`gather_model_evidence`: the label, the
        reason, and the section and series evidence (the rules are in the package
        docstring).
    """
    evidence = gather_model_evidence(section, section_tolerance, lyapunov_exponent,
                                     lyapunov_ci_halfwidth, floquet_multiplier, series, dt,
                                     forcing_period, n_cycles)
    return decide_model(evidence)
