"""Response classification: periodic, quasi-periodic, chaotic, or unresolved, with evidence.

Two entry points, both "gather evidence, then apply pure rules":

- :func:`classify_series` (``values, dt, forcing_period=None, lyapunov_exponent=None,
  lyapunov_threshold=None, lyapunov_ci_halfwidth=None``): any scalar series, data only
  (the public validation suite) -> :func:`gather_series_evidence` -> :func:`decide`.
- :func:`classify_model` (``section, section_tolerance, lyapunov_exponent,
  lyapunov_ci_halfwidth, floquet_multiplier, series, dt, forcing_period, n_cycles``): a
  model trajectory -> :func:`gather_model_evidence` -> :func:`decide_model`.

Modules, one per method: :mod:`.zero_one` (0-1 test, oversampling guard),
:mod:`.lyapunov` (data-only two-trajectory exponent), :mod:`.periodicity` (series periods
against the noise floor, model sections against solver precision), :mod:`.spectral`
(lines, harmonic family), :mod:`.rules` (labels, evidence records, the rules),
:mod:`.evidence` (the entry points). Every threshold is a named constant documented with
its reason in its module.

Evidence of a data series
-------------------------
- **Periodicity** (first: the 0-1 test misbehaves on constant or periodic stroboscopic
  series). With ``forcing_period`` and >= 16 forcing periods the series is sampled once
  per period (exact samples, or a cubic spline when the period is not a whole number of
  samples); otherwise the series itself, at integer lags 1..32 (maps, coarse sampling) or,
  for a smooth series (e(1) < 0.25), at its first 8 recurrence minima after it has
  decorrelated (e >= 0.5) with mismatch e <= 0.1, up to a quarter of the record. A lag p
  is a period when the *residual after it* (the series minus its mean profile over p,
  rms over the series' std) is <= 1e-4 (resolution: clean suite series leave <= 1e-5),
  or is <= 0.1 and noise: the nearest-neighbour prediction of each residual sample from
  its delay vector (dimensions 1, 2, 3, the best counts) leaves >= 0.7 of the error of an
  independent draw. White noise gives 0.94-1.01; the 2 % logistic and Hénon components of
  the tests give 0.12-0.13, smooth deviations (near-returns of a quasi-periodic orbit)
  0.01, a limit cycle's phase slip at an integer lag 0.00-0.47 (noisy). So 1 % noise on a
  periodic series is periodic and 2 % of logistic chaos on it is not, although both leave
  a 0.01-0.02 mismatch (the former fixed 3 % tolerance accepted both).
- **Harmonic family** (no forcing period, no integer period): a limit cycle sampled at a
  rate incommensurate with its period recurs at no integer lag, but all its spectral lines
  are harmonics k f0 of one fundamental, folded by the sampling. Lines: Blackman-Harris
  periodogram peaks above 1e-8 of the strongest (12 dB over the window's -92 dB
  sidelobes) and 100x the median bin (noise exceeds that with probability e^-69), above
  the DC lobe, located by a log-parabola. The fundamental is the strongest line / j,
  j = 1..3; lines match harmonics k <= 50 within 0.5 bin, the fundamental refitted by
  least squares on every match. Periodic (period 1 / f0 in time units) when every line is
  matched and the power outside the harmonics' main lobes is <= 1 % of the total and
  either <= 1e-6 (resolution) or unpredictable (the same 0.7 noise test on that
  residual). Two incommensurate fundamentals leave an unmatched line and do not pass.
- **0-1 test for chaos** (Gottwald & Melbourne 2004/2009, modified mean-square
  displacement, median over 100 random c in (pi/5, 4pi/5), at most the last 20 000 samples),
  after the oversampling guard: while (max - min) / mean|dx| > 10 every second sample is
  dropped, because oversampled chaos looks locally smooth and the test then calls it
  regular. K >= 0.8 chaotic, K <= 0.2 regular (margins around the ideal 1 and 0; at a few
  thousand samples regular series give |K| < 0.05, chaotic ones > 0.95). Needs >= 1000
  samples after the guard. Not run once a period is found.
- **Spectral lines** (Hann periodogram): ``line_fraction`` = power within +-3 bins of the
  32 strongest peaks; spectral entropy and line count as evidence.
- **Largest Lyapunov exponent**, when given, with its confidence half-width when given:
  *positive* when the interval lies above 0 and the exponent above the threshold
  0.02 / T_ref (T_ref the forcing period, else the guarded sampling interval: a finite-time
  estimate of 0 fluctuates by O(1 / record), chaos that matters separates by > 2 % per
  reference time), *negative* symmetrically, else *zero*. Data-only, an exponent without
  an interval is compared with the threshold alone (half-width 0).

Rules for a data series (:func:`decide`, in order)
--------------------------------------------------
1. Non-finite, not 1-D, or fewer than 256 samples: ``unresolved``.
2. Constant (std <= 1e-12 of the largest magnitude): ``periodic`` (an equilibrium).
3. A period (section, integer lag or harmonic family): ``periodic`` with the period in
   time units, unless the exponent is positive (``unresolved``).
4. Fewer than 1000 samples after the guard: ``unresolved``.
5. K >= 0.8: ``chaotic``, unless >= 99.5 % of the power is in 32 lines (not broadband; a
   little noise on a quasi-periodic series raises K) or the exponent is zero/negative
   (``unresolved``).
6. K <= 0.2: ``quasi-periodic`` if >= 90 % of the power is in lines, the lines are *not*
   all harmonics of one fundamental (one period plus a structured residual is
   small-amplitude dynamics beyond the period, not two frequencies) and the exponent is
   not positive or negative; otherwise ``unresolved``.
7. 0.2 < K < 0.8: ``unresolved``.

Rules for a model trajectory (:func:`decide_model`, in order)
-------------------------------------------------------------
Evidence: the stroboscopic section (state at each gait-cycle start) judged against the
solver's precision, ``section_tolerance`` per component (e.g. :func:`section_tolerance`
= atol + rtol |s|, factor 1 reasoned and measured there); its period p is the smallest p <= 8 with
|s_{n+p} - s_n| <= tol for every component and every pair in the last max(2p, 4) points
(at least 2p points). Its contraction is the geometric mean of the last 3 ratios of
successive differences (in tolerance units) when all are < 1. lambda_1 +- half-width
[1/s] from the tangent-linear equations: a class rests on it only where the interval
excludes 0 (positive/negative as above with T_ref the gait period; without an interval
it is never positive or negative). |mu_max| of the monodromy matrix is reported (stable
when < 1). The data-only evidence of ``series`` supplies the 0-1 test K and the lines
(with a forcing period the series is not searched for a period of its own, and its lines
are measured only where rule 5 reads them: :func:`~.rules.model_reads_lines`). The 0-1
test is run only where a rule reads K (:func:`~.rules.model_reads_zero_one`): not for a
repeating or converging section nor the first gait cycle of a forced gait, whose K is
NaN. There it would decide nothing and mislead: on the default case's periodic orbit the
last 20 000 guarded samples of ẍ span under two gait cycles and give K = 0.996.

0. No period at solver precision, but at least 4 section points whose period-1 scatter
   over the last 4 is at most ``SECTION_NOISE_TOLERANCES`` = 100 tolerances, lambda_1's
   interval below 0 and |mu_max| < 1 (or not computed): ``periodic``, "periodic, period 1
   gait cycle within the integration's noise: the section repeats to s tolerances ...".
   The tangent vectors' error counts in the step control, so every cycle takes other
   steps and a settled section scatters by the global error (measured up to 11
   tolerances), where the rules below would call it unresolved.
1. Section repeats with period p: ``periodic``, "periodic, period p gait cycle(s),
   |mu_max| = ..., lambda_1 = ... +- ... 1/s"; ``unresolved`` if lambda_1 is positive.
2. Fewer than 2 section points: with a forcing period ``unresolved``, "transient: the
   first gait cycle, lambda_1 = ...; run solver.cycles=N", N = max(2, ln(1e-4) /
   (lambda_1 T)) + 4 when lambda_1 is negative (a start-up offset of the order of the
   clearance must decay 1e-4 to reach the section tolerance, then fill the 4-point
   window), else 8. Unforced gait: the data-only rules on ``series`` with lambda_1.
3. Not repeating, contracting, lambda_1 negative: ``unresolved``, "transient: n cycles,
   converging at lambda_1 = ... (contraction q per cycle); run solver.cycles >= N", with
   N = n + ceil(ln(d) / -ln(q)) + 4, d the last difference in tolerance units.
4. lambda_1 positive (and the section not periodic): ``chaotic`` if the 0-1 test on the
   observable agrees (K >= 0.8), else ``unresolved``.
5. lambda_1 zero (interval includes 0, or |lambda_1| <= 0.02 / T): ``unresolved`` if the
   section still contracts (a slow transient); ``quasi-periodic`` if K <= 0.2, >= 90 % of
   the power is in lines and the lines are not all harmonics of one fundamental; else
   ``unresolved`` with the values.
6. Anything else (lambda_1 negative without contraction, not computed, or without an
   interval while large): ``unresolved`` with the disagreement stated.

Every reason gives thresholds with units and says "not computed", never "nan".

Limitations: a data-only test cannot tell measurement noise on an equilibrium from chaos,
nor a deviation below 1e-4 of the signal (1e-3 for the harmonic family) from resolution;
white noise above 10 % of the signal hides a period (``unresolved``). Phase-coherent chaos
whose broadband part is below 1 % of the power and whose lines are all harmonics would
reach the noise test of the harmonic family, which then decides.
"""

from hipstudy.analysis.classify.evidence import (
    classify_model,
    classify_series,
    gather_model_evidence,
    gather_series_evidence,
)
from hipstudy.analysis.classify.lyapunov import largest_lyapunov
from hipstudy.analysis.classify.periodicity import (
    find_series_period,
    period_residual,
    recurrence_mismatch,
    residual_predictability,
    section_contraction,
    section_period,
    section_tolerance,
    stroboscopic_section,
)
from hipstudy.analysis.classify.rules import (
    LABELS,
    Classification,
    ModelEvidence,
    SeriesEvidence,
    decide,
    decide_model,
    lyapunov_sign,
)
from hipstudy.analysis.classify.spectral import HarmonicFamily, harmonic_family, spectral_lines
from hipstudy.analysis.classify.zero_one import (
    mean_square_displacement,
    oversampling_guard,
    translation_variables,
    zero_one_test,
)

__all__ = [
    "LABELS",
    "Classification",
    "HarmonicFamily",
    "ModelEvidence",
    "SeriesEvidence",
    "classify_model",
    "classify_series",
    "decide",
    "decide_model",
    "find_series_period",
    "gather_model_evidence",
    "gather_series_evidence",
    "harmonic_family",
    "largest_lyapunov",
    "lyapunov_sign",
    "mean_square_displacement",
    "oversampling_guard",
    "period_residual",
    "recurrence_mismatch",
    "residual_predictability",
    "section_contraction",
    "section_period",
    "section_tolerance",
    "spectral_lines",
    "stroboscopic_section",
    "translation_variables",
    "zero_one_test",
]
