# The two entry points of the README. Everything they need beyond Rust, Python 3.11 and pip is
# installed here: the pinned Python packages go into .venv.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: run test fmus rust-test py-test clean

$(STAMP): requirements.txt
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements.txt
	touch $(STAMP)

# Build both FMUs (and the adapter's test FMU) into target/fmu.
fmus:
	cargo run --release -p build_fmu

# The main job: build the FMUs, fly the nominal RTLS mission closed-loop through fmpy.
run: $(STAMP) fmus
	$(PY) examples/run_mission.py examples/scenarios/rtls.json --out out/rtls

rust-test:
	cargo test --workspace --release

py-test: $(STAMP) fmus
	$(PY) -m pytest tests -q

# Every test: Rust unit and integration tests, then the Python suite against the packaged FMUs.
test: rust-test py-test

clean:
	rm -rf $(VENV) out target/fmu
