# The two commands a new user types: `make train` and `make test`.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: install train test test-slow test-slurm test-mcu test-firmware lint format bench ship-policy clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

install: $(STAMP)

# the real-Crazyflie training (vehicle=cf21, curriculum=crazyflie); the paper's reproduction
# on its cf2x is `quadcurr train` alone
train: $(STAMP)
	$(BIN)/quadcurr train experiment=crazyflie

# the default tests, a file per worker process (module fixtures are built once); the 15
# slowest listed at the end, to see where the suite's minutes go
TEST_WORKERS ?= 2
test: $(STAMP)
	$(BIN)/python -m pytest -q -n $(TEST_WORKERS) --dist loadfile --durations=15

# every test, the slow ones (real sweeps through launchers) included
test-slow: $(STAMP)
	$(BIN)/python -m pytest -q -n $(TEST_WORKERS) --dist loadfile -m "slow or not slow"

# sweeps through the submitit launcher on a real one-node SLURM cluster started on this
# machine; installs Debian's slurm-wlm and munge first when they are missing (needs root)
test-slurm: $(STAMP)
	command -v slurmctld >/dev/null || { apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge; }
	$(BIN)/python -m pytest -q -m slurm tests/test_slurm.py

# the exported controller and the app's conversions cross-compiled for the Crazyflie's STM32F405
# and run in QEMU's STM32F405 machine; installs Debian's ARM toolchain and QEMU when missing (root)
MCU_PACKAGES := gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm
test-mcu: $(STAMP)
	command -v arm-none-eabi-gcc >/dev/null && command -v qemu-system-arm >/dev/null || { apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends $(MCU_PACKAGES); }
	$(BIN)/python -m pytest -q -m mcu tests/test_mcu.py

# the Crazyflie app against the firmware's own headers and power distribution (a checkout of
# bitcraze/crazyflie-firmware): make test-firmware CRAZYFLIE_FIRMWARE=<path>
test-firmware: $(STAMP)
	@test -n "$(CRAZYFLIE_FIRMWARE)" || { echo "usage: make test-firmware CRAZYFLIE_FIRMWARE=<crazyflie-firmware checkout>"; exit 2; }
	CRAZYFLIE_FIRMWARE=$(CRAZYFLIE_FIRMWARE) $(BIN)/python -m pytest -q tests/test_crazyflie_app.py

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

format: $(STAMP)
	$(BIN)/ruff check --fix .
	$(BIN)/ruff format .

bench: $(STAMP)
	$(BIN)/quadcurr bench out=runs/bench.json

# RUN=<finished train run dir> NAME=crazyflie|paper: make its final policy load_policy(NAME),
# shipped in quadcurr/pretrained/NAME/
ship-policy: $(STAMP)
	@test -n "$(RUN)" -a -n "$(NAME)" || { echo "usage: make ship-policy RUN=runs/train/<run dir> NAME=crazyflie|paper"; exit 2; }
	$(BIN)/python -m quadcurr.pretrained.ship $(RUN) $(NAME)

clean:
	rm -rf $(VENV) *.egg-info
