# bitbounce — the first two targets are the README's first two commands.
CARGO ?= cargo
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
BIN := target/release/bitbounce

.PHONY: run test deps slurm-deps slurm-test lint bench validate figures install clean python python-venv python-test python-bench

## make run: build, run the shipped seed Table 1 config, print the summary.
run: deps
	$(CARGO) build --release -p bitbounce
	mkdir -p out
	$(BIN) run configs/seed-table1.toml -o out/seed-table1.h5 --overwrite

## make test: every test (release build: the physics tests step millions of
## nodes), formatting and lints, and the sweep on a real one-node Slurm.
test: deps slurm-deps
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --workspace --all-targets --release -- -D warnings
	$(CARGO) test --workspace --release
	$(BIN) validate --quick
	BIN=$(BIN) bash validation/slurm/sweep_test.sh </dev/null
	$(MAKE) python-test

## make slurm-test: a 16-case sweep as a 4-task Slurm array and its merge job on
## a one-node cluster started (and stopped) here, compared with the sweep run here.
slurm-test: deps slurm-deps
	$(CARGO) build --release -p bitbounce
	BIN=$(BIN) bash validation/slurm/sweep_test.sh </dev/null

## Slurm (controller, node daemon, client) and munge from Debian, for slurm-test.
## Installed only when missing.
slurm-deps:
	@if ! (command -v slurmctld && command -v slurmd && command -v sbatch && command -v munged) >/dev/null; then \
		echo "installing slurm-wlm and munge"; \
		$(SUDO) apt-get update -qq && \
		$(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends slurm-wlm munge; \
	fi

## System packages: HDF5 (for the hdf5 crate) and h5py (tests read our files
## the way users do). Installed only when missing.
deps:
	@if ! (command -v pkg-config >/dev/null && pkg-config --exists hdf5); then \
		echo "installing libhdf5-dev and pkg-config"; \
		$(SUDO) apt-get update -qq && $(SUDO) apt-get install -y -qq --no-install-recommends libhdf5-dev pkg-config; \
	fi
	@if ! python3 -c 'import h5py, numpy' 2>/dev/null; then \
		echo "installing h5py and numpy"; \
		python3 -m pip install --quiet h5py numpy || (echo "pip install h5py numpy failed" && exit 1); \
	fi

## make python: the Python package (python/, PyO3 + maturin) built and
## installed into .venv with what its tests use (pytest, pandas, h5py).
## python3-venv comes from Debian when the interpreter lacks venv/ensurepip.
VENV := .venv
VENV_PY := $(VENV)/bin/python
python-venv:
	@if ! python3 -c 'import venv, ensurepip' 2>/dev/null; then \
		echo "installing python3-venv"; \
		$(SUDO) apt-get update -qq && $(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends python3-venv python3-pip; \
	fi
	@test -x $(VENV_PY) || python3 -m venv $(VENV)

python: deps python-venv
	$(VENV_PY) -m pip install --quiet --disable-pip-version-check "./python[test]"

## make python-test: the package's pytest suite (and validation/notebooks/*.py through it).
python-test: python
	$(CARGO) build --release -p bitbounce
	BITBOUNCE_BIN=$(BIN) $(VENV_PY) -m pytest -q python/tests </dev/null

## make python-bench: a 60 s run through Python against the CLI (medians; benches/python_overhead.py).
python-bench: python
	$(CARGO) build --release -p bitbounce
	BITBOUNCE_BIN=$(BIN) $(VENV_PY) benches/python_overhead.py

## make validate: the full validation set (4000-element runs too); writes validation/REPORT.md.
validate: deps
	$(CARGO) run --release -q -p bitbounce -- validate --report validation/REPORT.md --overwrite

## make figures: the seed paper's figures 3a-5b for both readings of Table 1,
## and validation/paper/README.md with its claims beside ours; the RGD regime
## maps (WOB x RPM and dimensionless, stability boundary over them) in validation/rgd/.
figures: deps
	$(CARGO) build --release -p bitbounce
	BIN=$(BIN) bash validation/paper/make_figures.sh
	BIN=$(BIN) bash validation/rgd/make_maps.sh

## make install PREFIX=… (default /usr/local; DESTDIR honoured): the binary in
## bin/, its manual pages in share/man/man1, and bash, zsh and fish completions.
PREFIX ?= /usr/local
ROOT = $(DESTDIR)$(PREFIX)
install:
	$(CARGO) build --release -p bitbounce
	install -d $(ROOT)/bin $(ROOT)/share/man/man1 $(ROOT)/share/bash-completion/completions \
		$(ROOT)/share/zsh/site-functions $(ROOT)/share/fish/vendor_completions.d
	install -m 755 $(BIN) $(ROOT)/bin/bitbounce
	$(BIN) man --output-dir $(ROOT)/share/man/man1 --overwrite
	$(BIN) completions bash > $(ROOT)/share/bash-completion/completions/bitbounce
	$(BIN) completions zsh > $(ROOT)/share/zsh/site-functions/_bitbounce
	$(BIN) completions fish > $(ROOT)/share/fish/vendor_completions.d/bitbounce.fish

lint:
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --workspace --all-targets -- -D warnings

bench: deps
	$(CARGO) bench -p bitbounce-benches

clean:
	rm -rf out target
