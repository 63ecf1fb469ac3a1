"""What every subcommand shares: where the configs live and how errors reach the user."""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import Any

from quadcurr.errors import ConfigError, ControllerInputError, ExportError, PolicyLoadError
from quadcurr.renamed import pop_renamed_options

CONFIG_PATH = "pkg://quadcurr.conf"


def run_reporting_errors(command: Callable[[Any], Any], cfg: Any) -> Any:
    """Run ``command(cfg)``; a bad config or policy becomes one line on stderr, exit status 2.
    An old option name the config was composed from warns first (quadcurr/renamed.py)."""
    pop_renamed_options(cfg)
    try:
        return command(cfg)
    except (ConfigError, PolicyLoadError, ControllerInputError, ExportError) as exc:
        if in_sweep():
            raise  # Hydra records the job as failed and the sweep reports it; an exit would lose it
        print(f"quadcurr: {exc}", file=sys.stderr)
        raise SystemExit(2) from None


def in_sweep() -> bool:
    """Whether this runs as one job of a Hydra multirun (``-m``)."""
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    return HydraConfig.initialized() and HydraConfig.get().mode == RunMode.MULTIRUN
