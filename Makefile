# brakelib: library + Jupyter Book.  On a fresh clone:
#   make book    venv, run every notebook into _build/executed (papermill), build _build/html
#   make test    unit tests, notebooks under nbval, book build, headless-browser check
#   make run NB=fundamental ARGS="-p mu_s 0.9"   one notebook -> its own _build/runs/<name>-<time>/
#   make report PARAMS=my.toml                   your brake -> _build/reports/<name>/index.html
#   make bench [ARGS=--quick]   benchmarks beside their peers -> benchmarks/RESULTS.md
#   make clean   remove _build (make distclean also removes .venv)
#   make refresh-notebooks [NB="a b"]   (maintainers) re-execute the committed notebooks in place

SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
.DEFAULT_GOAL := help

PYTHON3 ?= python3
VENV    := .venv
BIN     := $(CURDIR)/$(VENV)/bin
PY      := $(BIN)/python
STAMP   := $(VENV)/.installed
BUILD   := $(CURDIR)/_build
CACHE   := $(BUILD)/cache
CHROMIUM  := /usr/bin/chromium

# Every cache and config dir lives in the build tree, never in $HOME.
export PATH                := $(BIN):$(PATH)
# numba does not invalidate a cached kernel when a module it calls changes, so the
# cache is keyed on a hash of the library sources: an edit starts a fresh cache.
SRC_HASH := $(shell cat brakelib/*.py brakelib/*/*.py 2>/dev/null | sha1sum | cut -c1-12)
export NUMBA_CACHE_DIR     := $(CACHE)/numba/$(SRC_HASH)
export MPLCONFIGDIR        := $(CACHE)/mpl
export JUPYTER_CONFIG_DIR  := $(CACHE)/jupyter/config
export JUPYTER_DATA_DIR    := $(CACHE)/jupyter/data
export JUPYTER_RUNTIME_DIR := $(CACHE)/jupyter/runtime
export JUPYTER_PLATFORM_DIRS := 1
export IPYTHONDIR          := $(CACHE)/ipython
export MPLBACKEND          := Agg
export PYDEVD_DISABLE_FILE_VALIDATION := 1
export PYTHONDONTWRITEBYTECODE := 1
# the book's API page imports brakelib from this tree
export PYTHONPATH          := $(CURDIR)
# The same floating-point results on every x86-64 CPU with AVX2, Intel with AVX-512 and
# AMD alike: numpy's AVX-512 loops (tanh, exp, sin, ...) and OpenBLAS's per-CPU kernels
# round differently from the AVX2 ones, and a chaotic trajectory amplifies a last-bit
# difference into a different printed spectrum (nbval compares the notebooks' outputs:
# the fundamental chapter's chaotic amplitude at mu_s = 0.85 read 0.6090 m/s on an
# Intel Xeon and 0.6187 m/s on an AMD EPYC with the same code).
ifeq ($(shell grep -qw avx2 /proc/cpuinfo 2>/dev/null && uname -m),x86_64)
export NPY_DISABLE_CPU_FEATURES := X86_V4 AVX512_ICL AVX512_SPR
export OPENBLAS_CORETYPE        := Haswell
endif
# Results that more than one chapter computes with the same inputs are computed once per
# run of the chapters (brakelib.book.cache): each run (book, nbval, refresh) gets its own
# directory, emptied when it starts, so nothing is reused from an earlier run.
RESULTS   := $(CACHE)/results
# Executed notebooks and the staged book sources live in the build tree, so that
# `make book` leaves `git status` clean.
EXECUTED  := $(BUILD)/executed/book
STAGE     := $(BUILD)/src

# IPython refuses IPYTHONDIR if its parent is missing: create the cache dirs now.
_ := $(shell mkdir -p $(NUMBA_CACHE_DIR) $(MPLCONFIGDIR) $(IPYTHONDIR) $(JUPYTER_CONFIG_DIR) \
        $(JUPYTER_DATA_DIR) $(JUPYTER_RUNTIME_DIR))

# Kernels that run notebooks must keep the inline backend (Agg would drop every
# figure from the stored outputs); everything else plots headless with Agg.
INLINE := module://matplotlib_inline.backend_inline
notebooks refresh-notebooks run test-notebooks: export MPLBACKEND := $(INLINE)

JB_FLAGS ?= -W -n --keep-going
# notebooks executed at once by `make book` and by nbval in `make test` (pytest-xdist,
# one notebook per worker: --dist loadscope keeps a notebook's cells in order on one
# kernel), the longest first (tools/booktoc.py --heaviest-first); each chapter's serial
# cells leave a core idle
JOBS ?= 2

.PHONY: help .venv venv browser auto07p warm-kernels notebooks refresh-notebooks html book run report bench test test-unit \
        test-notebooks test-browser kernels clean distclean

help:
	@sed -n '1,9p' Makefile | sed 's/^# \{0,1\}//'

# ---------------------------------------------------------------- environment
.venv venv: $(STAMP)

$(STAMP): requirements.txt pyproject.toml
	@t0=$$(date +%s); \
	if [ ! -x $(PY) ]; then echo "venv: creating $(VENV)"; $(PYTHON3) -m venv $(VENV); fi; \
	$(PY) -m pip install --quiet --upgrade pip; \
	$(PY) -m pip install --quiet -r requirements.txt; \
	$(PY) -m pip install --quiet -e . ; \
	$(PY) -m ipykernel install --prefix $(VENV) --name python3 \
	    --display-name "Python 3 (brakelib .venv)" >/dev/null; \
	touch $@; \
	echo "venv: ready in $$(( $$(date +%s) - t0 )) s"

# Which kernels papermill/nbval will see (should be python3 -> .venv/bin/python).
kernels: $(STAMP)
	jupyter kernelspec list
	@grep -h '"$(BIN)/python' $(VENV)/share/jupyter/kernels/python3/kernel.json

# Debian's Chromium for the browser test (never `playwright install`).  A
# failed install is not fatal: tests/test_browser.py then skips with a reason.
browser:
	@if [ -x $(CHROMIUM) ]; then \
	  echo "browser: $$($(CHROMIUM) --version 2>/dev/null | head -1)"; \
	elif [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	  mkdir -p $(CACHE); echo "browser: installing Debian chromium (log: _build/cache/apt-chromium.log)"; \
	  if DEBIAN_FRONTEND=noninteractive apt-get update >$(CACHE)/apt-chromium.log 2>&1 && \
	     DEBIAN_FRONTEND=noninteractive apt-get install -y chromium >>$(CACHE)/apt-chromium.log 2>&1; \
	  then echo "browser: installed $$($(CHROMIUM) --version 2>/dev/null | head -1)"; \
	  else tail -5 $(CACHE)/apt-chromium.log; \
	       echo "browser: WARNING: could not install chromium; the browser test will be skipped"; fi; \
	else echo "browser: WARNING: no $(CHROMIUM) and no root apt-get; the browser test will be skipped"; fi

# Debian's AUTO-07p (and gfortran) for the continuation cross-check, the same way:
# tests/test_continuation.py skips with the reason where it is missing.
AUTO07P := /usr/lib/auto-07p
auto07p:
	@if [ -d $(AUTO07P) ] && command -v gfortran >/dev/null; then echo "auto07p: present"; \
	elif [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	  mkdir -p $(CACHE); echo "auto07p: installing Debian auto-07p (log: _build/cache/apt-auto07p.log)"; \
	  if DEBIAN_FRONTEND=noninteractive apt-get install -y auto-07p gfortran >$(CACHE)/apt-auto07p.log 2>&1 || \
	     { DEBIAN_FRONTEND=noninteractive apt-get update >>$(CACHE)/apt-auto07p.log 2>&1 && \
	       DEBIAN_FRONTEND=noninteractive apt-get install -y auto-07p gfortran >>$(CACHE)/apt-auto07p.log 2>&1; }; \
	  then echo "auto07p: installed"; \
	  else tail -3 $(CACHE)/apt-auto07p.log; echo "auto07p: WARNING: not installed; its cross-check will be skipped"; fi; \
	else echo "auto07p: WARNING: no AUTO-07p and no root apt-get; its cross-check will be skipped"; fi

# ---------------------------------------------------------------- book
# Run the notebooks (toc order) into the build tree; figures and their data go to
# _build/executed/book/figures/.  The committed notebooks are not touched.
notebooks: $(STAMP) warm-kernels
	@rm -rf $(RESULTS)/book
	BRAKELIB_RESULT_CACHE=$(RESULTS)/book $(PY) tools/run_notebooks.py --output-dir $(EXECUTED) --jobs $(JOBS)

# numba's cache filled once, $(JOBS) kernels at a time, before the chapters and the unit
# tests start: otherwise each process that needs a kernel first compiles it itself, two
# chapters and their map workers (or the two test workers) the same kernel at once
# (tools/warm_kernels.py). Measured on 2 cores from an empty cache: the unit tests took
# 769 s alone, 78 + 516 s after it.
warm-kernels: $(STAMP)
	@$(PY) tools/warm_kernels.py --jobs $(JOBS)

# Maintainers: re-execute the committed notebooks in place (their outputs are what
# nbval compares against), then review and commit them; NB="real_brake suppression"
# re-executes only those.
refresh-notebooks: $(STAMP) warm-kernels
	@rm -rf $(RESULTS)/refresh
	BRAKELIB_RESULT_CACHE=$(RESULTS)/refresh $(PY) tools/run_notebooks.py --in-place --jobs $(JOBS) $(foreach n,$(NB),--only $(n))
	@echo "refresh-notebooks: review 'git diff book/' and commit the notebooks"

# Build HTML from stored notebook outputs (execution is off in _config.yml): the
# sources are staged in _build/src (with EXECUTED=dir, freshly executed notebooks
# replace the committed ones), so nothing is written into the clone.  Chapters listed
# in _toc.yml that have no file yet are left out with a warning.
html: $(STAMP)
	@t0=$$(date +%s); \
	$(PY) tools/stage_book.py $(STAGE) $(if $(EXECUTED_BOOK),--executed $(EXECUTED_BOOK)); \
	jupyter-book build $(STAGE) --path-output $(CURDIR) --all $(JB_FLAGS); \
	$(PY) tools/check_offline_math.py _build/html; \
	$(PY) tools/copy_figure_data.py _build/html $(EXECUTED_BOOK); \
	echo "html: built in $$(( $$(date +%s) - t0 )) s -> _build/html/index.html"

book: $(STAMP) notebooks
	@$(MAKE) --no-print-directory html EXECUTED_BOOK=$(EXECUTED)

# make run NB=fundamental ARGS="-p mu_s 0.9": a fresh _build/runs/<NB>-<time>/ each time
run: $(STAMP)
	@test -n "$(NB)" || { echo 'usage: make run NB=<notebook name> [ARGS="-p name value ..."]'; exit 2; }
	$(PY) tools/run_notebooks.py --only $(NB) --run $(ARGS)

# make report PARAMS=my.toml [ARGS="--quick"]: criteria, spectrum, section, bifurcation,
# onset and suppression for your brake -> _build/reports/<file name>/index.html
report: $(STAMP)
	@test -n "$(PARAMS)" || { echo 'usage: make report PARAMS=my.toml [ARGS="--quick ..."]'; exit 2; }
	$(BIN)/brakelib report --params $(PARAMS) $(ARGS)

# ---------------------------------------------------------------- benchmarks
# The peers (LSODA, CVODE, pynamicalsys) go into the venv only here: the tests never need them.
BENCH_STAMP := $(VENV)/.bench-installed
$(BENCH_STAMP): $(STAMP) benchmarks/requirements.txt
	$(PY) -m pip install --quiet -r benchmarks/requirements.txt
	touch $@

bench: $(BENCH_STAMP)
	$(PY) benchmarks/bench.py $(ARGS)

# ---------------------------------------------------------------- tests
# Each step runs even if an earlier one failed; the exit code is non-zero if any
# failed.  pytest's exit code 5 (nothing collected) counts as success.
# The book build and the browser test (from the committed notebooks, independent of the
# other steps) run beside the unit tests, their output held in _build/test-browser.log and
# shown when they end: the browser step keeps about half a core busy (measured: 57 CPU-s in
# 121 s), so beside the unit tests it costs their time a fraction of its own.
test: $(STAMP) browser auto07p
	@t0=$$(date +%s); failed=""; mkdir -p $(BUILD); \
	$(MAKE) --no-print-directory warm-kernels || echo "warm-kernels: failed: each test compiles its kernels itself"; \
	( if $(MAKE) --no-print-directory html; then $(MAKE) --no-print-directory test-browser || exit 1; else exit 2; fi ) \
	  > $(BUILD)/test-browser.log 2>&1 & pid=$$!; \
	$(MAKE) --no-print-directory test-unit      || failed="$$failed unit"; \
	wait $$pid && rc=0 || rc=$$?; \
	echo "=== book build and browser test (ran beside the unit tests):"; cat $(BUILD)/test-browser.log; \
	if [ $$rc -eq 2 ]; then failed="$$failed book-build(browser-test-not-run)"; \
	elif [ $$rc -ne 0 ]; then failed="$$failed browser"; fi; \
	$(MAKE) --no-print-directory test-notebooks || failed="$$failed notebooks"; \
	echo "make test: finished in $$(( $$(date +%s) - t0 )) s"; \
	if [ -n "$$failed" ]; then echo "make test: FAILED steps:$$failed"; exit 1; fi; \
	echo "make test: all steps succeeded"

# unit tests on $(JOBS) workers, one test file per worker at a time (--dist loadfile: a
# file's tests share the kernels its first test compiled), and the Examples sections of
# every docstring under brakelib/ (--doctest-modules: the API page's examples run)
test-unit: $(STAMP)
	@echo "=== unit tests and docstring examples: pytest tests brakelib --doctest-modules -m 'not browser' -n $(JOBS) --dist loadfile"
	@rc=0; $(PY) -m pytest tests brakelib --doctest-modules -m "not browser" -n $(JOBS) --dist loadfile || rc=$$?; \
	if [ $$rc -eq 5 ]; then echo "test-unit: no unit tests collected"; rc=0; fi; exit $$rc

test-notebooks: $(STAMP)
	@nbs=$$($(PY) tools/booktoc.py --heaviest-first); \
	if [ -z "$$nbs" ]; then echo "=== notebooks: none in book/, nbval step skipped"; exit 0; fi; \
	echo "=== notebooks: pytest --nbval-lax --nbval-current-env -n $(JOBS) --dist loadscope" $$nbs; \
	rm -rf $(RESULTS)/nbval; \
	rc=0; BRAKELIB_FIG_DIR=$(BUILD)/nbval/figures BRAKELIB_RESULT_CACHE=$(RESULTS)/nbval $(PY) -m pytest --nbval-lax --nbval-current-env \
	  -n $(JOBS) --dist loadscope $$nbs || rc=$$?; \
	if [ $$rc -eq 5 ]; then echo "test-notebooks: nothing collected"; rc=0; fi; exit $$rc

# the built book's pages, then the `brakelib explore` page (a server of its own); in one
# process: shared among two pytest-xdist workers, each with its own Chromium, they took
# 294 s instead of 135 s on 2 cores, and a page load timed out
test-browser: $(STAMP)
	@echo "=== browser: pytest tests/test_browser.py tests/test_explore_browser.py"
	@rc=0; $(PY) -m pytest tests/test_browser.py tests/test_explore_browser.py -m browser -rs || rc=$$?; \
	if [ $$rc -eq 5 ]; then echo "test-browser: nothing collected"; rc=0; fi; exit $$rc

# ---------------------------------------------------------------- cleaning
clean:
	rm -rf _build
	find . -path ./$(VENV) -prune -o -name __pycache__ -type d -print0 | xargs -0 rm -rf
	rm -rf *.egg-info

distclean: clean
	rm -rf $(VENV)
