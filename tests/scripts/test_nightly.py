"""scripts/nightly.sh: stale stages as Slurm jobs on a single-node cluster brought up here (munged,
slurmctld, slurmd on 127.0.0.1, tests/scripts/slurm_cluster.py), and the same plan with --local.

Slurm, on short simulated runs and the real stages: a stage killed midway (scancel) cancels what
depends on it in its run only, leaves no output, and the next call finishes only what is missing; a
night of four runs with one truncated recording maps the other three and names the failed stage and
its error line, and once the recording is back the next night maps the fourth. --local, on the test
double of the stages: the plan, a run whose config is wrong, a missing stage binary."""
import os
import re
import shutil
import subprocess
import tempfile
import time
import unittest
from pathlib import Path

from common import BIN, SOURCE, TmpCase, fake_bin, make_run
from slurm_cluster import SlurmCluster, missing_programs

NIGHTLY = SOURCE / "scripts" / "nightly.sh"
SIM = BIN / "metroloc-simulate"
SIM_ARGS = ["--scenario", "demo", "--set", "duration_scale=0.3", "--set", "lidar.points_per_frame=4000",
            "--set", "camera.enabled=false", "--set", "vehicle.station_dwell_s=2", "--set", "vehicle.start_dwell_s=2",
            "--quiet", "--threads", "2"]
# Smaller maps: one format, a coarser voxel (the export's run time), on every stage's command line.
SHORT = ["--set", "export.formats=[las]", "--set", "export.voxel_leaf_m=0.05"]
SLURM_STAGES = ["ingest", "odometry", "refine", "export", "evaluate"]
# One CPU and a few hundred MB per job: two jobs at a time on the test node (2 CPUs, 2 GB).
NIGHT_CONFIG = "nightly:\n  final_stage: evaluate\n" + "".join(
    f"  {s}:\n    cpus: 1\n    mem: \"{'700M' if s == 'export' else '400M'}\"\n    time: \"{'4:00' if s == 'export' else '5:00'}\"\n"
    for s in SLURM_STAGES)
ROW = re.compile(r"^(\S+)\s+(ingest|odometry|refine|export|evaluate|report|plan)\s+(up to date|ran|FAILED|not run|not built|queued)\s*(.*)$")


def summary(stdout):
    """{(run, stage): (outcome, detail, [continuation lines])} from nightly.sh's summary."""
    rows, last = {}, None
    lines = stdout.splitlines()
    start = next(i for i, l in enumerate(lines) if l.startswith("== nightly summary"))
    for line in lines[start + 2:]:
        m = ROW.match(line)
        if m:
            last = (m.group(1), m.group(2))
            rows[last] = (m.group(3), m.group(4), [])
        elif line.strip() and last:
            rows[last][2].append(line.strip())
    return rows


def outcomes(rows, run):
    return [rows[(run, s)][0] for s in SLURM_STAGES if (run, s) in rows]


def manifests(run):
    return {s: (run / s / "manifest.json").stat().st_mtime_ns for s in SLURM_STAGES if (run / s / "manifest.json").exists()}


class NightlySlurm(TmpCase):
    @classmethod
    def setUpClass(cls):
        missing = missing_programs()
        if missing:
            raise RuntimeError(f"Slurm or munge missing: {' '.join(missing)}; run bash scripts/setup.sh")
        cls.cluster_dir = Path(tempfile.mkdtemp(prefix="metroloc-slurm-"))
        cls.cluster = SlurmCluster(cls.cluster_dir, cpus=2, memory_mb=2048)
        try:
            cls.cluster.start()
        except Exception:
            cls.cluster.stop()
            raise

    @classmethod
    def tearDownClass(cls):
        cls.cluster.stop()
        alive = [n for n, p in cls.cluster.procs.items() if p.poll() is None]
        shutil.rmtree(cls.cluster_dir, True)
        assert not alive, alive

    def setUp(self):
        super().setUp()
        self.night = self.tmp / "night.yaml"
        self.night.write_text(NIGHT_CONFIG)

    def simulate(self, name, seed):
        run = self.tmp / name
        r = self.run_cmd([SIM, "--seed", seed, "--run", run, *SIM_ARGS])
        self.assertEqual(r.returncode, 0, r.stderr)
        return run

    def args(self, *runs, extra=()):
        return [NIGHTLY, "--bin", BIN, "--poll", "0.5", "--config", self.night, *SHORT, *extra, *runs]

    def nightly(self, *runs, expect=0, extra=()):
        r = subprocess.run([str(a) for a in self.args(*runs, extra=extra)], capture_output=True, text=True,
                           env=self.cluster.env(), timeout=240)
        self.assertEqual(r.returncode, expect, r.stdout + r.stderr + self.cluster.logs())
        return summary(r.stdout), r

    def squeue(self, *args):
        r = subprocess.run(["squeue", "-h", "-o", "%i|%j|%T", *args], capture_output=True, text=True, env=self.cluster.env())
        return [l.split("|") for l in r.stdout.split()]

    def job(self, job_id):
        r = subprocess.run(["scontrol", "-o", "show", "job", job_id], capture_output=True, text=True, env=self.cluster.env())
        self.assertEqual(r.returncode, 0, r.stderr)
        return dict(f.split("=", 1) for f in r.stdout.split() if "=" in f)

    def test_killed_stage_is_finished_by_the_next_call(self):
        a, b = self.simulate("a", "31"), self.simulate("b", "32")
        p = subprocess.Popen([str(x) for x in self.args(a, b)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, env=self.cluster.env())
        # A second call meanwhile leaves a alone: its jobs are in the queue.
        end = time.monotonic() + 60
        while not any(name.startswith("a:") for _, name, _ in self.squeue()) and time.monotonic() < end:
            time.sleep(0.2)
        rows, r = self.nightly(a, expect=1)
        self.assertIn("queued", outcomes(rows, "a"), r.stdout)
        self.assertEqual(set(outcomes(rows, "a")) - {"queued", "up to date"}, set(), r.stdout)
        # Kill a's export midway: its job running and its output folder begun.
        killed, end = None, time.monotonic() + 150
        while killed is None and time.monotonic() < end and p.poll() is None:
            running = [j for j, name, state in self.squeue() if name == "a:export" and state == "RUNNING"]
            if running and (a / "export.tmp").is_dir():
                subprocess.run(["scancel", running[0]], env=self.cluster.env(), check=True)
                killed = running[0]
            time.sleep(0.2)
        out, err = p.communicate(timeout=200)
        self.assertIsNotNone(killed, "a's export never seen running\n" + out + err)
        self.assertEqual(p.returncode, 1, out + err)
        rows = summary(out)
        self.assertEqual(outcomes(rows, "a"), ["ran", "ran", "ran", "FAILED", "not run"], out)
        self.assertEqual(outcomes(rows, "b"), ["ran"] * 5, out)
        self.assertIn(f"job {killed} CANCELLED", rows[("a", "export")][1])
        self.assertRegex(rows[("a", "export")][2][0], rf"slurmstepd\S*: error: \*\*\* JOB {killed} .*CANCELLED")
        self.assertIn("cancelled: an upstream job failed", rows[("a", "evaluate")][1])
        self.assertFalse((a / "export").exists(), "a killed export left an export/")
        self.assertTrue((b / "export" / "manifest.json").exists())
        # The jobs: name, resources from the config, log in the run folder, chained with afterok.
        jobs = [(name, j) for j, name, _ in self.squeue("--states=all") if name[:2] in ("a:", "b:")]
        self.assertEqual(sorted(n for n, _ in jobs), sorted(f"{r}:{s}" for r in "ab" for s in SLURM_STAGES))  # each once
        ids = dict(jobs)
        j = self.job(killed)
        self.assertEqual((j["JobName"], j["TimeLimit"], j["NumCPUs"], j["MinMemoryNode"]), ("a:export", "00:04:00", "1", "700M"))
        self.assertEqual(j["StdOut"], str(a / "nightly" / "export.log"))
        self.assertEqual(j["Comment"], str(a))
        self.assertEqual(self.job(ids["a:evaluate"])["Reason"], "DependencyNeverSatisfied")
        self.assertIn(f"afterok:{killed}", self.job(ids["a:evaluate"])["Dependency"])
        self.assertEqual(self.job(ids["b:odometry"])["TimeLimit"], "00:05:00")
        self.assertTrue((a / "nightly" / "summary.txt").read_text().count("\n") >= 6)

        before = {r: manifests(r) for r in (a, b)}
        rows, r = self.nightly(a, b)
        self.assertEqual(outcomes(rows, "a"), ["up to date"] * 3 + ["ran", "ran"], r.stdout)
        self.assertEqual(outcomes(rows, "b"), ["up to date"] * 5, r.stdout)
        after = {r: manifests(r) for r in (a, b)}
        self.assertEqual(after[b], before[b])
        self.assertEqual({s: after[a][s] for s in before[a]}, before[a])  # ingest, odometry, refine untouched
        self.assertEqual(set(after[a]), set(SLURM_STAGES))
        self.assertFalse((a / "export.tmp").exists())
        # Nothing left to do.
        rows, r = self.nightly(a, b)
        self.assertEqual(outcomes(rows, "a") + outcomes(rows, "b"), ["up to date"] * 10, r.stdout)

    def test_a_night_of_four_with_a_truncated_recording(self):
        runs = [self.simulate(f"n{k}", str(40 + k)) for k in range(1, 5)]
        bag = runs[2] / "input" / "recording.bag"
        whole = bag.read_bytes()
        bag.write_bytes(whole[: len(whole) // 2])
        final = ["--set", "nightly.final_stage=export"]  # the maps
        rows, r = self.nightly(*runs, expect=1, extra=final)
        for run in ("n1", "n2", "n4"):
            self.assertEqual(outcomes(rows, run), ["ran"] * 4, r.stdout)
        self.assertEqual(outcomes(rows, "n3"), ["FAILED"] + ["not run"] * 3, r.stdout)
        outcome, detail, more = rows[("n3", "ingest")]
        self.assertRegex(detail, r"^job \d+ FAILED \(stage exit 3\), log " + re.escape(str(runs[2] / "nightly" / "ingest.log")) + "$")
        self.assertEqual(len(more), 1, r.stdout)
        self.assertRegex(more[0], r"^metroloc-ingest: error: \S+/n3/input/recording.bag: truncated at byte \d+")
        self.assertIn(": 12 ran, 1 FAILED, 3 not run", r.stdout.splitlines()[0])
        for k in (0, 1, 3):
            self.assertTrue((runs[k] / "export" / "manifest.json").exists())
        self.assertFalse((runs[2] / "ingest").exists())

        bag.write_bytes(whole)
        rows, r = self.nightly(*runs, extra=final)
        self.assertEqual(outcomes(rows, "n3"), ["ran"] * 4, r.stdout)
        for run in ("n1", "n2", "n4"):
            self.assertEqual(outcomes(rows, run), ["up to date"] * 4, r.stdout)
        for run in runs:
            self.assertTrue((run / "export" / "manifest.json").exists())
            self.assertTrue(list((run / "export" / "tiles").glob("*.las")), run)


class NightlyLocal(TmpCase):
    """--local on the stage double: the plan and the summary, no cluster."""

    def setUp(self):
        super().setUp()
        self.bin = fake_bin(self.tmp)
        (self.bin / "metroloc-report").unlink()  # a stage not built yet

    def nightly(self, *runs, expect=0, env=None):
        r = self.run_cmd([NIGHTLY, "--local", "--bin", self.bin, *runs], env)
        self.assertEqual(r.returncode, expect, r.stdout + r.stderr)
        return summary(r.stdout), r

    def test_plan_failures_and_resume(self):
        good, bad_config, no_input = make_run(self.tmp, "good"), make_run(self.tmp, "badcfg"), make_run(self.tmp, "noinput")
        (bad_config / "config.yaml").write_text("export:\n  voxel_leaf: 0.05\n")
        shutil.rmtree(no_input / "input")
        log = self.tmp / "ran.log"
        rows, r = self.nightly(good, bad_config, no_input, expect=1, env={"METROLOC_FAKE_LOG": str(log)})
        self.assertEqual(log.read_text().split(), SLURM_STAGES)  # the good run's, in order, here
        self.assertEqual(outcomes(rows, "good"), ["ran"] * 5, r.stdout)
        self.assertEqual(rows[("good", "report")][:2], ("not built", f"no {self.bin}/metroloc-report"))
        self.assertEqual(rows[("badcfg", "plan")][0], "FAILED")
        self.assertRegex(rows[("badcfg", "plan")][2][0], r"^metroloc-config: error: \S+/badcfg/config.yaml:2: unknown config key 'export.voxel_leaf'")
        self.assertEqual(outcomes(rows, "noinput"), ["FAILED"] + ["not run"] * 4, r.stdout)
        self.assertIn("input/ does not exist", rows[("noinput", "ingest")][2][0])
        self.assertTrue(rows[("noinput", "ingest")][1].startswith("exit 2 (stage exit 3), log "), r.stdout)
        self.assertTrue((good / "nightly" / "export.log").exists())

        # Fixed: only what was missing runs.
        (bad_config / "config.yaml").write_text("export:\n  voxel_leaf_m: 0.05\n")
        shutil.copytree(good / "input", no_input / "input")
        log.write_text("")
        rows, r = self.nightly(good, bad_config, no_input, env={"METROLOC_FAKE_LOG": str(log)})
        self.assertEqual(log.read_text().split(), SLURM_STAGES * 2)
        self.assertEqual(outcomes(rows, "good"), ["up to date"] * 5, r.stdout)
        # A stage of another section changed: export and what reads it.
        time.sleep(1.1)  # Make compares timestamps
        (good / "config.yaml").write_text("export:\n  voxel_leaf_m: 0.04\n")
        rows, r = self.nightly(good)
        self.assertEqual(outcomes(rows, "good"), ["up to date"] * 3 + ["ran", "ran"], r.stdout)

    def test_the_night_section_changes_no_stage(self):
        run = make_run(self.tmp)
        self.nightly(run)
        (run / "config.yaml").write_text("nightly:\n  export:\n    cpus: 1\n")
        rows, r = self.nightly(run)
        self.assertEqual(outcomes(rows, "run"), ["up to date"] * 5, r.stdout)
        rows, r = self.nightly(run, "--set", "nightly.final_stage=refine", "--set", "refine.outer_rounds=5")
        self.assertEqual([rows[("run", s)][0] for s in ("ingest", "odometry", "refine")], ["up to date", "up to date", "ran"])
        self.assertNotIn(("run", "export"), rows)


if __name__ == "__main__":
    unittest.main()
