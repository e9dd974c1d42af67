"""scripts/paper_tables.py on made-up run folders: the means and spreads over the seeds, a missing
seed counted as missing (never filled in), the comparison with the paper (better, short) and the
notes file put in."""
import json
import subprocess
import unittest
from pathlib import Path

from common import SOURCE, TmpCase

SCRIPT = SOURCE / "scripts" / "paper_tables.py"


def write(path: Path, doc):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(doc))


def make_mode(run: Path, ate_m, refined_m, cpu_s, frames=10, lio_ms=30.0, vio=False, fused_ms=None):
    """One mode's run folder as paper-tables.sh leaves it: evaluate, odometry and refine outputs."""
    ape = lambda rmse: {"ape": {"rmse": rmse, "rotation_deg": {"rmse": 0.1}}}
    write(run / "evaluate" / "report.json", {"trajectories": {
        "odometry_frames": {"against_truth": {"se3_aligned": ape(ate_m)}},
        "refine": {"against_truth": {"georeferenced": ape(refined_m)}} if refined_m is not None else {}}})
    t = [float(i) * 0.1 for i in range(frames)]
    cols = {"t_s": [] if vio else t}
    if not vio:
        cols.update({k: [lio_ms / 5] * frames for k in ("time_deskew_ms", "time_features_ms", "time_match_ms", "time_solve_ms")})
        cols["time_total_ms"] = [lio_ms] * frames
    if fused_ms is not None:
        cols["fused_time_ms"] = fused_ms
    write(run / "odometry" / "diagnostics.json", {"columns": cols})
    if vio:
        write(run / "odometry" / "vio_diagnostics.json", {"columns": {"t_s": t, "time_total_ms": [25.0] * frames}})
    write(run / "odometry" / "manifest.json", {"cpu_s": cpu_s, "tool": {"git_revision": "abc123"}})
    if refined_m is not None:
        write(run / "refine" / "manifest.json", {"wall_s": 60.0})
    else:
        (run / "refine.stderr").write_text("metroloc-refine: error: no LiDAR features\n")


class PaperTables(TmpCase):
    def tables(self, runs: Path, notes: Path, extra=(), commands=None):
        out = self.tmp / "RESULTS.md"
        r = subprocess.run(["/usr/bin/python3", SCRIPT, "--runs", runs, "--seeds", "1 2 3", "--presets", "exp1-crossover-station",
                            "--modes", "lio vio fused", "--commands", commands or self.tmp / "none.log", "--out", out,
                            "--notes", notes, *extra],
                           capture_output=True, text=True, timeout=60)
        self.assertEqual(r.returncode, 0, r.stderr)
        return out.read_text()

    def test_means_missing_seeds_and_the_comparison(self):
        runs = self.tmp / "runs"
        # LIO on three seeds; VIO on two (seed 3 failed), no refinement after VIO.
        for seed, ate in ((1, 0.1), (2, 0.2), (3, 0.3)):
            make_mode(runs / f"exp1-crossover-station-{seed}" / "lio", ate, ate / 2, cpu_s=0.3)
        for seed, ate in ((1, 2.0), (2, 1.0)):
            make_mode(runs / f"exp1-crossover-station-{seed}" / "vio", ate, None, cpu_s=0.4, vio=True)
        # Fused on three seeds: the IMU odometry update is each run's median (one frame paused for
        # 1e5 ms changes nothing), then the mean over the seeds.
        for seed, med in ((1, 2.0), (2, 3.0), (3, 4.0)):
            make_mode(runs / f"exp1-crossover-station-{seed}" / "fused", 0.1, 0.05, cpu_s=0.5,
                      fused_ms=[med - 1] * 4 + [med] * 2 + [med + 1] * 3 + [1e5])
        (runs / "exp1-crossover-station-3" / "vio").mkdir(parents=True)
        (runs / "exp1-crossover-station-3" / "vio" / "odometry.stderr").write_text("metroloc-odometry: error: boom\n")
        notes = self.tmp / "notes.md"
        notes.write_text("## Why the shortfalls\n\nA note.\n")
        md = self.tables(runs, notes)
        # Mean ± sample standard deviation over the seeds that completed.
        self.assertIn("| exp1-crossover-station | MetroLIO | 0.200 ± 0.100 (n=3) |", md)
        self.assertIn("| exp1-crossover-station | MetroVIO | 1.500 ± 0.707 (n=2) |", md)
        self.assertIn("0.100 ± 0.050 (n=3)", md)  # refined, after LIO
        # CPU per LiDAR frame (0.3 s over 10 frames) and per image in vio mode (0.4 s over 10).
        self.assertIn("30.0 ± 0.0 (n=3)", md)
        self.assertIn("40.0 ± 0.0 (n=2)", md)
        # Against the paper (MetroLIO 0.58 m, MetroVIO 1.74 m on exp1): better; short on the worst seed.
        self.assertIn("MetroLIO: ATE 0.200 m (worst seed 0.300 m) against the paper's 0.58 m: better than the paper.", md)
        self.assertIn("MetroVIO: ATE 1.500 m (worst seed 2.000 m) against the paper's 1.74 m: short of the paper on its worst seed.", md)
        self.assertIn("MetroVIO: 40.0 ms of CPU an image against the paper's 19-21 ms: **slower than the paper**.", md)
        self.assertIn("MetroLIO: 30.0 ms of CPU a LiDAR frame against the paper's 32-37 ms: within or below the paper's range.", md)
        # The failed seed is named with its error, the refinement after VIO explained.
        self.assertIn("seed 3: metroloc-odometry: error: boom", md)
        self.assertIn("none in the MetroVIO rows, as VIO alone makes no LiDAR features", md)
        self.assertNotIn("seed 1, refine", md)  # VIO is not refined: said once, not per seed
        # The IMU odometry update: medians 2, 3, 4 ms, their mean and spread, against IMUODOM's 0.5 ms.
        self.assertIn("| 3.00 ± 1.00 (n=3) | 0.5 |", md)
        self.assertIn("MetroLoc: IMU odometry update 3.00 ms (median a frame) against the paper's 0.5 ms: **slower than the paper**.", md)
        self.assertIn("A note.", md)
        self.assertIn("abc123", md)

    def test_records_outlive_the_runs(self):
        """With --records, every run's figures are kept; with the run folders deleted, the same
        tables come from the records, and a seed run later joins them."""
        runs, records = self.tmp / "runs", self.tmp / "records"
        for seed, ate in ((1, 0.1), (2, 0.2)):
            make_mode(runs / f"exp1-crossover-station-{seed}" / "lio", ate, ate / 2, cpu_s=0.3)
        (runs / "exp1-crossover-station-2" / "fused").mkdir(parents=True)
        (runs / "exp1-crossover-station-2" / "fused" / "odometry.stderr").write_text("metroloc-odometry: error: boom\n")
        log = self.tmp / "commands.log"
        log.write_text(f"# 2026-12-21T00:00:00Z scripts/paper-tables.sh\n"
                       f"metroloc-simulate --scenario exp1-crossover-station --seed 1 --run {runs}/exp1-crossover-station-1 --quiet\n"
                       f"metroloc-odometry --run {runs}/exp1-crossover-station-1/lio --quiet --set odometry.mode=lio\n"
                       f"metroloc-odometry --run {runs}/exp1-crossover-station-2/lio --quiet --set odometry.mode=lio\n")
        notes = self.tmp / "notes.md"
        notes.write_text("")
        tables = lambda md: md[md.index("## Table II"):md.index("## Commands")]
        first = self.tables(runs, notes, ("--records", records), commands=log)
        self.assertIn("| exp1-crossover-station | MetroLIO | 0.150 ± 0.071 (n=2) |", first)
        # One record a run folder there was: two LIO runs and the failed fused one, not the runs never made.
        self.assertEqual(sorted(p.name for p in records.iterdir()),
                         ["exp1-crossover-station-1-lio.json", "exp1-crossover-station-2-fused.json", "exp1-crossover-station-2-lio.json"])
        rec = json.loads((records / "exp1-crossover-station-1-lio.json").read_text())
        self.assertEqual(rec["ate_m"], 0.1)
        self.assertEqual(rec["revisions"], ["abc123"])
        self.assertEqual(len(rec["commands"]), 2)  # the seed's simulation and its own odometry, not seed 2's
        self.assertIn("boom", json.loads((records / "exp1-crossover-station-2-fused.json").read_text())["error"])
        # The runs deleted: the same tables, from the records, and their commands.
        import shutil
        shutil.rmtree(runs)
        runs.mkdir()
        second = self.tables(runs, notes, ("--records", records), commands=self.tmp / "none.log")
        self.assertEqual(tables(second), tables(first))
        self.assertIn(f"--run {runs}/exp1-crossover-station-2/lio", second[second.index("## Commands"):])
        self.assertIn("abc123", second)
        # A third seed run in another session joins the kept two.
        make_mode(runs / "exp1-crossover-station-3" / "lio", 0.3, 0.15, cpu_s=0.3)
        third = self.tables(runs, notes, ("--records", records))
        self.assertIn("| exp1-crossover-station | MetroLIO | 0.200 ± 0.100 (n=3) |", third)
        # Without --records nothing is kept and the gone runs are missing.
        alone = self.tables(runs, notes)
        self.assertIn("| exp1-crossover-station | MetroLIO | 0.300 (n=1) |", alone)

    def test_script_takes_relative_paths_from_the_callers_directory(self):
        # Every seed pruned: paper-tables.sh runs no stage and only writes the tables, from a
        # directory outside the source tree, with relative --runs and --out.
        runs = self.tmp / "work" / "runs"
        for seed in (1, 2, 3):
            make_mode(runs / f"exp1-crossover-station-{seed}" / "lio", 0.1 * seed, 0.05, cpu_s=0.3)
            (runs / f"exp1-crossover-station-{seed}" / "pruned").write_text("x\n")
        r = subprocess.run(["bash", SOURCE / "scripts" / "paper-tables.sh", "--no-build", "--runs", "runs", "--out",
                            "out/RESULTS.md", "--seeds", "1 2 3", "--presets", "exp1-crossover-station", "--modes", "lio"],
                           cwd=self.tmp / "work", capture_output=True, text=True, timeout=60)
        self.assertEqual(r.returncode, 0, r.stderr)
        md = (self.tmp / "work" / "out" / "RESULTS.md").read_text()
        self.assertIn("| exp1-crossover-station | MetroLIO | 0.200 ± 0.100 (n=3) |", md)
        self.assertTrue((runs / "commands.log").is_file())
        self.assertFalse((SOURCE / "runs" / "out").exists())
        # The records beside the tables by default.
        self.assertEqual(len(list((self.tmp / "work" / "out" / "results").glob("exp1-crossover-station-*-lio.json"))), 3)


if __name__ == "__main__":
    unittest.main()
