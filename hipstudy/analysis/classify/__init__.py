"""Response classification: periodic, quasi-periodic, chaotic, or unresolved, with evidence.

Evidence
--------
- **Periodicity** (tested first). With ``forcing_period`` and at least 16 forcing periods
  the series is sampled once per period (stroboscopic section); otherwise the series
  itself is used at integer lags. The normalised recurrence mismatch
  ``e(L) = rms(x[j+L] - x[j]) / (sqrt(2) std(x))`` is 0 for an exact period L and 1 for
  uncorrelated samples (``std`` is always that of the full series, so a constant section
  is not inflated by its own tiny spread). A period p is accepted when
  ``max(e(p), e(2p), e(3p)) < 0.03``: 0.03 is three times the mismatch that 1 % additive
  noise causes (0.01), and demanding it at three multiples rejects the near-recurrences
  of a quasi-periodic orbit, whose mismatch grows like k e(p) with the multiple k. Periods
  up to 32 section points / map iterates are searched (longer "periods" of a finite
  record are indistinguishable from quasi-periodicity). For a smooth (oversampled) series
  (``e(1) < 0.25``) lags start after the series has decorrelated (``e > 0.5``), go up to a
  quarter of the record, and the minimum between integer lags is refined by a parabola
  through ``e^2`` (exact for a smooth signal, whose ``e^2`` is quadratic near a return).
  Periodicity comes first because the 0-1 test misbehaves on constant or periodic
  stroboscopic series (its translation variables degenerate).
- **0-1 test for chaos** (Gottwald & Melbourne 2004, modified mean-square displacement of
  2009), see :func:`zero_one_test`, applied after the oversampling guard: while
  ``(max - min) / mean|dx| > 10`` every second sample is dropped, because oversampled
  chaos looks locally smooth and the test then calls it regular. ``K >= 0.8`` indicates
  chaos, ``K <= 0.2`` regular motion; in between the test is inconclusive. These are the
  usual margins around the ideal values 1 and 0: at N of a few thousand samples regular
  series give K below ~0.1 and chaotic ones above ~0.9. At least 1000 samples are needed
  after the guard.
- **Spectral lines** (Hann periodogram of the series): ``line_fraction``, the fraction of
  the (mean-removed) power within +-3 bins (the Hann main lobe plus leakage) of the 32
  strongest peaks. Quasi-periodic motion is a few incommensurate lines and their
  combinations, so regular-but-not-periodic motion must have ``line_fraction >= 0.9``
  to be called quasi-periodic. Conversely a chaotic verdict from the 0-1 test is refused
  when ``line_fraction >= 0.995``: a spectrum with 99.5 % of its power in 32 lines is
  not broadband, and a small amount of noise on a quasi-periodic series is known to raise
  K. Spectral entropy and line count are reported as evidence.
- **Largest Lyapunov exponent**, when given (e.g. from :func:`largest_lyapunov` on the
  model): ``lambda > threshold`` supports chaos, ``lambda <= threshold`` regular motion.
  The default threshold is ``0.02 / T_ref`` with ``T_ref`` the forcing period, or else
  the sampling interval after the oversampling guard: a finite-time estimate of a zero or
  negative exponent fluctuates by O(1 / record length), while chaos that matters
  separates twins by more than 2 % per reference time.

Decision rules (in order)
-------------------------
1. Non-finite or fewer than 256 samples: ``unresolved``.
2. Constant series: ``periodic`` (an equilibrium / fixed point).
3. Period found: ``periodic``, unless the Lyapunov exponent says chaos (``unresolved``).
4. Fewer than 1000 samples after the guard, or 0.2 < K < 0.8: ``unresolved``.
5. K >= 0.8: ``chaotic`` if the spectrum is not a pure line spectrum and the Lyapunov
   exponent (if given) is positive; otherwise ``unresolved``.
6. K <= 0.2: ``quasi-periodic`` if ``line_fraction >= 0.9`` and the Lyapunov exponent
   (if given) is not positive; otherwise ``unresolved``.

Limitations: the 0-1 test, like any data-only test, cannot tell measurement noise on an
equilibrium from chaos; a Lyapunov exponent from the model resolves that case. Without
``forcing_period`` a smooth quasi-periodic series whose second frequency carries only a few
per cent of the amplitude can recur within the 3 % tolerance after some cycles and is then
called periodic (forced van der Pol at w = sqrt 2 without its forcing period: a period of
12 forcing periods at mismatch 0.007); give the forcing period for forced systems, so that
the stroboscopic section decides.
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
