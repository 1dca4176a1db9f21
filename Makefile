# Two commands set everything up on a fresh machine: `make demo` and `make test`.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: figures venv test test-fast mutation lint demo reproduce ablations investigation baselines model-free bench clean

# The venv is rebuilt when missing or when pyproject.toml, setup.py or a file Cython compiles
# (soccer_control.py with its .pxd, _chipmunk_calls.pyx: built into the source tree by the
# editable install) changed.
$(STAMP): pyproject.toml setup.py repro/worlds/soccer_control.py $(wildcard repro/worlds/*.pxd repro/worlds/*.pyx)
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test,dask,gym,play]'
	touch $(STAMP)

venv: $(STAMP)

test: $(STAMP)
	$(BIN)/python -m pytest -q

# The learning core, the protocol schema, the analysis and the trial loop on the grid world, in
# well under a minute: everything but the tests marked slow (CLI subprocesses, process pools,
# Dask, pygame, whole studies, the golden trials of the real worlds).
test-fast: $(STAMP)
	$(BIN)/python -m pytest -q -m "not slow"

# Mutation testing of the learning core and the trial pipeline ([tool.mutmut] in pyproject.toml)
# against the fast tests, then the score per module (tests/mutation/README.md). mutmut works in
# the git-ignored mutants/ and keeps its verdicts there, so a rerun checks only what changed.
# Not part of make test: about an hour on 2 cores.
mutation: $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[mutation]'
	$(BIN)/mutmut run --max-children 2
	$(BIN)/python tests/mutation/score.py

# The quick protocols end to end, really computed, into the git-ignored $(DEMO_DIR)/ (the
# clone's tracked files stay as they were); then each table is compared byte for byte with the
# committed results/<name>/. DEMO_ARGS passes options to `repro run` (the tests use it to run
# a reduced study); REPRO which command runs it.
DEMO_DIR  ?= runs
DEMO_ARGS ?=
REPRO     ?= $(BIN)/repro
DEMO_PROTOCOLS := soccer-quick tabletop-quick
DEMO_TABLES    := metrics.csv summary.csv traces.csv
demo: $(STAMP)
	@set -e; for name in $(DEMO_PROTOCOLS); do \
	  $(REPRO) run protocols/$$name.yaml --out $(DEMO_DIR)/$$name $(DEMO_ARGS); \
	done
	@echo
	@for name in $(DEMO_PROTOCOLS); do \
	  same=yes; for f in $(DEMO_TABLES); do \
	    cmp -s $(DEMO_DIR)/$$name/$$f results/$$name/$$f || same=no; \
	  done; \
	  if [ $$same = yes ]; then \
	    echo "$$name: results in $(DEMO_DIR)/$$name/ (summary.md, figures/); $(DEMO_TABLES) match results/$$name/ byte for byte"; \
	  else \
	    echo "$$name: results in $(DEMO_DIR)/$$name/ (summary.md, figures/); $(DEMO_TABLES) differ from results/$$name/"; \
	  fi; \
	done

# The paper-scale study (10 seeds x 2 conditions x 300 episodes, every placement), both worlds,
# into the committed results/ folders (`repro run` alone writes the git-ignored runs/).
reproduce: $(STAMP)
	$(BIN)/repro run protocols/soccer.yaml --out results/soccer
	$(BIN)/repro run protocols/soccer-push.yaml --out results/soccer-push
	$(BIN)/repro run protocols/tabletop.yaml --out results/tabletop
	@echo
	@echo "Results: results/soccer/, results/soccer-push/, results/tabletop/ (summary.md, figures/)"

# Readings of the paper side by side, and sensitivity to eta and to the observation share
# (soccer at paper scale, the tabletop at 5 seeds per condition; see protocols/ablations/*.yaml).
ablations: $(STAMP)
	$(BIN)/repro ablate protocols/ablations/soccer.yaml --out results/ablations/soccer
	$(BIN)/repro ablate protocols/ablations/tabletop.yaml --out results/ablations/tabletop
	$(BIN)/repro ablate protocols/ablations/soccer-eta.yaml --out results/ablations/soccer-eta
	$(BIN)/repro ablate protocols/ablations/soccer-share.yaml --out results/ablations/soccer-share
	$(BIN)/repro ablate protocols/ablations/tabletop-share.yaml --out results/ablations/tabletop-share
	$(BIN)/repro ablate protocols/ablations/soccer-readings.yaml --out results/ablations/soccer-readings
	$(BIN)/repro ablate protocols/ablations/tabletop-readings.yaml --out results/ablations/tabletop-readings

# The mechanism measurements of results/README.md, on the paper-scale results (after
# `make reproduce` and `make ablations`): observation's advantage against task difficulty in
# both worlds and along soccer's own difficulty sweep, what V^o does inside the trained
# learners, and (--course) when each module was first paid and how much V^o decides as
# learning goes on. Version 0.1's investigation is kept in results/v0.1/.
SWEEP := $(sort $(wildcard results/ablations/soccer-difficulty/*/metrics.csv))
investigation: $(STAMP)
	$(BIN)/repro difficulty results/soccer results/tabletop --out results/difficulty/worlds
	$(BIN)/repro difficulty $(dir $(SWEEP)) --behaviors shoot,pass --out results/difficulty/soccer-sweep
	$(BIN)/repro mechanisms results/soccer
	$(BIN)/repro mechanisms results/soccer --course
	$(BIN)/repro mechanisms results/tabletop --placements 81
	$(BIN)/repro mechanisms results/tabletop --course

# Every committed figure redrawn from the committed tables, running no trial: each results
# directory's figures (repro plot), the side-by-side figures of the ablation, baseline and
# model-free studies (repro ablate --tables-only) and the difficulty figures.
RUN_DIRS = $(sort $(dir $(wildcard results/*/protocol.yaml results/*/*/protocol.yaml results/*/*/*/protocol.yaml)))
figures: $(STAMP)
	@set -e; for d in $(RUN_DIRS); do $(BIN)/repro plot $$d; done
	@set -e; for f in protocols/ablations/*.yaml; do \
	  $(BIN)/repro ablate $$f --out results/ablations/$$(basename $$f .yaml) --tables-only --quiet; \
	done
	$(BIN)/repro ablate protocols/baselines/tabletop.yaml --out results/baselines/tabletop --tables-only --quiet
	$(BIN)/repro ablate protocols/baselines/soccer.yaml --out results/baselines/soccer --tables-only --quiet
	$(BIN)/repro baselines protocols/baselines/tabletop.yaml --out results/baselines/tabletop --figures-only
	$(BIN)/repro baselines protocols/baselines/soccer.yaml --out results/baselines/soccer --figures-only
	$(BIN)/repro ablate protocols/model-free/tabletop.yaml --out results/model-free/tabletop --tables-only --quiet
	$(BIN)/repro ablate protocols/model-free/soccer.yaml --out results/model-free/soccer --tables-only --quiet
	$(BIN)/repro difficulty results/soccer results/tabletop --out results/difficulty/worlds
	$(BIN)/repro difficulty $(dir $(SWEEP)) --behaviors shoot,pass --out results/difficulty/soccer-sweep

# The closest prior methods side by side: learning rules and recognizers (protocols/baselines/).
baselines: $(STAMP)
	$(BIN)/repro ablate protocols/baselines/tabletop.yaml --out results/baselines/tabletop
	$(BIN)/repro baselines protocols/baselines/tabletop.yaml --out results/baselines/tabletop
	$(BIN)/repro mechanisms results/baselines/tabletop/paper --course
	$(BIN)/repro mechanisms results/baselines/tabletop/implicit_imitation --course
	$(BIN)/repro ablate protocols/baselines/soccer.yaml --out results/baselines/soccer
	$(BIN)/repro baselines protocols/baselines/soccer.yaml --out results/baselines/soccer

# What the model buys: model-based modules against Q-learning and Dyna-Q (protocols/model-free/).
model-free: $(STAMP)
	$(BIN)/repro ablate protocols/model-free/tabletop.yaml --out results/model-free/tabletop
	$(BIN)/repro ablate protocols/model-free/soccer.yaml --out results/model-free/soccer

bench: $(STAMP)
	$(BIN)/repro bench

lint: $(STAMP)
	$(BIN)/ruff check repro tests benchmarks

clean:
	rm -rf $(VENV) build *.egg-info
