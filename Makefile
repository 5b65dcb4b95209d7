# make demo: a learning session in simulation on the shipped demonstrations
# make test: the whole test suite
# Both set the project up first (venv, packages, workspace build); a second run skips what is done.
SHELL := /bin/bash
PYTHON ?= python3
# Extra arguments for the demo, e.g. make demo ARGS="--task basket --method balanced"
ARGS ?=
# Extra arguments for pytest, e.g. make test PYTEST_ARGS="-k bags -x"
PYTEST_ARGS ?=
# Test processes (pytest-xdist), each file's tests in one of them and each with a ROS domain
# of its own; TEST_WORKERS=0 runs the suite in this process alone
TEST_WORKERS ?= 2

.PHONY: setup test demo bench lock clean

setup:
	@$(PYTHON) tools/bootstrap.py

test: setup
	@source env.sh && python -m pytest -n $(TEST_WORKERS) --dist loadfile $(PYTEST_ARGS)

demo: setup
	@source env.sh && ros2 run lff_learner demo $(ARGS)

bench: setup
	@source env.sh && tools/run-benchmarks

lock:
	@$(PYTHON) tools/bootstrap.py --lock

clean:
	rm -rf .venv .lff-setup ros2_ws/build ros2_ws/install ros2_ws/log
