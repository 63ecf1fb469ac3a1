"""Old names of config keys, kept one release: each warns (a ``FutureWarning``) and does what
its new name does; ``docs/changelog.md`` lists them. A value given under both names, and
different, is an error naming the old key."""

from __future__ import annotations

import sys
import warnings
from collections.abc import Mapping
from typing import Any

from quadcurr.errors import ConfigError


def warn_renamed(old: str, new: str) -> None:
    _warn(f"{old} is now {new}")


def _warn(message: str) -> None:
    warnings.warn(f"{message}; the old name goes in the next release", FutureWarning, stacklevel=4)


def command_line_keys() -> set[str]:
    """The keys given on the command line (Hydra's task overrides): what tells a value given
    from a config's default."""
    hydra_config = sys.modules.get("hydra.core.hydra_config")
    if hydra_config is None or not hydra_config.HydraConfig.initialized():
        return set()
    return {o.split("=", 1)[0].lstrip("+~") for o in hydra_config.HydraConfig.get().overrides.task}


def alias_value(cfg: Mapping[str, Any], old: str, new: str, value: Any) -> Any:
    """``value``, the setting of key ``new``, unless the old top-level key ``old`` is set: then
    its value, with a warning (an error where ``new`` was given too, otherwise)."""
    old_value = cfg.get(old)
    if old_value is None:
        return value
    warn_renamed(f"{old}=", f"{new}=")
    if new in command_line_keys() and old_value != value:
        raise ConfigError(old, f"{old}={old_value} and {new}={value} disagree: give {new}= alone")
    return old_value


RENAMED_OPTION = "_renamed_"  # the key an old config-group option's file leaves for its warning


def pop_renamed_options(cfg: Any) -> None:
    """Warn for each old option name a config was composed from (its file, e.g.
    ``conf/ppo/fast.yaml``, is its new option plus a ``_renamed_`` message) and take the
    message out, so nothing downstream sees it."""
    from omegaconf import DictConfig, ListConfig, open_dict

    if isinstance(cfg, DictConfig):
        if RENAMED_OPTION in cfg:
            _warn(str(cfg[RENAMED_OPTION]))
            with open_dict(cfg):
                del cfg[RENAMED_OPTION]
        for key in cfg:
            pop_renamed_options(cfg._get_node(key))
    elif isinstance(cfg, ListConfig):
        for item in cfg:
            pop_renamed_options(item)
