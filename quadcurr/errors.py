"""Errors that quadcurr reports to users as one clear line instead of a traceback."""


class ConfigError(ValueError):
    """A configuration value is invalid; ``key`` is its dotted path in the composed config."""

    def __init__(self, key: str, message: str) -> None:
        self.key, self.message = key, message
        super().__init__(f"invalid config '{key}': {message}")

    def __reduce__(self) -> tuple[type, tuple[str, str]]:
        # picklable, so a sweep job's error reaches the sweep from another process or node
        return (ConfigError, (self.key, self.message))


class ControllerInputError(ValueError):
    """A state or target handed to a controller is malformed (wrong shape, NaN, inf)."""


class PolicyLoadError(ValueError):
    """A policy file or run directory is missing, incomplete or corrupt."""


class ExportError(RuntimeError):
    """An exported controller cannot be written, compiled or does not match its policy."""
