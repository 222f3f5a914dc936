"""Gathering the evidence and applying the rules: the entry points."""

from __future__ import annotations

import numpy as np

from hipstudy.analysis.classify.periodicity import (
    MAX_PERIOD,
    MIN_STROBE_POINTS,
    PERIOD_TOL,
    SMOOTH_E1,
    _find_period,
    recurrence_mismatch,
    stroboscopic_section,
)
from hipstudy.analysis.classify.rules import Classification
from hipstudy.analysis.classify.spectral import N_LINES, spectral_lines
from hipstudy.analysis.classify.zero_one import (
    K_CHAOS,
    K_REGULAR,
    MAX_ZERO_ONE_SAMPLES,
    MIN_ZERO_ONE_SAMPLES,
    _zero_one_k,
    oversampling_guard,
)

MIN_SAMPLES = 256
QUASI_PERIODIC_LINE_FRACTION = 0.9
PURE_LINE_FRACTION = 0.995
LYAPUNOV_RELATIVE_THRESHOLD = 0.02
CONSTANT_RTOL = 1e-12


def classify_series(
    values: np.ndarray,
    dt: float,
    forcing_period: float | None = None,
    lyapunov_exponent: float | None = None,
    lyapunov_threshold: float | None = None,
) -> Classification:
    """Classify a uniformly sampled scalar series; the module docstring gives the rules.

    Parameters
    ----------
    values : numpy.ndarray
        The observable after transients, uniformly sampled.
    dt : float
        Sampling interval [time unit]; 1 for maps.
    forcing_period : float, optional
        Period of the forcing [time unit] (e.g. the gait period), for the stroboscopic
        section.
    lyapunov_exponent : float, optional
        Largest Lyapunov exponent [1/time unit], e.g. from :func:`largest_lyapunov`.
    lyapunov_threshold : float, optional
        Exponent above which it supports chaos [1/time unit]; default ``0.02 / T_ref``.

    Returns
    -------
    Classification
        Label and evidence.
    """
    x = np.asarray(values, dtype=float)
    if not dt > 0:
        raise ValueError(f"dt must be > 0, got {dt}.")
    n = x.size
    evidence: dict[str, object] = {"n_samples": n, "dt": float(dt)}
    if lyapunov_exponent is not None:
        evidence["lyapunov_exponent"] = float(lyapunov_exponent)
    if x.ndim != 1 or n < MIN_SAMPLES or not np.all(np.isfinite(x)):
        return Classification(
            "unresolved",
            f"needs a finite 1-D series of at least {MIN_SAMPLES} samples, got {n}.",
            **evidence,
        )
    scale = float(np.std(x))
    if scale <= CONSTANT_RTOL * max(float(np.max(np.abs(x))), np.finfo(float).tiny):
        return Classification(
            "periodic",
            "constant series: an equilibrium (fixed point).",
            **evidence,
            period_points=1,
            period=float(dt),
            recurrence_mismatch=0.0,
        )

    # 1. Periodicity, on the stroboscopic section when there are enough forcing periods.
    strobe = None
    if forcing_period is not None:
        section = stroboscopic_section(x, dt, float(forcing_period))
        evidence["n_strobe_points"] = int(section.size)
        evidence["strobe_spread"] = float(np.std(section) / scale)
        if section.size >= MIN_STROBE_POINTS:
            strobe = section
    if strobe is not None:
        e = recurrence_mismatch(strobe, 3 * MAX_PERIOD, scale)
        period_samples, lag, mismatch = _find_period(e, smooth=False, max_period=MAX_PERIOD)
        period_time = period_samples * float(forcing_period)
        evidence["stroboscopic"] = True
        evidence["strobe_distinct_points"] = lag if lag else int(strobe.size)
    else:
        e1 = recurrence_mismatch(x, 1, scale)[1]
        smooth = bool(e1 < SMOOTH_E1)
        max_period = n // 4 if smooth else MAX_PERIOD
        e = recurrence_mismatch(x, 3 * max_period + 2, scale)
        period_samples, lag, mismatch = _find_period(e, smooth=smooth, max_period=max_period)
        period_time = period_samples * float(dt)
    evidence["recurrence_mismatch"] = mismatch
    if lag:
        evidence["period"] = float(period_time)
        evidence["period_points"] = lag

    # 2. 0-1 test after the oversampling guard, and the spectral lines.
    guarded, n_halvings = oversampling_guard(x)
    guarded = guarded[-MAX_ZERO_ONE_SAMPLES:]
    evidence["n_halvings"] = n_halvings
    evidence["line_fraction"], evidence["spectral_entropy"], evidence["n_lines"] = spectral_lines(
        x[-MAX_ZERO_ONE_SAMPLES * 2**n_halvings :]
    )
    reference_time = (
        float(forcing_period) if forcing_period is not None else float(dt) * 2**n_halvings
    )
    threshold = (
        LYAPUNOV_RELATIVE_THRESHOLD / reference_time
        if lyapunov_threshold is None
        else float(lyapunov_threshold)
    )
    evidence["lyapunov_threshold"] = threshold
    lyapunov_chaotic = None if lyapunov_exponent is None else bool(lyapunov_exponent > threshold)

    if lag:
        if lyapunov_chaotic:
            return Classification(
                "unresolved",
                f"period {lag} found but the Lyapunov exponent {lyapunov_exponent:.3g} "
                f"exceeds {threshold:.3g}.",
                **evidence,
            )
        where = "stroboscopic section" if strobe is not None else "series"
        return Classification(
            "periodic",
            f"the {where} repeats with period {lag} (mismatch {mismatch:.2g} < {PERIOD_TOL}).",
            **evidence,
        )

    if guarded.size < MIN_ZERO_ONE_SAMPLES:
        return Classification(
            "unresolved",
            f"no period found and only {guarded.size} samples after {n_halvings} halvings "
            f"(the 0-1 test needs {MIN_ZERO_ONE_SAMPLES}).",
            **evidence,
        )
    k, k_per_c = _zero_one_k(guarded, 100, 0)
    evidence["k_01"] = k
    evidence["n_samples_01"] = int(guarded.size)
    evidence["k_per_c"] = k_per_c
    line_fraction = evidence["line_fraction"]

    if k >= K_CHAOS:
        if line_fraction >= PURE_LINE_FRACTION:
            reason = (
                f"0-1 test K = {k:.2f} says chaotic but {line_fraction:.4f} of the power is "
                f"in {N_LINES} spectral lines."
            )
            return Classification("unresolved", reason, **evidence)
        if lyapunov_chaotic is False:
            reason = (
                f"0-1 test K = {k:.2f} says chaotic but the Lyapunov exponent "
                f"{lyapunov_exponent:.3g} is not above {threshold:.3g}."
            )
            return Classification("unresolved", reason, **evidence)
        return Classification(
            "chaotic", f"no period, 0-1 test K = {k:.2f} >= {K_CHAOS}.", **evidence
        )
    if k <= K_REGULAR:
        if line_fraction < QUASI_PERIODIC_LINE_FRACTION:
            reason = (
                f"0-1 test K = {k:.2f} says regular but only {line_fraction:.2f} of the "
                f"power is in spectral lines."
            )
            return Classification("unresolved", reason, **evidence)
        if lyapunov_chaotic:
            reason = (
                f"0-1 test K = {k:.2f} says regular but the Lyapunov exponent "
                f"{lyapunov_exponent:.3g} exceeds {threshold:.3g}."
            )
            return Classification("unresolved", reason, **evidence)
        return Classification(
            "quasi-periodic",
            f"no period, 0-1 test K = {k:.2f} <= {K_REGULAR}, {line_fraction:.3f} of the power "
            f"in spectral lines.",
            **evidence,
        )
    return Classification(
        "unresolved",
        f"no period and the 0-1 test is inconclusive (K = {k:.2f}).",
        **evidence,
    )
