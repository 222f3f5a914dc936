"""Model entry point of the classifier: section tolerance and period, and the rules on
synthetic evidence (one row per rule), plus the data-only rules as a pure function."""

import itertools
import re
from dataclasses import replace

import numpy as np
import pytest

from hipstudy.analysis.classify import (
    ModelEvidence,
    SeriesEvidence,
    classify_model,
    decide,
    decide_model,
    section_contraction,
    section_period,
    section_tolerance,
)
from hipstudy.analysis.classify.rules import model_reads_zero_one
from tests.analysis import systems

RTOL, ATOL_POSITION_M, ATOL_VELOCITY_M_S = 1e-6, 1e-12, 1e-8
FIXED_POINT = np.array([3e-5, -2e-5, 1e-3, -4e-4])
"""A section point (x, y [m], vx, vy [m/s]) of the order of the model's: inside a
radial clearance of tens of um, sliding at mm/s."""
GAIT_PERIOD_S = 1.0


def _tolerance(section):
    return section_tolerance(section, RTOL, ATOL_POSITION_M, ATOL_VELOCITY_M_S, factor=100.0)


def test_section_tolerance_is_factor_times_the_local_tolerance():
    section = np.array([FIXED_POINT, -2.0 * FIXED_POINT])
    tol = _tolerance(section)
    expected = 100.0 * (
        np.array([ATOL_POSITION_M] * 2 + [ATOL_VELOCITY_M_S] * 2) + RTOL * 2 * np.abs(FIXED_POINT)
    )
    np.testing.assert_allclose(tol, expected, rtol=1e-15)
    # Positions: 100 (1e-12 + 1e-6 * 6e-5) m = 6.1e-9 m; velocities 100 (1e-8 + 2e-9) m/s.
    assert tol[0] == pytest.approx(6.1e-9)
    with pytest.raises(ValueError, match="atol_position_m"):
        section_tolerance(section, RTOL, 0.0, ATOL_VELOCITY_M_S)
    with pytest.raises(ValueError, match="empty"):
        section_tolerance(np.empty((0, 4)), RTOL, ATOL_POSITION_M, ATOL_VELOCITY_M_S)


def _orbit(period, n_points, jitter=0.0, seed=0):
    """n_points section points of a period-p orbit (distinct points 1e-6 m / 1e-4 m/s
    apart), with optional Gaussian jitter relative to the state."""
    offsets = np.array([1e-6, 1e-6, 1e-4, 1e-4]) * np.arange(period)[:, None]
    points = (FIXED_POINT + offsets)[np.arange(n_points) % period]
    noise = np.random.default_rng(seed).standard_normal(points.shape)
    return points + jitter * np.abs(FIXED_POINT) * noise


@pytest.mark.parametrize("period", [1, 2, 3])
def test_section_period_finds_periods_1_2_3(period):
    section = _orbit(period, 12)
    assert section_period(section, _tolerance(section)) == period
    # Fewer than 2p points cannot show a period p (not every phase compared).
    short = section[: 2 * period - 1]
    assert section_period(short, _tolerance(short)) == 0


def test_section_period_against_solver_precision():
    # Period 1 with 1e-12 relative jitter (rounding-level) repeats: the jitter is 3e-17 m,
    # far below the 3e-9 m tolerance.
    still = _orbit(1, 10, jitter=1e-12)
    assert section_period(still, _tolerance(still)) == 1
    # A drift of 1e-6 m per cycle is 300 tolerances: not periodic at solver precision,
    # although it is 3 % of the position (the old 3 % rule would have accepted it).
    drift = _orbit(1, 10) + np.outer(np.arange(10), [1e-6, 0.0, 0.0, 0.0])
    assert section_period(drift, _tolerance(drift)) == 0


def _converging(n_points, contraction=0.6, offset_m=1e-6):
    """A section converging geometrically onto FIXED_POINT."""
    direction = np.array([1.0, -1.0, 100.0, 50.0])
    return FIXED_POINT + offset_m * np.outer(contraction ** np.arange(n_points), direction)


def test_section_contraction_measures_the_rate():
    section = _converging(6)
    rate, offset = section_contraction(section, _tolerance(section))
    assert rate == pytest.approx(0.6, rel=1e-9)
    assert offset > 1.0
    random = _orbit(1, 6, jitter=0.1)
    assert np.isnan(section_contraction(random, _tolerance(random))[0])


CHAOTIC_SERIES = systems.logistic(4.0, 5000)
REGULAR_SERIES = systems.quasi_periodic(5000)
RANDOM_SECTION = _orbit(1, 8, jitter=0.3, seed=4)
"""A section that repeats at no period (30 % scatter)."""


def _scattered(tolerances, n_points=8, alternate=False):
    """FIXED_POINT with period-1 differences of about ``tolerances`` section tolerances in
    every component, neither contracting nor growing: the integration's noise on a settled
    orbit (measured up to 11 tolerances with the tangent vectors in the step control).
    ``alternate``: two points in turn, a period 2 at solver precision."""
    unit = _tolerance(np.array([FIXED_POINT]))
    steps = (np.array([0.0, 1.0] * (n_points // 2)) if alternate
             else np.array([0.0, 1.0, 2.1, 1.2, 0.1, 1.9, 0.6, 1.5])[:n_points])
    return FIXED_POINT + tolerances * np.outer(steps, unit)


def _model(section, lam, half, mu=float("nan"), series=None, n_cycles=None):
    n = n_cycles if n_cycles is not None else (0 if section is None else len(section))
    tol = None if section is None else _tolerance(section)
    return classify_model(
        section, tol, lam, half, mu, series, 1.0 if series is not None else None,
        GAIT_PERIOD_S, n,
    )


RULE_TABLE = [
    # (case, evidence, label, key phrase of the reason)
    (
        "periodic section",
        lambda: _model(_orbit(1, 6), -25.0, 1.0, 0.002),
        "periodic",
        "periodic, period 1 gait cycle, |μ_max| = 0.002 (stable), λ₁ = -25 ± 1 1/s",
    ),
    (
        "period-2 section",
        lambda: _model(_orbit(2, 8), -3.0, 0.5, 0.4),
        "periodic",
        "period 2 gait cycles",
    ),
    (
        "periodic section but lambda above 0",
        lambda: _model(_orbit(1, 6), 2.0, 0.5),
        "unresolved",
        "but λ₁ = 2 ± 0.5 1/s is above 0 (|λ₁| > 0.02 1/s)",
    ),
    (
        "contracting section",
        lambda: _model(_converging(3), -25.0, 3.0),
        "unresolved",
        "transient: 3 gait cycles, converging at λ₁ = -25 ± 3 1/s (contraction 0.6 per cycle",
    ),
    (
        "chaotic, lambda CI above 0",
        lambda: _model(RANDOM_SECTION, 0.5, 0.05, series=CHAOTIC_SERIES),
        "chaotic",
        "chaotic: λ₁ = 0.5 ± 0.05 1/s > 0",
    ),
    (
        "lambda CI above 0 but the 0-1 test says regular",
        lambda: _model(RANDOM_SECTION, 0.5, 0.05, series=REGULAR_SERIES),
        "unresolved",
        "is not >= 0.8",
    ),
    (
        "lambda CI straddling 0, regular lines",
        lambda: _model(RANDOM_SECTION, 0.01, 0.05, series=REGULAR_SERIES),
        "quasi-periodic",
        "quasi-periodic: the section does not repeat",
    ),
    (
        "lambda CI straddling 0, chaotic data",
        lambda: _model(RANDOM_SECTION, 0.01, 0.05, series=CHAOTIC_SERIES),
        "unresolved",
        "is compatible with 0",
    ),
    (
        "lambda CI straddling 0, lines of one period",
        lambda: _model(RANDOM_SECTION, 0.01, 0.05, series=systems.logistic(3.5, 5000)
                       + 0.002 * systems.logistic(4.0, 5000, x0=0.123)),
        "unresolved",
        "harmonics of one fundamental: not two frequencies",
    ),
    (
        "contracting section, lambda compatible with 0",
        lambda: _model(_converging(5, contraction=0.99), -0.001, 0.01, series=REGULAR_SERIES),
        "unresolved",
        "but it contracts (0.99 per cycle)",
    ),
    (
        "NaN lambda",
        lambda: _model(RANDOM_SECTION, float("nan"), float("nan"), series=CHAOTIC_SERIES),
        "unresolved",
        "λ₁ not computed",
    ),
    (
        "lambda without interval",
        lambda: _model(RANDOM_SECTION, 0.5, float("nan"), series=CHAOTIC_SERIES),
        "unresolved",
        "(interval not computed)",
    ),
    (
        "lambda below 0 but the section neither repeats nor contracts",
        lambda: _model(RANDOM_SECTION, -5.0, 0.5),
        "unresolved",
        "says the motion settles",
    ),
    (
        "section at the integration's noise, stable orbit",
        lambda: _model(_scattered(5.0), -25.0, 1.0, 2e-10),
        "periodic",
        "periodic, period 1 gait cycle within the integration's noise: the section repeats "
        "to 9 tolerances (<= 100 with λ₁'s interval below 0 and |μ_max| < 1)",
    ),
    (
        # A period found at solver precision is kept: a small period-2 orbit past a period
        # doubling is real, even within the noise bound.
        "a period 2 at solver precision within the noise bound, stable orbit",
        lambda: _model(_scattered(5.0, alternate=True), -3.0, 0.1, 0.034),
        "periodic",
        "periodic, period 2 gait cycles",
    ),
    (
        # Noise whose last differences fall by chance (one time in ~24) is still noise.
        "section noise that happens to contract, stable orbit",
        lambda: _model(_converging(6), -25.0, 1.0, 2e-10),
        "periodic",
        "period 1 gait cycle within the integration's noise",
    ),
    (
        "section at the integration's noise, no multiplier computed",
        lambda: _model(_scattered(5.0), -25.0, 1.0),
        "periodic",
        "(<= 100 with λ₁'s interval below 0 and |μ_max| not computed)",
    ),
    (
        # Two points are one difference: too little to call noise (rule 0 needs 4).
        "two section points within the noise bound",
        lambda: _model(_scattered(5.0, n_points=2), -25.0, 1.0, 2e-10),
        "unresolved",
        "says the motion settles",
    ),
    (
        "section at the integration's noise, lambda compatible with 0",
        lambda: _model(_scattered(5.0), -0.5, 1.0, 0.9),
        "unresolved",
        "is compatible with 0",
    ),
    (
        "section at the integration's noise, unstable multiplier",
        lambda: _model(_scattered(5.0), -25.0, 1.0, 1.2),
        "unresolved",
        "says the motion settles",
    ),
    (
        "section scattering beyond the noise bound",
        lambda: _model(_scattered(150.0), -25.0, 1.0, 2e-10),
        "unresolved",
        "says the motion settles",
    ),
    (
        "one cycle",
        lambda: _model(None, -25.0, 1.0, n_cycles=1),
        "unresolved",
        "transient: the first gait cycle, λ₁ = -25 ± 1 1/s; run solver.cycles=6",
    ),
    (
        "one cycle, no exponent",
        lambda: _model(None, None, None, n_cycles=1),
        "unresolved",
        "transient: the first gait cycle, λ₁ not computed; run solver.cycles=8",
    ),
]


@pytest.mark.parametrize(
    ("case", "make", "label", "phrase"), RULE_TABLE, ids=[r[0] for r in RULE_TABLE]
)
def test_model_rules(case, make, label, phrase):
    result = make()
    assert result.label == label, result.reason
    assert phrase in result.reason, result.reason
    assert not re.search(r"\bnan\b", result.reason, re.IGNORECASE), result.reason


def test_transient_estimate_is_enough_cycles():
    # The contracting section (0.6 per cycle, last step 109 tolerances after 3 cycles) asks
    # for N cycles; continuing the same convergence to N cycles does repeat at precision.
    result = _model(_converging(3), -25.0, 3.0)
    needed = result.cycles_needed
    assert f"run solver.cycles >= {needed}" in result.reason
    longer = _converging(needed)
    assert section_period(longer, _tolerance(longer)) == 1
    # ... and needed - 4 (the window less one) would not yet.
    shorter = _converging(needed - 4)
    assert section_period(shorter, _tolerance(shorter)) == 0
    # One cycle with lambda = -25 1/s: ln(1e-4) / (-25 * 1 s) = 0.37 cycles of decay, at
    # least 2, plus the 4-point window = 6.
    assert _model(None, -25.0, 1.0, n_cycles=1).cycles_needed == 6


def test_periodic_model_reports_period_in_seconds_and_the_multiplier():
    result = _model(_orbit(2, 8), -3.0, 0.5, 0.4)
    assert result.period == pytest.approx(2 * GAIT_PERIOD_S)
    assert result.period_points == 2 and result.period_source == "section"
    assert result.floquet_multiplier == 0.4 and result.lyapunov_ci_halfwidth == 0.5


def test_data_only_rules_are_a_pure_function_of_the_evidence():
    chaotic = SeriesEvidence(n_samples=5000, dt=1.0, k_01=0.95, n_samples_01=5000,
                             line_fraction=0.3, lyapunov_threshold=0.02)
    assert decide(chaotic).label == "chaotic"
    # An exponent whose interval is below 0 vetoes it.
    vetoed = SeriesEvidence(**{**chaotic.__dict__, "lyapunov_exponent": -0.5,
                               "lyapunov_ci_halfwidth": 0.1})
    assert decide(vetoed).label == "unresolved"
    too_short = SeriesEvidence(n_samples=100, dt=1.0)
    assert "at least 256 samples" in decide(too_short).reason


@pytest.mark.parametrize(("case", "make", "label", "phrase"), RULE_TABLE,
                         ids=[r[0] for r in RULE_TABLE])
def test_forced_model_rules_decide_alike_on_the_full_series_evidence(case, make, label,
                                                                      phrase, monkeypatch):
    # classify_model skips, for a forced gait, the observable's data-only period search
    # (its period is the section's), outside rule 5 (model_reads_lines) its spectral lines
    # and outside rules 4-6 (model_reads_zero_one) its 0-1 test: with all of it gathered,
    # every rule row decides alike, and K differs only where no rule reads it (NaN then).
    from hipstudy.analysis.classify import evidence

    gather = evidence.gather_series_evidence
    monkeypatch.setattr(evidence, "gather_series_evidence", lambda *a, **kw: gather(
        *a, **{**kw, "periodicity": True, "lines": True, "zero_one": True}))
    full, skipped = make(), None
    monkeypatch.undo()
    skipped = make()
    assert (full.label, full.reason, full.cycles_needed) == \
        (skipped.label, skipped.reason, skipped.cycles_needed)
    assert full.k_01 == skipped.k_01 or np.isnan(skipped.k_01)
    # The rows whose K is read, and only those, keep it (the others have no series, or
    # a contracting section: "contracting section, lambda compatible with 0").
    reads = {"chaotic, lambda CI above 0", "lambda CI above 0 but the 0-1 test says regular",
             "lambda CI straddling 0, regular lines", "lambda CI straddling 0, chaotic data",
             "lambda CI straddling 0, lines of one period", "NaN lambda",
             "lambda without interval"}
    assert np.isfinite(skipped.k_01) == (case in reads)
    assert np.isfinite(full.k_01) == (case in reads
                                      or case == "contracting section, lambda compatible with 0")


def _evidence_grid():
    """Model evidence over every branch of decide_model: section period 0/1, 0/1/5 section
    points, forced or not, λ₁ positive/negative/zero/no interval/not computed, a contraction
    or none."""
    lambdas = [(0.5, 0.05), (-5.0, 0.5), (0.001, 0.05), (0.5, float("nan")),
               (float("nan"), float("nan"))]
    for period, points, forcing, (lam, half), contraction in itertools.product(
            (0, 1), (0, 1, 5), (GAIT_PERIOD_S, float("nan")), lambdas, (0.6, float("nan"))):
        if period and points < 2:
            continue
        yield ModelEvidence(n_cycles=max(points, 1), n_section_points=points,
                            section_period=period, section_contraction=contraction,
                            section_offset=10.0 if np.isfinite(contraction) else float("nan"),
                            forcing_period=forcing, lyapunov_exponent=lam,
                            lyapunov_ci_halfwidth=half, lyapunov_threshold=0.02)


def test_model_rules_read_k_exactly_where_model_reads_zero_one_says():
    # Where model_reads_zero_one is False (the 0-1 test is skipped), the label and reason
    # are those of every other K; where it is True some K changes them, so skipping there
    # would change a class.
    series = SeriesEvidence(n_samples=5000, dt=1.0, n_samples_01=5000, line_fraction=0.95,
                            lyapunov_threshold=0.02)
    grid = list(_evidence_grid())
    read = 0
    for e in grid:
        outcomes = {
            (c.label, c.reason) for k in (0.0, 0.5, 0.99, float("nan"))
            for c in [decide_model(replace(e, series=replace(series, k_01=k)))]}
        if model_reads_zero_one(e):
            read += 1
            assert len(outcomes) > 1, e
        else:
            assert len(outcomes) == 1, e
    # Both kinds occur: 46 of the 80 evidence records do not read K.
    assert (len(grid), len(grid) - read) == (80, 46)
