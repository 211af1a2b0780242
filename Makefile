# Two commands do all the set-up: `make draw` (the main job) and `make test`.
# Both create or reuse the project's own virtual environment in .venv.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: draw test bench venv clean lock test-latest sanitize

LOCK   := requirements/lock.txt
EXTRAS := test,viewer,vtk,plot,dask

# Every package, direct and transitive, comes at the version in the lock
# (made by `make lock`); the build's own tools too, so the extensions are built
# with the locked setuptools and libigl's Embree headers, not whatever is newest.
$(STAMP): pyproject.toml setup.py $(LOCK) $(wildcard linegeo/_ext/*.c linegeo/_ext/*.h)
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet -c $(LOCK) pip
	$(BIN)/python -m pip install --quiet -c $(LOCK) setuptools wheel libigl
	$(BIN)/python -m pip install --quiet --no-build-isolation -c $(LOCK) -e '.[$(EXTRAS)]'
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

# The lock: every version, direct and transitive, for Python 3.10-3.13 on
# Linux (one file, with markers where versions differ by Python), resolved
# afresh from pyproject.toml's open bounds by uv (pinned here, in a tool
# environment of its own).  Review the diff, run `make test`, commit.
UV_VERSION := 0.13.15
LOCKTOOL   := build/lock-tool
lock:
	test -x $(LOCKTOOL)/bin/python || $(PYTHON) -m venv $(LOCKTOOL)
	$(LOCKTOOL)/bin/python -m pip install --quiet uv==$(UV_VERSION)
	$(LOCKTOOL)/bin/python requirements/make_lock.py --uv $(LOCKTOOL)/bin/uv --extras $(EXTRAS),fuzz -o $(LOCK)

# The early warning, by hand (not CI): a throwaway copy of the tree with the
# newest release of everything, the suite run there, and a report of what
# broke and which packages moved past the lock.
LATEST := build/latest
test-latest:
	rm -rf $(LATEST) && mkdir -p $(LATEST)
	git ls-files -co --exclude-standard -z | tar -cf - --null -T - | tar -xf - -C $(LATEST)
	$(PYTHON) -m venv $(LATEST)/.venv
	$(LATEST)/.venv/bin/python -m pip install --quiet --upgrade pip setuptools wheel libigl
	cd $(LATEST) && .venv/bin/python -m pip install --quiet --upgrade --upgrade-strategy eager \
	    --no-build-isolation -e '.[$(EXTRAS)]'
	cd $(LATEST) && .venv/bin/python requirements/latest_report.py --lock $(LOCK)

# The C extensions under AddressSanitizer and UBSan (every report fatal), in
# a copy of the tree so the normal build stays as it is: the whole suite,
# then the kernels called directly with KERNEL_EXAMPLES hypothesis-made
# argument sets per test (tests/test_kernel_inputs.py), then the long fuzz
# pass (FUZZ_CASES mutated files, every 25th also through `linegeo draw`).  The interpreter is not instrumented, so the ASan runtime
# is preloaded, with libstdc++ (ASan's C++ exception hook must find it at
# start, or the first C++ exception thrown, in VTK or matplotlib, aborts);
# Python's own allocations are not leaks of ours.
# Then, where clang is installed (Debian: clang libclang-rt-14-dev), the OBJ
# reader under libFuzzer's coverage guidance (atheris) for FUZZ_RUNS inputs:
# built by clang with coverage, and run with one runtime of ASan and
# libFuzzer together (atheris' own libFuzzer cannot see the extension's
# coverage past a preloaded ASan), made here from clang's archives.
SAN        := build/sanitize
SANF       := build/sanitize-fuzzer
FUZZ_CASES ?= 10000
FUZZ_SEED  ?= 1
FUZZ_RUNS  ?= 2000000
KERNEL_EXAMPLES ?= 500
SAN_OPTS    = ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:allocator_may_return_null=1:max_allocation_size_mb=4096 \
              UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 PYTHONPATH=.
SAN_ENV     = LD_PRELOAD="$$(gcc -print-file-name=libasan.so) $$(gcc -print-file-name=libstdc++.so.6)" $(SAN_OPTS)
CLANG_RT    = $$(clang -print-resource-dir)/lib/linux
sanitize: $(STAMP)
	rm -rf $(SAN) && mkdir -p $(SAN)
	git ls-files -co --exclude-standard -z | tar -cf - --null -T - | tar -xf - -C $(SAN)
	cd $(SAN) && LINEGEO_SANITIZE=1 $(abspath $(BIN))/python setup.py -q build_ext --inplace
	cd $(SAN) && $(SAN_ENV) $(abspath $(BIN))/python -c "import linegeo._core, linegeo._rays, linegeo; \
	    assert linegeo.__file__.startswith('$(abspath $(SAN))'), linegeo.__file__"
	cd $(SAN) && $(SAN_ENV) $(abspath $(BIN))/python -m pytest -n 2 -q -p no:cacheprovider
	cd $(SAN) && $(SAN_ENV) LINEGEO_HYPOTHESIS_EXAMPLES=$(KERNEL_EXAMPLES) $(abspath $(BIN))/python -m pytest -q -s \
	    -p no:cacheprovider tests/test_kernel_inputs.py
	cd $(SAN) && $(SAN_ENV) $(abspath $(BIN))/python tests/fuzz/run.py --cases $(FUZZ_CASES) \
	    --seed $(FUZZ_SEED) --out fuzz
	@if ! command -v clang >/dev/null || [ ! -f "$(CLANG_RT)/libclang_rt.fuzzer_no_main-x86_64.a" ]; then \
	    echo "sanitize: the coverage-guided OBJ pass needs clang and its runtimes" \
	         "(Debian: apt-get install clang libclang-rt-14-dev): skipped"; exit 0; fi; \
	set -e; rm -rf $(SANF) && mkdir -p $(SANF); \
	git ls-files -co --exclude-standard -z | tar -cf - --null -T - | tar -xf - -C $(SANF); \
	$(BIN)/python -m pip install --quiet -c $(LOCK) atheris; \
	: "(atheris joins .venv for this pass only: nothing of the suite imports it)"; \
	cd $(SANF); cp $(CLANG_RT)/libclang_rt.asan-x86_64.a asan.a; ar d asan.a asan_preinit.cpp.o; \
	clang -shared -o asan_with_fuzzer.so -Wl,--whole-archive asan.a $(CLANG_RT)/libclang_rt.asan_cxx-x86_64.a \
	    $(CLANG_RT)/libclang_rt.fuzzer_no_main-x86_64.a -Wl,--no-whole-archive -lpthread -ldl -lstdc++ -lm -lrt; \
	CC=clang LDSHARED="clang -shared" LINEGEO_OPENMP=0 LINEGEO_SANITIZE=fuzzer \
	    $(abspath $(BIN))/python setup.py -q build_ext --inplace; \
	LD_PRELOAD=$$PWD/asan_with_fuzzer.so $(SAN_OPTS) $(abspath $(BIN))/python tests/fuzz/obj_reader.py \
	    -runs=$(FUZZ_RUNS) -max_len=65536 -print_final_stats=1 corpus

clean:
	rm -rf $(VENV) build *.egg-info
