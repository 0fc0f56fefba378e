"""Errors with messages that name the file, line or parameter at fault."""


class FoglError(ValueError):
    """Base class: bad input that the user can fix."""


class ConfigError(FoglError):
    """A parameter in params.yaml is missing, of the wrong type or out of range."""


class DataError(FoglError):
    """An input file is missing, unreadable or malformed."""
