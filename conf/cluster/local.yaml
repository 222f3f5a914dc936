# Embedded dask LocalCluster: processes, one thread each, all cores.
name: local
n_workers: null
address: null
# Where the dask dashboard listens; a busy port falls back to a free one (link printed).
dashboard_address: ":8787"
