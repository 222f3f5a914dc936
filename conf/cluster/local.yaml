# Embedded dask LocalCluster: processes, one thread each, all cores.
name: local
n_workers: null
address: null
# Where the dask dashboard listens; a busy port falls back to a free one (link printed).
dashboard_address: ":8787"
# Attempts a case may kill its worker before it is recorded failed (then KilledWorker).
allowed_failures: 3
# Cases per dask task; null: cases estimated under 50 ms are grouped into ~50 ms tasks.
batch_size: null
# Give up (unfinished cases recorded failed, exit 1) after this long with no worker left [s].
no_workers_timeout_s: 60
