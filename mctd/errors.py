"""One error type for bad user input, so callers can catch it and the message names the fix."""


class ConfigError(ValueError):
    """A parameter, name or file the user gave is invalid; the message names the valid choices."""


def choice(kind: str, value, valid) -> ConfigError:
    """Build the standard 'unknown X' error naming the bad value and every valid choice."""
    return ConfigError(f"unknown {kind} {value!r}; valid choices: {', '.join(map(str, valid))}")
