# paper_ros: `make demo` runs the main job, `make test` runs the tests.
# Both set up .venv/ first (idempotent, see scripts/setup.sh).
VENV   := .venv
PY     := $(VENV)/bin/python
export AMENT_PREFIX_PATH := $(CURDIR)/$(VENV)
export ROS_AUTOMATIC_DISCOVERY_RANGE ?= LOCALHOST
export RMW_IMPLEMENTATION ?= rmw_fastrtps_cpp

.PHONY: setup test demo bench clean

setup:
	@bash scripts/setup.sh

# TEST_JOBS pytest-xdist workers (one per core of the 2-core CI), whole files
# per worker so module fixtures are built once; TEST_JOBS=0 runs in-process.
TEST_JOBS ?= 2

test: setup
	$(PY) -m pytest tests -n $(TEST_JOBS) --dist loadfile $(PYTEST_ARGS)

demo: setup
	$(VENV)/bin/paper-ros demo --out out

bench: setup
	@for b in bench/*.py; do echo "== $$b"; $(PY) $$b || exit 1; done

clean:
	rm -rf out build .pytest_cache
