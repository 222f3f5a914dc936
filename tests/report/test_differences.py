"""The comparison's sentences: every result that moved is named, with its change, and
single cases read as prose (a fresh-user audit found squeak amplitude 254 → 0.0165 m/s²
and stick fraction 0.259 → 0.013 left out, and "matched on , side by side")."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from hipstudy.report.compare import differences, matched_count, matched_on


def _case(**results: float) -> pd.DataFrame:
    row = {"status": "ok", "response_class": "periodic", "dominant_frequency_hz": 2147.0,
           "squeak_amplitude_m_s2": 254.0, "max_penetration_um": 2.14,
           "peak_normal_force_n": 3009.0, "stick_fraction": 0.259, "contact_fraction": 1.0}
    return pd.DataFrame([{**row, **results}])


def _notes(base: pd.DataFrame, other: pd.DataFrame) -> list[str]:
    return differences(base, other, [], ("dry", "low"), ({}, {}))


def test_every_moved_result_is_named_with_its_change():
    summary, note = _notes(_case(), _case(dominant_frequency_hz=2355.0,
                                          squeak_amplitude_m_s2=0.0165, stick_fraction=0.013))
    assert summary.startswith("1 of 1 matched cases differ between dry and low")
    # 20 log10(0.0165 / 254) = -83.75 dB; 2355 / 2147 - 1 = +9.7 %; 0.013 - 0.259 = -0.246.
    assert math.isclose(20 * math.log10(0.0165 / 254), -83.75, abs_tol=0.01)
    assert note == ("The case: dominant squeak frequency 2147 Hz → 2355 Hz (+10%); squeak "
                    "amplitude 254 m/s² RMS → 0.0165 m/s² RMS (-83.7 dB); stick fraction "
                    "0.259 → 0.013 (-0.246).")


def test_changes_at_or_below_the_thresholds_are_not_called_out():
    # +5 % exactly (relative rule) and +0.05 exactly (fraction rule): not "more than".
    summary, = _notes(_case(), _case(peak_normal_force_n=3009.0 * 1.05 - 1e-9,
                                     stick_fraction=0.259 + 0.05 - 1e-12))
    assert summary.startswith("0 of 1 matched cases differ")


def test_a_fraction_from_zero_and_a_result_from_nothing_are_called_out():
    # Relative changes of a zero baseline do not exist: the fraction rule is absolute, and
    # an amplitude appearing from 0 is named without a percentage.
    _, note = _notes(_case(stick_fraction=0.0, squeak_amplitude_m_s2=0.0),
                     _case(stick_fraction=0.3, squeak_amplitude_m_s2=12.0))
    assert "stick fraction 0.000 → 0.300 (+0.300)" in note
    assert "squeak amplitude 0 m/s² RMS → 12 m/s² RMS;" in note
    _, note = _notes(_case(), _case(dominant_frequency_hz=np.nan))
    assert note == "The case: dominant squeak frequency 2147 Hz → none."  # no peak found


def test_how_cases_were_matched_reads_as_a_sentence():
    assert matched_on([]) == "each a single case, compared one to one"
    assert matched_on(["cup_radius_mm"]) == "matched on the shared swept parameter cup_radius_mm"
    assert matched_count(1, []) == "1 case matched one to one"
    assert matched_count(4, ["cup_radius_mm", "friction"]) == (
        "4 cases matched on cup_radius_mm, friction")


def test_labels_keep_their_column_names_and_signs_follow_the_change():
    # "Cup_radius_mm=25: ..." was capitalised from the column name; a negative baseline
    # (a case that never touched: max penetration is its smallest gap, negative) gave a
    # change of the wrong sign; a change from 0 too small to show was called out.
    base = pd.concat([_case(max_penetration_um=-0.1)], ignore_index=True).assign(
        cup_radius_mm=25.0)
    other = _case(max_penetration_um=-0.2, squeak_amplitude_m_s2=254.0).assign(
        cup_radius_mm=25.0)
    summary, note = differences(base, other, ["cup_radius_mm"], ("a", "b"), ({}, {}))
    assert note == "cup_radius_mm=25: max penetration -0.1 µm → -0.2 µm (-100%)."
    summary, = _notes(_case(dominant_frequency_hz=0.0), _case(dominant_frequency_hz=1e-12))
    assert summary.startswith("0 of 1")
