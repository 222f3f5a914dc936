"""User-facing errors: one sentence naming the key, the value and what would be valid."""

import signal


class HipstudyError(Exception):
    """Base class of the errors hipstudy reports to a person without a traceback."""


class ConfigError(HipstudyError, ValueError):
    """A configuration value is invalid (names the key, the value and the valid range)."""


class ProfileError(ConfigError):
    """A gait profile (e.g. a user CSV) is malformed."""


class StoreError(HipstudyError):
    """A path is not a hipstudy store, or the store conflicts with the requested run."""


class ClusterError(HipstudyError):
    """The dask cluster could not run the study (no scheduler, no workers, scheduler lost)."""


class DamagedStoreError(StoreError):
    """A store's metadata or some of its cases cannot be read (``hipstudy check`` says which)."""


class DiskFullError(StoreError):
    """The file system of the store is full (ENOSPC)."""


class Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP arrived: ``scancel``, a batch job's time limit, ``docker stop``,
    ``kill``; or the terminal went away (an ssh session dropped, a terminal window closed).

    A :class:`KeyboardInterrupt`, so that every cleanup a Ctrl-C runs runs for it too: the
    run's record is closed as interrupted, finished cases are kept, the lock is released
    and the dask cluster is shut down.

    Parameters
    ----------
    signum : int
        The signal (default SIGTERM); the command exits with 128 + ``signum``.
    """

    def __init__(self, signum: int = signal.SIGTERM) -> None:
        super().__init__(signum)
        self.signum = int(signum)

    @property
    def what(self) -> str:
        """What happened, for the one line the command prints, e.g. ``hung up (SIGHUP)``."""
        name = signal.Signals(self.signum).name
        hangup = self.signum == getattr(signal, "SIGHUP", None)
        return f"hung up ({name})" if hangup else f"terminated ({name})"
