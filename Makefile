# Two entry points do all the set-up on a fresh Debian machine:
#   make validate   -> installs what is missing, then runs `snakemake validate`
#   make test       -> installs what is missing, then runs the fast test tier (make test-full: the long one)
PY      := .venv/bin/python
SETUP   := .setup-stamp
CORES   ?= 2

PROFILE ?= smoke

.PHONY: setup validate test test-full smoke baseline clean

$(SETUP): pyproject.toml scripts/setup.sh
	./scripts/setup.sh
	touch $(SETUP)

setup: $(SETUP)

validate: $(SETUP)
	.venv/bin/snakemake validate --cores $(CORES)

smoke: $(SETUP)
	.venv/bin/snakemake validate --cores $(CORES) --configfile config/smoke.yaml

# the last run's results/$(PROFILE)/summary.json becomes validation/baselines/$(PROFILE).json (commit it)
baseline: $(SETUP)
	$(PY) -m validation.scoring.baseline refresh $(PROFILE)

# the fast tier (every module, every built-in scene stepped with Numba's JIT off) on all cores; tests that share
# compiled kernels are kept on one worker (xdist_group); the long physics runs are marked full
PYTEST  := .venv/bin/python -m pytest -q -n auto --dist loadgroup

# the fast tier's kernels compile without Numba's parallel transform (sph/jit.py: SPH_SERIAL_KERNELS), in their own cache
test: $(SETUP)
	SPH_SERIAL_KERNELS=1 $(PYTEST) -m "not full" --durations=10

test-full: $(SETUP)
	$(PYTEST) -m full --durations=10

clean:
	rm -rf results .snakemake
