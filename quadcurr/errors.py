"""Errors that quadcurr reports to users as one clear line instead of a traceback."""


class ConfigError(ValueError):
    """A configuration value is invalid; ``key`` is its dotted path in the composed config."""

    def __init__(self, key: str, message: str) -> None:
        self.key = key
        super().__init__(f"invalid config '{key}': {message}")
