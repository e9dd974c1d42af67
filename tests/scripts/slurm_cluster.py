"""A single-node Slurm cluster on 127.0.0.1 for tests: munged, slurmctld and slurmd with their key,
sockets, state and logs in one folder, on free ports, stopped by their PIDs.

    python3 slurm_cluster.py DIR    # brings one up in DIR, prints SLURM_CONF, stops it on Ctrl-C

Debian packages: slurmctld slurmd slurm-client munge (scripts/setup.sh). Runs as root (slurmd as root
is normal); no cgroups (proctrack/linuxproc, task/none), no accounting: squeue and scontrol only.
"""
import ctypes
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

DAEMONS = ("munged", "slurmctld", "slurmd")


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def missing_programs():
    need = ["/usr/sbin/munged", "/usr/sbin/slurmctld", "/usr/sbin/slurmd", "/usr/bin/sbatch", "/usr/bin/squeue"]
    return [p for p in need if not os.access(p, os.X_OK)]


def _die_with_parent():
    # A daemon gets SIGTERM if this process dies before stop() (a test killed on its timeout).
    ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG


class SlurmCluster:
    def __init__(self, root: Path, cpus=2, memory_mb=2048):
        self.root = Path(root)
        self.cpus, self.memory_mb = cpus, memory_mb
        self.procs = {}
        self.conf = self.root / "slurm.conf"

    def env(self):
        e = dict(os.environ)
        e["SLURM_CONF"] = str(self.conf)
        return e

    def _write(self):
        r = self.root
        for d in ("munge", "state", "spool", "log"):
            (r / d).mkdir(parents=True, exist_ok=True)
        # munged: the socket's folder (and those above it) must be searchable by all, the key private.
        for d in (r, r / "munge"):
            d.chmod(0o755)
        key = r / "munge" / "munge.key"
        key.write_bytes(os.urandom(1024))
        key.chmod(0o400)
        self.socket = r / "munge" / "munge.socket"
        self.conf.write_text(f"""\
ClusterName=metroloctest
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort={free_port()}
SlurmdPort={free_port()}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={self.socket}
StateSaveLocation={r}/state
SlurmdSpoolDir={r}/spool
SlurmctldPidFile={r}/slurmctld.pid
SlurmdPidFile={r}/slurmd.pid
SlurmctldLogFile={r}/log/slurmctld.log
SlurmdLogFile={r}/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SlurmdParameters=config_overrides
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
MinJobAge=600
KillWait=5
NodeName=localhost NodeAddr=127.0.0.1 CPUs={self.cpus} RealMemory={self.memory_mb} State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
""")

    def _spawn(self, name, args):
        log = open(self.root / "log" / f"{name}.stderr", "w")
        self.procs[name] = subprocess.Popen(args, stdout=log, stderr=subprocess.STDOUT, env=self.env(),
                                            preexec_fn=_die_with_parent)
        log.close()

    def start(self, timeout=60):
        self._write()
        m = self.root / "munge"
        self._spawn("munged", ["/usr/sbin/munged", "-F", f"--socket={self.socket}", f"--key-file={m}/munge.key",
                               f"--log-file={m}/munged.log", f"--pid-file={m}/munged.pid", f"--seed-file={m}/munged.seed"])
        self._wait(lambda: self.socket.exists(), "munged", 20)
        self._spawn("slurmctld", ["/usr/sbin/slurmctld", "-D", "-i"])
        self._spawn("slurmd", ["/usr/sbin/slurmd", "-D", "-N", "localhost"])
        self._wait(self._node_idle, "the node to come up idle", timeout)

    def _node_idle(self):
        r = subprocess.run(["sinfo", "-h", "-N", "-o", "%T"], capture_output=True, text=True, env=self.env())
        return r.returncode == 0 and r.stdout.strip() == "idle"

    def _wait(self, ok, what, timeout):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            for name, p in self.procs.items():
                if p.poll() is not None:
                    raise RuntimeError(f"{name} exited ({p.returncode}) while waiting for {what}:\n{self.logs()}")
            if ok():
                return
            time.sleep(0.3)
        raise RuntimeError(f"timed out waiting for {what}:\n{self.logs()}")

    def logs(self, tail=15):
        out = []
        for f in sorted((self.root / "log").glob("*")) + sorted((self.root / "munge").glob("*.log")):
            lines = f.read_text(errors="replace").splitlines()[-tail:]
            out.append(f"--- {f.name}\n" + "\n".join(lines))
        return "\n".join(out)

    def stop(self):
        """Stops the daemons this object started, by their PIDs: slurmd, slurmctld, then munged."""
        for name in reversed(DAEMONS):
            p = self.procs.get(name)
            if p is None or p.poll() is not None:
                continue
            p.terminate()
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        self.procs.clear()


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    missing = missing_programs()
    if missing:
        sys.exit(f"missing: {' '.join(missing)} (bash scripts/setup.sh)")
    c = SlurmCluster(Path(sys.argv[1]).resolve())
    signal.signal(signal.SIGTERM, signal.default_int_handler)
    c.start()
    print(f"export SLURM_CONF={c.conf}   # Ctrl-C stops the cluster", flush=True)
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        pass
    finally:
        c.stop()
        shutil.rmtree(c.root / "spool", True)
