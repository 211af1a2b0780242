# Two commands do all the set-up: `make draw` (the main job) and `make test`.
# Both create or reuse the project's own virtual environment in .venv.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: draw test bench venv clean

$(STAMP): pyproject.toml setup.py $(wildcard linegeo/_ext/*.c linegeo/_ext/*.h)
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test,viewer,vtk,plot]'
	touch $(STAMP)

venv: $(STAMP)

# (byte-compiled first, as an installed package is: an editable install
# is not, and with PYTHONDONTWRITEBYTECODE set every run compiles it again)
draw: $(STAMP)
	$(BIN)/python -m compileall -q linegeo
	$(BIN)/linegeo draw -o out/character.svg --png out/character.png --json out/character.json

test: $(STAMP)
	$(BIN)/python -m pytest -n 2 -q

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_features.py
	$(BIN)/python benchmarks/bench_views.py --mesh noisy
	$(BIN)/python benchmarks/bench_hull.py

clean:
	rm -rf $(VENV) build *.egg-info
