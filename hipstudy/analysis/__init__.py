"""Data-only response analysis: squeak spectra and sound, stick/slip, contact, portraits,
and the periodic / quasi-periodic / chaotic classifier."""

from hipstudy.analysis.classify import (
    Classification,
    classify_model,
    classify_series,
    largest_lyapunov,
    oversampling_guard,
    section_tolerance,
    zero_one_test,
)
from hipstudy.analysis.contact import contact_statistics
from hipstudy.analysis.portraits import (
    ClearanceTrajectory,
    phase_portraits,
    trajectory_in_clearance,
)
from hipstudy.analysis.sound import write_squeak_wav
from hipstudy.analysis.spectrum import (
    SqueakSpectrum,
    resample_uniform,
    squeak_spectrogram,
    squeak_spectrum,
)
from hipstudy.analysis.stickslip import stick_intervals, stick_mask, stick_slip_fractions

__all__ = [
    "Classification",
    "ClearanceTrajectory",
    "SqueakSpectrum",
    "classify_model",
    "classify_series",
    "contact_statistics",
    "largest_lyapunov",
    "oversampling_guard",
    "phase_portraits",
    "resample_uniform",
    "section_tolerance",
    "squeak_spectrogram",
    "squeak_spectrum",
    "stick_intervals",
    "stick_mask",
    "stick_slip_fractions",
    "trajectory_in_clearance",
    "write_squeak_wav",
    "zero_one_test",
]
