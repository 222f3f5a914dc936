# An existing dask.distributed scheduler: cluster.address=tcp://HOST:PORT
name: address
n_workers: null
address: ???
