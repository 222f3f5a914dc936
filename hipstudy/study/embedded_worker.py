"""Preload of the embedded cluster's worker processes (``cluster=local``): signals are the driver's.

A Ctrl-C in a terminal sends SIGINT to the whole foreground process group; a batch
system's ``scancel`` or time limit sends SIGTERM to every process of the job; a shell whose
terminal went away sends SIGHUP to each of its jobs. Each reaches the driver and the worker
processes its :class:`~distributed.LocalCluster` started alike. The driver is the one that
acts on them (its run record closed as interrupted, finished cases kept,
the lock released, then the cluster stopped, which stops these workers through their
nanny). A worker acting on its own would only die mid-case and print dask's traceback of
its event loop, twice per Ctrl-C on two workers. So these workers ignore the three,
from this preload on (it runs as the process starts its worker, before the worker joins
the scheduler; a Ctrl-C in the second or so before it still reaches them). They still
end with the driver whatever happens to it: each exits when the pipe to its parent
closes (``distributed.process``), ``kill -9`` of the driver included.

Workers started any other way (``dask worker`` by hand, a batch system's jobs) keep
dask's own handling: stopping one of those is a decision about that worker. Two side
effects, neither on hipstudy's own path: dask's memory-limit restart of a worker, which
sends SIGTERM first, falls through to its SIGKILL on the next check (~0.1 s later); and
a child process a case started would inherit the ignored signals (cases start none).
"""

from __future__ import annotations

import signal

DRIVER_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
"""Signals the driver handles for the embedded workers it started."""


def dask_setup(worker: object) -> None:
    """dask's preload hook: leave SIGINT, SIGTERM and SIGHUP to the driver (see the module)."""
    for signum in DRIVER_SIGNALS:
        signal.signal(signum, signal.SIG_IGN)
