"""Errors with messages that name the file, line or parameter at fault."""


class FoglError(ValueError):
    """Base class: bad input that the user can fix."""


class ConfigError(FoglError):
    """A parameter in params.yaml is missing, of the wrong type or out of range."""


class DataError(FoglError):
    """An input file is missing, unreadable or malformed."""


class Terminated(KeyboardInterrupt):
    """The process was asked to stop (SIGTERM / SIGHUP); raised from the signal handler so that
    every ``finally`` and atomic-output cleanup runs. An interruption, like Ctrl-C's
    KeyboardInterrupt, not an error: ``except Exception`` does not catch it."""

    def __init__(self, signum: int):
        super().__init__(f"stopped by signal {signum}")
        self.signum = signum
