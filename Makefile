# Two commands for a new user (see README): `make run` and `make test`.
# Both create .venv with the project and its test extra on first use.
PYTHON ?= python3
VENV ?= .venv
BIN = $(VENV)/bin

.PHONY: run test test-slow test-system lint bench paper regimes cup-orientation clean

$(BIN)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $@

run: $(BIN)/.installed
	$(BIN)/hipstudy run

# The default suite in up to 4 processes (pytest-xdist; 2 on CI's 2 cores), whole files per
# process so module fixtures are built once. The slow and system tests stay serial: they
# kill workers and drivers at measured moments.
test: $(BIN)/.installed
	$(BIN)/python -m pytest -q -n auto --maxprocesses=4 --dist loadfile

test-slow: $(BIN)/.installed
	$(BIN)/python -m pytest -q -m slow

# System tests (≈ 4 min): cluster=slurm on a one-node SLURM the tests start (needs root and
# `apt-get install slurm-wlm munge`), the HTML report in headless Chromium (`chromium`).
# Each is skipped, with the reason, where its programs are missing.
test-system: $(BIN)/.installed
	$(BIN)/python -m pytest -q -m "slurm or browser" tests/cluster/test_slurm.py \
	    tests/report/test_browser.py

lint: $(BIN)/.installed
	$(BIN)/ruff check .

bench: $(BIN)/.installed
	$(BIN)/python benchmarks/kernel.py
	$(BIN)/python benchmarks/spatial_kernel.py
	$(BIN)/python benchmarks/analysis.py
	$(BIN)/python benchmarks/analysis_stages.py
	$(BIN)/python benchmarks/campaign.py
	$(BIN)/python benchmarks/report.py

# The paper's four experiments and the friction map, then their reports (reports/paper/).
# Per-case panels: all cases where they differ, two or three where the last cycles agree.
PAPER_STUDIES = implant_size initial_position friction clearance friction_map
paper: $(BIN)/.installed
	for study in $(PAPER_STUDIES); do $(BIN)/hipstudy run --study $$study || exit 1; done
	for study in implant_size friction clearance; do \
	    $(BIN)/hipstudy report results/$$study.zarr --out reports/paper/$$study || exit 1; done
	$(BIN)/hipstudy report results/initial_position.zarr --out reports/paper/initial_position \
	    --cases "initial in ['top', 'centre_low']"
	$(BIN)/hipstudy report results/friction_map.zarr --out reports/paper/friction_map \
	    --cases "(friction_level_dynamic in [0.001, 0.01] and clearance_mm == 0.05) or \
	             (friction_level_dynamic == 0.3 and clearance_mm == 0.02)"
	for study in initial_position friction clearance; do \
	    $(BIN)/hipstudy run --study $$study --no-progress solver.cycles=1 \
	        solver.record_cycles=null study.store=results/$${study}_one_cycle.zarr || exit 1; \
	    $(BIN)/hipstudy query results/$${study}_one_cycle.zarr --format csv \
	        --vars response_class,lyapunov_exponent,lyapunov_ci_halfwidth,k_01,classification_reason \
	        > reports/paper/one_cycle_$$study.csv || exit 1; done
	$(BIN)/python reports/paper/findings.py > reports/paper/findings_numbers.md

# Where, if anywhere, the model leaves periodicity (studies/regimes.yaml) and its report.
# Three of its 3 N cases reach solver.max_steps (recorded failed, exit 1): the report and
# the numbers still follow; any other exit stops here.
regimes: $(BIN)/.installed
	$(BIN)/hipstudy run --study regimes || test $$? -eq 1
	$(BIN)/hipstudy report results/regimes.zarr --out reports/regimes \
	    --cases "(friction_level_dynamic == 0.3 and clearance_mm == 0.02 and \
	             contact_restitution == 0.9) or (friction_level_dynamic == 0.1 and \
	             clearance_mm == 0.02 and swing_load_n == 3 and contact_restitution == 0.9)"
	$(BIN)/python reports/paper/findings.py regimes > reports/regimes/findings_numbers.md

# The spatial model over cup orientation x microseparation (studies/cup_orientation.yaml,
# 96 cases, ~14 min on 2 cores) and its report (reports/cup_orientation/). Per-case panels:
# the load line inside the cap, a steep cup, and both with 1 mm microseparation.
CUP_CYCLES = solver.cycles=3 solver.record_cycles=1 analysis.section_cycles=2 \
    analysis.lyapunov_rtol=1e-4
cup-orientation: $(BIN)/.installed
	$(BIN)/hipstudy run --study cup_orientation
	$(BIN)/hipstudy report results/cup_orientation.zarr --out reports/cup_orientation \
	    --cases "anteversion_deg == 20 and inclination_deg in [40, 65] and microseparation_mm in [0, 1]"
	$(BIN)/python reports/cup_orientation/edge_loading.py results/cup_orientation.zarr
	$(BIN)/hipstudy run --no-progress $(CUP_CYCLES) study.store=results/cup_orientation_planar.zarr
	$(BIN)/hipstudy run --no-progress model=spatial implant.inclination_deg=45 \
	    implant.anteversion_deg=20 gait.abduction_scale=0 gait.rotation_scale=0 $(CUP_CYCLES) \
	    study.store=results/cup_orientation_inplane.zarr
	$(BIN)/hipstudy run -m --no-progress model=spatial \
	    --zip case=implant.inclination_deg,implant.anteversion_deg,gait.microseparation_mm \
	    implant.inclination_deg=45,65,45,40,60 implant.anteversion_deg=20,0,20,20,30 \
	    gait.microseparation_mm=0,0,1,1,0 solver.cycles=10 solver.record_cycles=1 \
	    analysis.section_cycles=9 analysis.lyapunov_rtol=1e-4 \
	    study.store=results/cup_orientation_long.zarr
	$(BIN)/hipstudy run -m --no-progress model=spatial implant.cup_radius_mm=25 \
	    implant.clearance_mm=0.05 friction=dry initial=top $(CUP_CYCLES) solver.rtol=1e-7 \
	    --zip case=implant.inclination_deg,implant.anteversion_deg,gait.microseparation_mm \
	    implant.inclination_deg=65,65,40,45 implant.anteversion_deg=0,10,30,20 \
	    gait.microseparation_mm=0,1,1,1 study.store=results/cup_orientation_rtol.zarr
	$(BIN)/hipstudy run -m --no-progress model=spatial implant.inclination_deg=60 \
	    implant.anteversion_deg=30 gait.microseparation_mm=0 solver.cycles=10 \
	    solver.record_cycles=1 analysis.section_cycles=9 \
	    --zip case=analysis.lyapunov_rtol,solver.rtol analysis.lyapunov_rtol=1e-5,1e-4,1e-6 \
	    solver.rtol=1e-6,1e-7,1e-6 study.store=results/cup_orientation_chaos_check.zarr
	$(BIN)/hipstudy query results/cup_orientation_chaos_check.zarr --format csv --vars \
	    response_class,lyapunov_exponent,lyapunov_ci_halfwidth,floquet_multiplier,k_01,rim_contact_fraction,peak_rim_force \
	    > reports/cup_orientation/chaos_check.csv
	$(BIN)/python reports/cup_orientation/twin_check.py > reports/cup_orientation/twin_check.txt
	$(BIN)/python reports/cup_orientation/comparisons.py
	$(BIN)/python reports/cup_orientation/findings.py > reports/cup_orientation/findings_numbers.md

clean:
	rm -rf $(VENV) results
