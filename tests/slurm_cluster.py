"""A real one-node SLURM cluster on localhost, for the tests of the cluster path.

Debian's ``slurm-wlm`` and ``munge`` (``make test-slurm`` installs them): a munge daemon with a
fresh key, a generated ``slurm.conf`` (this machine as the only node, one partition, free
ports, no accounting database), then ``slurmctld`` and ``slurmd`` in the foreground. Clients
(sbatch, squeue — and submitit, which calls them) find it through ``SLURM_CONF``.
"""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

DAEMONS = ("munged", "mungekey", "slurmctld", "slurmd", "sbatch", "sinfo", "squeue", "scancel")
PARTITION = "quadcurr"


def missing_binaries() -> list[str]:
    return [name for name in DAEMONS if shutil.which(name) is None and not Path("/usr/sbin", name).exists()]


def _binary(name: str) -> str:
    return shutil.which(name) or str(Path("/usr/sbin", name))


def _free_ports(n: int) -> list[int]:
    sockets = [socket.socket() for _ in range(n)]
    for s in sockets:
        s.bind(("127.0.0.1", 0))
    ports = [s.getsockname()[1] for s in sockets]
    for s in sockets:
        s.close()
    return ports


def _slurm_conf(root: Path, munge_socket: Path, cpus: int) -> str:
    host = socket.gethostname().split(".")[0]
    ctld_port, d_port = _free_ports(2)
    return f"""\
ClusterName=quadcurr
SlurmctldHost={host}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket={munge_socket}
CredType=cred/munge
StateSaveLocation={root}/state
SlurmdSpoolDir={root}/spool
SlurmctldPidFile={root}/slurmctld.pid
SlurmdPidFile={root}/slurmd.pid
SlurmctldPort={ctld_port}
SlurmdPort={d_port}
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
NodeName={host} CPUs={cpus} State=UNKNOWN
PartitionName={PARTITION} Nodes=ALL Default=YES MaxTime=INFINITE State=UP
"""


def _wait_for_idle_node(env: dict[str, str], timeout_s: float = 60.0) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        result = subprocess.run([_binary("sinfo"), "-h", "-o", "%t"], env=env, capture_output=True, text=True)
        if result.returncode == 0 and result.stdout.strip() in {"idle", "mix"}:
            return
        time.sleep(0.5)
    raise RuntimeError(f"the SLURM node did not come up: {result.stdout!r} {result.stderr!r}")


def _drain(env: dict[str, str], timeout_s: float = 60.0) -> None:
    """Let jobs end before the daemons stop (a job's steps outlive a stopped slurmd): a job
    reports its result a moment before SLURM counts it as done; cancel what is left."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        queue = subprocess.run([_binary("squeue"), "-h", "-o", "%i"], env=env, capture_output=True, text=True)
        if queue.returncode != 0 or not queue.stdout.strip():
            return
        time.sleep(0.5)
    subprocess.run([_binary("scancel"), "--partition", PARTITION], env=env, check=False)
    time.sleep(2)


@contextmanager
def local_cluster(root: Path) -> Iterator[dict[str, str]]:
    """Start the cluster under ``root``; yield the environment its clients need; stop it."""
    for folder in ("state", "spool", "log", "munge"):
        (root / folder).mkdir(parents=True, exist_ok=True)
    munge = root / "munge"
    key = munge / "munge.key"
    subprocess.run([_binary("mungekey"), "--create", "--force", "--keyfile", str(key)], check=True)
    key.chmod(0o600)
    munge_socket = munge / "munge.socket"
    subprocess.run(
        [
            _binary("munged"),
            "--force",
            f"--socket={munge_socket}",
            f"--key-file={key}",
            f"--pid-file={munge / 'munged.pid'}",
            f"--log-file={munge / 'munged.log'}",
            f"--seed-file={munge / 'munged.seed'}",
        ],
        check=True,
    )
    conf = root / "slurm.conf"
    conf.write_text(_slurm_conf(root, munge_socket, os.cpu_count() or 1))
    env = os.environ | {"SLURM_CONF": str(conf)}
    daemons = []
    try:
        for daemon in ("slurmctld", "slurmd"):
            log = (root / "log" / f"{daemon}.log").open("w")
            daemons.append(
                subprocess.Popen([_binary(daemon), "-D", "-f", str(conf)], stdout=log, stderr=subprocess.STDOUT, env=env)
            )
        _wait_for_idle_node(env)
        yield env
    finally:
        if daemons:
            _drain(env)
        for process in reversed(daemons):
            process.terminate()
        for process in daemons:
            try:
                process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                process.kill()
        pid_file = munge / "munged.pid"
        if pid_file.exists():
            subprocess.run(["kill", pid_file.read_text().strip()], check=False)
