"""Helpers for the script-level tests: where the build is, fake stage binaries, run folders."""
import os
import shutil
import subprocess
import tempfile
import unittest
from pathlib import Path

BUILD = Path(os.environ.get("METROLOC_BUILD", Path(__file__).resolve().parents[2] / "build"))
SOURCE = Path(os.environ.get("METROLOC_SOURCE", Path(__file__).resolve().parents[2]))
BIN = BUILD / "bin"
FAKE = BUILD / "tests" / "bin" / "fake_stage"
STAGES = ["ingest", "odometry", "refine", "export", "evaluate", "report"]


def fake_bin(tmp: Path) -> Path:
    """A folder where every metroloc-<stage> is the test double and metroloc-config is the real one."""
    d = tmp / "bin"
    d.mkdir()
    for s in STAGES:
        (d / f"metroloc-{s}").symlink_to(FAKE)
    (d / "metroloc-config").symlink_to(BIN / "metroloc-config")
    return d


def make_run(tmp: Path, name="run") -> Path:
    run = tmp / name
    (run / "input").mkdir(parents=True)
    (run / "input" / "recording.bag").write_bytes(b"not really a bag, but bytes to digest")
    (run / "input" / "rig.yaml").write_text("rig: test\n")
    return run


class TmpCase(unittest.TestCase):
    def setUp(self):
        self.tmp = Path(tempfile.mkdtemp(prefix="metroloc-test-"))
        self.addCleanup(shutil.rmtree, self.tmp, True)

    def run_cmd(self, args, env_extra=None, **kw):
        env = dict(os.environ)
        env.update(env_extra or {})
        return subprocess.run([str(a) for a in args], capture_output=True, text=True, env=env, timeout=120, **kw)
