# An existing dask.distributed scheduler: cluster.address=tcp://HOST:PORT
# (retries after worker loss are the scheduler's own distributed.scheduler.allowed-failures,
# e.g. DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES=3 dask scheduler).
name: address
n_workers: null
address: ???
# Cases per dask task; null: cases estimated under 50 ms are grouped into ~50 ms tasks.
batch_size: null
# Start that scheduler with DASK_DISTRIBUTED__SCHEDULER__WORKER_SATURATION=1.0 so a case
# that kills its worker does not take a case queued behind it down too (see README).
# Give up (unfinished cases recorded failed, exit 1) after this long with no worker left [s].
no_workers_timeout_s: 60
