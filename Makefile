# hemospice: `make simulate` (the main job) and `make test` set up what they need.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-stamp
SIMS   := $(VENV)/.simulators-stamp

.PHONY: all physiology simulate test test-fast check-install browser screenshot elements netlists benchmark cohorts golden validation verification compare gallery setup clean help
SCENARIO ?= scenarios/carotid_stenosis_70.toml
MODEL ?= paper
all: simulate

help:
	@echo "make simulate   generate the default model, simulate it to steady state, write results/"
	@echo "                (MODEL=physiological: the physiological model; docs/physiology.md)"
	@echo "make test       run every test (examples included)"
	@echo "make test-fast  the tests that run no simulator and take no seconds (pure Python)"
	@echo "make check-install  pip install . into a new venv outside the repo; hemospice simulate there"
	@echo "make elements   write results/elements.csv (element table of the default model)"
	@echo "make netlists   find each named model's periodic state (data/periodic_state/), regenerate netlists/ from it"
	@echo "make benchmark  time to steady state and accuracy (writes docs/benchmark.md)"
	@echo "make cohorts    a 1000-subject cohort on the local and Dask engines (writes docs/cohorts.md)"
	@echo "make golden     regenerate the golden waveforms of the regression test, print what changed"
	@echo "make validation regenerate docs/validation.md and its figures"
	@echo "make physiology regenerate docs/physiology.md: the physiological model against physiology"
	@echo "make verification regenerate docs/verification.md and its figures"
	@echo "make compare SCENARIO=scenarios/x.toml   base against scenario (results/compare/x/)"
	@echo "make gallery    every scenario on both models, directions checked, beside published figures (docs/gallery.md)"
	@echo "make screenshot the interactive page's browser test, writing docs/serve.png and docs/serve-timing.md"

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --disable-pip-version-check -e '.[test]'
	@touch $@

$(SIMS): scripts/install-simulators.sh | $(STAMP)
	bash scripts/install-simulators.sh
	@touch $@

# Chromium and chromedriver for the interactive page's browser test (a warning where they cannot be installed)
browser:
	@bash scripts/install-browser.sh

setup: $(STAMP) $(SIMS) browser

elements: $(STAMP)
	$(PY) -m generator elements

netlists: setup
	$(PY) -m generator netlists

# generate -> simulate to periodic steady state -> summarise -> plot
simulate: setup
	$(PY) -m generator elements --model $(MODEL)
	$(PY) -m generator generate --convention paper
	$(PY) -m generator generate --convention consistent
	$(PY) -m generator generate --model physiological
	$(PY) -m generator simulate --model $(MODEL)

validation: setup
	$(PY) -m generator validate

physiology: setup
	$(PY) -m generator physiology

compare: setup
	$(PY) -m generator compare $(SCENARIO)

gallery: setup
	$(PY) -m generator gallery --check

verification: setup
	$(PY) -m generator verify

golden: setup
	$(PY) scripts/golden.py

cohorts: setup
	$(PY) scripts/cohorts_report.py docs/cohorts.md

benchmark: setup
	$(PY) scripts/benchmark.py --output docs/benchmark.md

test: setup
	$(PY) -m pytest -q

# the browser test, writing docs/serve.png and docs/serve-timing.md (a plain make test writes them into a tmp folder)
screenshot: setup
	HEMOSPICE_WRITE_DOCS=1 $(PY) -m pytest -q tests/app/test_browser.py

test-fast: $(STAMP)
	$(PY) -m pytest -q -m "not simulator and not slow"

check-install: setup
	bash scripts/check-install.sh

clean:
	rm -rf $(VENV) results example-results build .pytest_cache .hypothesis
