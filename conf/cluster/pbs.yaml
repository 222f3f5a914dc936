# PBS batch jobs through dask-jobqueue (pip install hipstudy[hpc]). The driver runs the
# scheduler; each job starts `processes` workers with one thread each, warmed by
# hipstudy.study.preload. Needs a file system shared by the driver and the nodes for
# study.store.
name: pbs
n_workers: null
address: null
dashboard_address: ":8787"
allowed_failures: 3
batch_size: null
# Jobs to submit (workers = n_jobs * processes).
n_jobs: 2
# Per job: cores, worker processes (one thread each), memory, walltime.
cores: 8
processes: 8
memory: 16GB
walltime: "02:00:00"
queue: null
account: null
# Extra #PBS lines, e.g. ["-l place=scatter"]; shell lines run before the workers,
# e.g. ["source ~/venvs/hip/bin/activate"].
job_extra_directives: []
job_script_prologue: []
# Worker scratch on node-local disk (spill, logs), e.g. /tmp or $TMPDIR; network interface
# the workers listen on (e.g. ib0), null: the default route.
local_directory: null
interface: null
# Give up (unfinished cases recorded failed, exit 1) after this long with no worker left [s].
no_workers_timeout_s: 60
