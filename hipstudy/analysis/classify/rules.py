"""Labels and the Classification record."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

LABELS = ("periodic", "quasi-periodic", "chaotic", "unresolved")


@dataclass(frozen=True)
class Classification:
    """Response class of a scalar series and the evidence behind it.

    Attributes
    ----------
    label : str
        ``"periodic"``, ``"quasi-periodic"``, ``"chaotic"`` or ``"unresolved"``.
    reason : str
        One sentence saying which rule decided.
    n_samples : int
        Length of the classified series.
    dt : float
        Sampling interval [time unit of the series; 1 for maps].
    k_01 : float
        0-1 test K (NaN if not computed).
    n_halvings : int
        Halvings of the sampling done by the oversampling guard before the 0-1 test.
    n_samples_01 : int
        Samples the 0-1 test used.
    line_fraction : float
        Fraction of the power in the 32 strongest spectral lines.
    spectral_entropy : float
        Normalised Shannon entropy of the periodogram (0: one line, 1: white noise).
    n_lines : int
        Spectral peaks above 1e-4 of the total power (-40 dB).
    period : float
        Period found [time unit] (NaN if none).
    period_points : int
        Period in section points (stroboscopic) or samples (0 if none found).
    recurrence_mismatch : float
        Largest of e(p), e(2p), e(3p) at the period found, or the smallest candidate's
        value when none passed (NaN if not computed).
    stroboscopic : bool
        Whether periodicity was tested on the stroboscopic section.
    n_strobe_points : int
        Points of the stroboscopic section (0 without ``forcing_period``).
    strobe_distinct_points : int
        Distinct points of the section at the period tolerance (period_points if
        periodic, else the number of section points).
    strobe_spread : float
        Standard deviation of the section over that of the series (0 for a fixed point).
    lyapunov_exponent : float
        As given [1/time unit] (NaN if not given).
    lyapunov_threshold : float
        Threshold it was compared with [1/time unit].
    """

    label: str
    reason: str
    n_samples: int
    dt: float
    k_01: float = float("nan")
    n_halvings: int = 0
    n_samples_01: int = 0
    line_fraction: float = float("nan")
    spectral_entropy: float = float("nan")
    n_lines: int = 0
    period: float = float("nan")
    period_points: int = 0
    recurrence_mismatch: float = float("nan")
    stroboscopic: bool = False
    n_strobe_points: int = 0
    strobe_distinct_points: int = 0
    strobe_spread: float = float("nan")
    lyapunov_exponent: float = float("nan")
    lyapunov_threshold: float = float("nan")
    k_per_c: np.ndarray = field(default_factory=lambda: np.empty(0), repr=False, compare=False)

    def as_dict(self) -> dict[str, object]:
        """Scalar evidence as a plain dict (without the per-c K values)."""
        out = asdict(self)
        out.pop("k_per_c")
        return out


# ---------------------------------------------------------------------------------------
# 0-1 test


