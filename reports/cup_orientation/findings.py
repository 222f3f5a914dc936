"""Print the numbers behind reports/cup_orientation/README.md from the committed CSVs.

Usage (from the repository root, after ``make cup-orientation`` or with the committed
report)::

    python reports/cup_orientation/findings.py > reports/cup_orientation/findings_numbers.md

Every figure quoted in the findings is a cell of one of these tables. The study's
results (summary.csv) are those of the whole run, three gait cycles including the start-up
transient; edge_loading.csv has the recorded last cycle alone (``last_cycle_*``).
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

HERE = Path(__file__).resolve().parent
GRID = ("inclination_deg", "anteversion_deg")
MAPS = (
    ("rim_contact_fraction", "Rim-contact fraction of the whole run (3 gait cycles) [-]",
     "{:.3f}"),
    ("rim_contact_duration_ms", "Longest rim-contact episode, whole run [ms]", "{:.3g}"),
    ("peak_rim_force_n", "Peak normal force on the rim, whole run [N]", "{:.0f}"),
    ("max_contact_polar_angle_deg", "Largest contact polar angle from the cup pole [deg]",
     "{:.1f}"),
    ("dominant_frequency_hz", "Dominant squeak frequency [Hz]", "{:.0f}"),
    ("squeak_amplitude_m_s2", "Squeak amplitude (RMS acceleration of the dominant peak) "
     "[m/s^2]", "{:.3g}"),
    ("max_penetration_um", "Max penetration [um]", "{:.3g}"),
    ("stick_fraction", "Stick fraction of the contact time [-]", "{:.3f}"),
)
EXTRA = (
    ("edge_loading.csv", "Edge loading: contact at the cap's edge or on the rim "
     "(polar angle >= theta_c - blend band), from the recorded cycle"),
    ("planar_comparison.csv", "Planar model vs spatial model, same implant, 3 cycles, "
     "microseparation 0"),
    ("long_runs.csv", "Ten gait cycles of representative cases (classification)"),
    ("rtol_check.csv", "Artefact check: grid cases rerun at solver.rtol = 1e-7 (grid: 1e-6)"),
    ("chaos_check.csv", "Artefact check of 60/30/0's positive exponent: ten cycles at other "
     "tangent and solver tolerances (twin_check.txt: by a twin trajectory)"),
)


def markdown(frame: pd.DataFrame, fmt: str = "{:.4g}") -> str:
    """A frame as a Markdown table (index as the first column)."""
    frame = frame.reset_index()
    head = "| " + " | ".join(map(str, frame.columns)) + " |"
    rule = "|" + "---|" * len(frame.columns)
    rows = ["| " + " | ".join(fmt.format(v) if isinstance(v, float) else str(v)
                              for v in row) + " |" for row in frame.itertuples(index=False)]
    return "\n".join([head, rule, *rows])


def main() -> None:
    table = pd.read_csv(HERE / "summary.csv")
    ok = table[table["status"] == "ok"]
    print("# Cup orientation: the numbers behind the findings\n")
    print(f"{len(ok)} of {len(table)} cases ok; rows: anteversion [deg], columns: "
          "inclination [deg].\n")
    for column, title, fmt in MAPS:
        print(f"## {title}\n")
        for separation, rows in ok.groupby("microseparation_mm"):
            pivot = rows.pivot(index=GRID[1], columns=GRID[0], values=column)
            print(f"microseparation {separation:g} mm:\n")
            print(markdown(pivot, fmt) + "\n")
    print("## Response classes (3 cycles)\n")
    counts = ok.groupby(["microseparation_mm", "response_class"]).size().unstack(fill_value=0)
    counts.index = [f"{v:g}" for v in counts.index]  # 0.5 must not print as "0"
    counts.index.name = "microseparation_mm"
    print(markdown(counts, "{:.0f}") + "\n")
    for name, title in EXTRA:
        path = HERE / name
        if path.is_file():
            print(f"## {title} ({name})\n")
            frame = pd.read_csv(path)
            print(markdown(frame.set_index(frame.columns[0])) + "\n")


if __name__ == "__main__":
    main()
