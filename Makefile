# occupant_ros: pip route into a local .venv (what CI uses). A colcon build needs none of this.

PYTHON ?= python3
VENV := .venv
VPY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
PYTEST_ARGS ?= -q
# what pytest collects: `make test TESTS=test/test_errors.py` runs one file
TESTS ?= test

# The ROS wheels install their ament index under the venv prefix. Tests also pick
# their own ROS_DOMAIN_ID (test/conftest.py); DDS never leaves loopback.
ROS_ENV := AMENT_PREFIX_PATH=$(CURDIR)/$(VENV) ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST

.PHONY: venv lint test check fuzz demo bench clean colcon-test numba-cache

venv: $(STAMP)

$(VPY):
	$(PYTHON) -m venv $(VENV)

# Reinstall whenever the requirements or the package metadata change.
$(STAMP): requirements.txt requirements-dev.txt setup.py setup.cfg package.xml | $(VPY)
	$(VPY) -m pip install --quiet --upgrade pip
	$(VPY) -m pip install --quiet -r requirements.txt -r requirements-dev.txt
	$(VPY) -m pip install --quiet --no-deps -e .
	# compile the kernels into numba's cache now, not in the first node, sweep or test (docs/node.md)
	$(ROS_ENV) $(VENV)/bin/occupant warmup
	$(NUMBA_HASH_CMD) > $(NUMBA_HASH)
	touch $@

# numba checks a cached function against its own file only: a compiled function keeps an old copy of
# one it calls in another module after that module changes. So when any source that uses numba
# changes (by content), the numba cache (the package's, and $NUMBA_CACHE_DIR when set) is rebuilt
# before the tests run.
NUMBA_HASH := $(VENV)/.numba-sources
NUMBA_HASH_CMD = grep -rlZ --include='*.py' numba occupant_ros | sort -z | xargs -0 cat | sha256sum
numba-cache: venv
	@if [ "$$($(NUMBA_HASH_CMD))" != "$$(cat $(NUMBA_HASH) 2>/dev/null)" ]; then \
		echo "make: a compiled source changed: rebuilding numba's cache (occupant warmup)"; \
		find occupant_ros $${NUMBA_CACHE_DIR:+"$$NUMBA_CACHE_DIR"} -name '*.nbi' -delete -o -name '*.nbc' -delete; \
		$(ROS_ENV) $(VENV)/bin/occupant warmup && $(NUMBA_HASH_CMD) > $(NUMBA_HASH); \
	fi

# pytest exits 5 when it collected nothing: that is a failure here, not a pass.
# hypothesis runs its derandomized "ci" profile here (test/conftest.py): the same examples every run
test: venv lint numba-cache
	@rc=0; $(ROS_ENV) OCCUPANT_HYPOTHESIS_PROFILE=ci $(VPY) -m pytest $(TESTS) $(PYTEST_ARGS) || rc=$$?; \
	if [ $$rc -eq 5 ]; then echo "make test: pytest collected no tests (exit 5) - treating as failure" >&2; fi; \
	exit $$rc

# The quick lane before a commit: everything but the tests marked slow (setup.cfg), a few minutes on
# a warm numba cache; `make test` (what CI runs) still runs them all.
check: venv lint numba-cache
	@rc=0; $(ROS_ENV) OCCUPANT_HYPOTHESIS_PROFILE=ci $(VPY) -m pytest $(TESTS) $(PYTEST_ARGS) -m "not slow" || rc=$$?; \
	if [ $$rc -eq 5 ]; then echo "make check: pytest collected no tests (exit 5) - treating as failure" >&2; fi; \
	exit $$rc

# Random examples, FUZZ_EXAMPLES per property (the "fuzz" profile), over the files that use hypothesis:
# run before submitting. A failure prints its @reproduce_failure blob and is kept in .hypothesis/.
FUZZ_EXAMPLES ?= 500
FUZZ_TESTS ?= $(shell grep -l "from hypothesis import" test/test_*.py)
fuzz: venv
	$(ROS_ENV) OCCUPANT_HYPOTHESIS_PROFILE=fuzz OCCUPANT_FUZZ_EXAMPLES=$(FUZZ_EXAMPLES) \
		$(VPY) -m pytest $(FUZZ_TESTS) $(PYTEST_ARGS) -p no:cacheprovider

# The package built and tested by colcon (from PyPI) in a throw-away workspace on the ROS wheels, as a
# ROS integrator would; the whole suite again, so not part of `make test`.
$(VENV)/.colcon: requirements-colcon.txt $(STAMP)
	$(VPY) -m pip install --quiet -r requirements-colcon.txt
	touch $@

colcon-test: $(VENV)/.colcon
	$(ROS_ENV) VENV=$(CURDIR)/$(VENV) bash tools/colcon_test.sh

lint: venv
	$(VENV)/bin/ruff check .
	$(VENV)/bin/mypy

demo: venv
	$(ROS_ENV) VENV=$(CURDIR)/$(VENV) bash tools/demo.sh

bench: venv
	@found=0; for script in bench/*.py; do \
		[ -e "$$script" ] || continue; found=1; \
		echo "== $$script"; \
		$(ROS_ENV) $(VPY) "$$script" || exit $$?; \
	done; \
	if [ $$found -eq 0 ]; then echo "make bench: no bench/*.py scripts yet"; fi

clean:
	rm -rf $(VENV) build dist *.egg-info .pytest_cache .hypothesis
	find . -name __pycache__ -type d -prune -not -path './.git/*' -exec rm -rf {} +
