"""A real one-node SLURM cluster in a temporary folder, for the ``slurm`` tests.

Everything lives in that folder: a munge key and socket of its own, a generated
``slurm.conf`` (127.0.0.1, 2 CPUs, partition ``debug``, no accounting, no cgroups), state
and spool folders, logs. ``slurmctld`` and ``slurmd`` listen on free ports, so nothing
touches the host's ``/etc/slurm`` or ``/etc/munge``. Client commands and dask-jobqueue
find the cluster through ``SLURM_CONF`` (see :attr:`SlurmCluster.env`).

Needs root (``SlurmUser=root``; slurmd runs jobs as their user) and the Debian packages
``slurm-wlm`` and ``munge``.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import socket
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path

DAEMONS = ("munged", "mungekey", "slurmctld", "slurmd", "sbatch", "squeue", "scancel",
           "sinfo")
SBIN = ("/usr/sbin", "/sbin", "/usr/local/sbin")
START_TIMEOUT_S = 60.0
NODE = "hipnode"
PARTITION = "debug"
MAX_TIME_MIN = 10
"""Partition ``MaxTime`` [min]: no test job outlives it."""

SLURM_CONF = """\
ClusterName=hiptest
SlurmctldHost={host}(127.0.0.1)
SlurmctldPort={ctld_port}
SlurmdPort={slurmd_port}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={munge_socket}
StateSaveLocation={root}/state
SlurmdSpoolDir={root}/spool
SlurmctldPidFile={root}/slurmctld.pid
SlurmdPidFile={root}/slurmd.pid
SlurmctldLogFile={root}/slurmctld.log
SlurmdLogFile={root}/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
KillWait=5
MinJobAge=30
InactiveLimit=0
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName={node} NodeAddr=127.0.0.1 NodeHostname={host} CPUs=2 RealMemory=4000 State=UNKNOWN
PartitionName={partition} Nodes={node} Default=YES MaxTime={max_time} State=UP
"""


def missing_tools() -> list[str]:
    """The SLURM / munge programs not found on this host (empty: all there)."""
    path = os.pathsep.join([os.environ.get("PATH", ""), *SBIN])
    return [name for name in DAEMONS if shutil.which(name, path=path) is None]


def _tool(name: str) -> str:
    path = os.pathsep.join([os.environ.get("PATH", ""), *SBIN])
    found = shutil.which(name, path=path)
    if found is None:
        raise FileNotFoundError(name)
    return found


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@dataclass
class SlurmCluster:
    """A running munged + slurmctld + slurmd; :meth:`stop` kills them all."""

    root: Path
    env: dict
    """``os.environ`` plus ``SLURM_CONF`` (and the sbin folders on ``PATH``)."""
    daemons: list[subprocess.Popen] = field(default_factory=list)

    def run(self, *args: str, timeout: float = 30.0) -> str:
        """Run a SLURM client command (``squeue``, ``scancel``...) and return its stdout."""
        done = subprocess.run([_tool(args[0]), *args[1:]], env=self.env, capture_output=True,
                              text=True, timeout=timeout, check=True)
        return done.stdout

    def jobs(self) -> list[dict]:
        """Jobs in ``squeue``: id, name, state (e.g. RUNNING), node list."""
        out = self.run("squeue", "--noheader", "--format=%i|%j|%T|%N")
        keys = ("id", "name", "state", "nodes")
        return [dict(zip(keys, line.split("|"), strict=True))
                for line in out.splitlines() if line.strip()]

    def log(self, name: str) -> str:
        """A daemon's log (``slurmctld``, ``slurmd``, ``munged``), or ``""``."""
        path = self.root / f"{name}.log"
        return path.read_text(errors="replace") if path.exists() else ""

    def stop(self) -> None:
        """Cancel every job, then kill slurmd, slurmctld and munged (each its own group)."""
        with contextlib.suppress(Exception):
            self.run("scancel", "--full", "--user=root", timeout=10)
        for proc in reversed(self.daemons):
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGTERM)
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(proc.pid, signal.SIGKILL)
                proc.wait(timeout=10)
        # Job processes slurmd started (dask workers) are in sessions of their own.
        for pid_dir in Path("/proc").iterdir():
            if not pid_dir.name.isdigit() or int(pid_dir.name) == os.getpid():
                continue
            with contextlib.suppress(OSError):
                if f"SLURM_CONF={self.root}".encode() in (pid_dir / "environ").read_bytes():
                    os.kill(int(pid_dir.name), signal.SIGKILL)


def _daemon(root: Path, name: str, args: list[str], env: dict) -> subprocess.Popen:
    out = open(root / f"{name}.out", "w")  # noqa: SIM115 - kept open for the daemon
    return subprocess.Popen([_tool(name), *args], env=env, stdout=out,
                            stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                            start_new_session=True)


def start_slurm(root: Path) -> SlurmCluster:
    """Start munged, slurmctld and slurmd in ``root`` and wait until the node is idle.

    Raises
    ------
    RuntimeError
        A daemon exited or the node did not come up within :data:`START_TIMEOUT_S`
        (the message quotes the logs).
    """
    root.mkdir(parents=True, exist_ok=True)
    root.chmod(0o700)
    for sub in ("state", "spool", "munge"):
        (root / sub).mkdir(exist_ok=True)
        (root / sub).chmod(0o700)
    munge = root / "munge"
    key, sock = munge / "munge.key", munge / "munge.socket"
    env = dict(os.environ, SLURM_CONF=str(root / "slurm.conf"),
               PATH=os.pathsep.join([os.environ.get("PATH", ""), *SBIN]))
    subprocess.run([_tool("mungekey"), "--create", f"--keyfile={key}", "--force"],
                   check=True, capture_output=True, timeout=30)
    key.chmod(0o400)
    host = socket.gethostname().split(".")[0]
    (root / "slurm.conf").write_text(SLURM_CONF.format(
        host=host, root=root, ctld_port=_free_port(), slurmd_port=_free_port(),
        munge_socket=sock, node=NODE, partition=PARTITION, max_time=MAX_TIME_MIN))
    cluster = SlurmCluster(root, env)
    try:
        cluster.daemons.append(_daemon(root, "munged", [
            "--foreground", "--force", f"--key-file={key}", f"--socket={sock}",
            f"--pid-file={munge}/munged.pid", f"--seed-file={munge}/munged.seed",
            f"--log-file={root}/munged.log"], env))
        _wait(lambda: sock.exists(), cluster, "munged socket")
        cluster.daemons.append(_daemon(root, "slurmctld", ["-D", "-i"], env))
        _wait(lambda: _answers(cluster, "sinfo"), cluster, "slurmctld")
        cluster.daemons.append(_daemon(root, "slurmd", ["-D", "-N", NODE], env))
        _wait(lambda: _node_state(cluster).startswith("idle"), cluster, f"node {NODE} idle")
    except BaseException:
        cluster.stop()
        raise
    return cluster


def _answers(cluster: SlurmCluster, command: str) -> bool:
    try:
        cluster.run(command, timeout=10)
    except (subprocess.CalledProcessError, subprocess.TimeoutExpired):
        return False
    return True


def _node_state(cluster: SlurmCluster) -> str:
    try:
        return cluster.run("sinfo", "--noheader", "--format=%T", f"--nodes={NODE}",
                           timeout=10).strip()
    except (subprocess.CalledProcessError, subprocess.TimeoutExpired):
        return ""


def _wait(ready, cluster: SlurmCluster, what: str) -> None:
    deadline = time.monotonic() + START_TIMEOUT_S
    while not ready():
        dead = [p for p in cluster.daemons if p.poll() is not None]
        if dead or time.monotonic() > deadline:
            logs = "\n".join(f"--- {n}:\n{cluster.log(n)[-2000:]}"
                             for n in ("munged", "slurmctld", "slurmd"))
            outs = "\n".join(f"--- {p.name}:\n{p.read_text(errors='replace')[-1000:]}"
                             for p in sorted(cluster.root.glob("*.out")))
            raise RuntimeError(f"SLURM test cluster: {what} not ready "
                               f"({'a daemon exited' if dead else 'timeout'})\n{logs}\n{outs}")
        time.sleep(0.2)
