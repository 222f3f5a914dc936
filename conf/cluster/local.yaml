# Embedded dask LocalCluster: processes, one thread each, all cores.
name: local
n_workers: null
address: null
