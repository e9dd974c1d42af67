"""metroloc-odometry (LIO, VIO and fused) on short simulated runs: accuracy against the truth, the
outputs and their schemas, and the errors. The runs are a shortened, lighter demo (the same
noise, scene and motion model; fewer LiDAR points), so the accuracy bound is the exp1 target's
drift rate (LIO 0.30 m, VIO 1.0 m over 420 m) applied to the run's length, not a looser number."""
import bisect
import json
import math
import shutil
import unittest

import jsonschema

from common import BIN, SOURCE, TmpCase

SIM = BIN / "metroloc-simulate"
INGEST = BIN / "metroloc-ingest"
ODOMETRY = BIN / "metroloc-odometry"
EVALUATE = BIN / "metroloc-evaluate"
SHORT = ["--set", "duration_scale=0.6", "--set", "lidar.points_per_frame=20000", "--set", "camera.enabled=false",
         "--quiet", "--threads", "2"]
SEEDS = (201, 202, 203)
TARGET_DRIFT = 0.30 / 420.0  # issue 5: LIO ATE on exp1-crossover-station, per metre of line
VIO_TARGET_DRIFT = 1.0 / 420.0  # issue 8: VIO ATE on exp1-crossover-station, per metre of line
VIO_SEED = 211
FUSED_SEED = 221


def validator(name):
    schema = json.loads((SOURCE / "output_schema" / name).read_text())
    return jsonschema.Draft202012Validator(schema)


class Odometry(TmpCase):
    @classmethod
    def setUpClass(cls):
        cls.runs = {}

    def make_run(self, seed):
        run = self.tmp / f"run{seed}"
        for cmd in ([SIM, "--scenario", "demo", "--seed", str(seed), "--run", run, *SHORT],
                    [INGEST, "--run", run, "--quiet", "--threads", "2"],
                    [ODOMETRY, "--run", run, "--quiet", "--threads", "2"],
                    [EVALUATE, "--run", run, "--quiet", "--threads", "2"]):
            r = self.run_cmd(cmd)
            self.assertEqual(r.returncode, 0, f"{cmd[0].name}: {r.stderr}")
        return run

    def test_lio_accuracy_on_three_seeds(self):
        results = []
        for seed in SEEDS:
            run = self.make_run(seed)
            with self.subTest(seed=seed):
                rep = json.loads((run / "evaluate" / "report.json").read_text())
                frames = rep["trajectories"]["odometry_frames"]
                ate = frames["against_truth"]["se3_aligned"]["ape"]["rmse"]
                length = frames["path_length_m"]
                bound = TARGET_DRIFT * length
                results.append((seed, ate, bound))
                self.assertLess(ate, bound, f"seed {seed}: ATE {ate:.3f} m over {length:.0f} m")
                # No frame lost: a state for every LiDAR frame, every frame matched with the map once it has one.
                diag = json.loads((run / "odometry" / "diagnostics.json").read_text())
                n = diag["frames"]
                lidar_frames = json.loads((run / "ingest" / "manifest.json").read_text())["counts"]["lidar_frames"]
                self.assertGreaterEqual(n, lidar_frames - 1)
                self.assertEqual(sum(1 for m in diag["columns"]["plane_matches"][20:] if m == 0), 0)
                # Rails: both found in at least 95 % of the frames, and what is called rail is rail.
                rails = rep["rail_extraction"]
                self.assertGreaterEqual(rails["both_rails_share"], 0.95)
                self.assertGreaterEqual(rails["precision"], 0.95)
                # The trajectory is georeferenced: unaligned, it is within a few decimetres of the truth.
                self.assertLess(frames["against_truth"]["georeferenced"]["ape"]["rmse"], 1.0)
                validator("odometry_georef.schema.json").validate(json.loads((run / "odometry" / "georef.json").read_text()))
                validator("odometry_diagnostics.schema.json").validate(diag)
                cols = diag["columns"]
                self.assertTrue(all(len(v) == n for v in cols.values()))
                tum = [l for l in (run / "odometry" / "frames.tum").read_text().splitlines() if not l.startswith("#")]
                self.assertEqual(len(tum), n)
        print("\nLIO ATE (SE(3)) per seed: " + ", ".join(f"{s}: {a:.3f} m (bound {b:.3f})" for s, a, b in results))

    def test_vio_accuracy_and_outputs(self):
        """VIO mode on one short demo run with its camera (640 x 360): every image a state, the
        LIO mode's outputs plus vio_diagnostics.json, and the accuracy bound."""
        run = self.tmp / "vio"
        sim = [SIM, "--scenario", "demo", "--seed", str(VIO_SEED), "--run", run,
               "--set", "duration_scale=0.6", "--set", "lidar.points_per_frame=20000", "--quiet", "--threads", "2"]
        for cmd in (sim,
                    [INGEST, "--run", run, "--quiet", "--threads", "2"],
                    [ODOMETRY, "--run", run, "--quiet", "--threads", "1", "--set", "odometry.mode=vio"],
                    [EVALUATE, "--run", run, "--quiet", "--threads", "2"]):
            r = self.run_cmd(cmd)
            self.assertEqual(r.returncode, 0, f"{cmd[0].name}: {r.stderr}")
        rep = json.loads((run / "evaluate" / "report.json").read_text())
        frames = rep["trajectories"]["odometry_frames"]
        ate = frames["against_truth"]["se3_aligned"]["ape"]["rmse"]
        length = frames["path_length_m"]
        bound = VIO_TARGET_DRIFT * length
        print(f"\nVIO ATE (SE(3)) seed {VIO_SEED}: {ate:.3f} m over {length:.0f} m (bound {bound:.3f})")
        self.assertLess(ate, bound)
        vio = json.loads((run / "odometry" / "vio_diagnostics.json").read_text())
        validator("odometry_vio_diagnostics.schema.json").validate(vio)
        n = vio["frames"]
        cols = vio["columns"]
        self.assertTrue(all(len(v) == n for v in cols.values()))
        images = json.loads((run / "ingest" / "manifest.json").read_text())["counts"]["camera_images"]
        self.assertGreaterEqual(n, images - 2)
        tum = [l for l in (run / "odometry" / "frames.tum").read_text().splitlines() if not l.startswith("#")]
        self.assertEqual(len(tum), n)
        # Visual constraints almost everywhere, and LiDAR depth for many of the features.
        self.assertGreaterEqual(sum(cols["visually_constrained"]) / n, 0.95)
        self.assertGreater(sorted(cols["features_lidar_depth"])[n // 2], 20)
        # The LIO mode's files are there and valid (no LiDAR frames in them).
        validator("odometry_diagnostics.schema.json").validate(json.loads((run / "odometry" / "diagnostics.json").read_text()))
        validator("odometry_georef.schema.json").validate(json.loads((run / "odometry" / "georef.json").read_text()))
        for f in ("trajectory.tum", "rail_points.bin", "features.bin"):
            self.assertTrue((run / "odometry" / f).exists(), f)
        # A bad VIO key is a usage error naming it.
        r = self.run_cmd([ODOMETRY, "--run", run, "--quiet", "--set", "odometry.mode=vio",
                          "--set", "odometry.vio.pixel_sigma_px=0"])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("odometry.vio.pixel_sigma_px", r.stderr)
        # With line features (off by default): lines are tracked and used, the diagnostics say so,
        # and the accuracy bound still holds.
        r = self.run_cmd([ODOMETRY, "--run", run, "--quiet", "--threads", "1", "--set", "odometry.mode=vio",
                          "--set", "odometry.vio.lines.enabled=true"])
        self.assertEqual(r.returncode, 0, r.stderr)
        r = self.run_cmd([EVALUATE, "--run", run, "--quiet", "--threads", "2"])
        self.assertEqual(r.returncode, 0, r.stderr)
        rep = json.loads((run / "evaluate" / "report.json").read_text())
        ate_lines = rep["trajectories"]["odometry_frames"]["against_truth"]["se3_aligned"]["ape"]["rmse"]
        print(f"VIO with lines ATE (SE(3)) seed {VIO_SEED}: {ate_lines:.3f} m (bound {bound:.3f})")
        self.assertLess(ate_lines, bound)
        vio = json.loads((run / "odometry" / "vio_diagnostics.json").read_text())
        validator("odometry_vio_diagnostics.schema.json").validate(vio)
        cols = vio["columns"]
        n = vio["frames"]
        self.assertGreater(sorted(cols["lines_tracked"])[n // 2], 5)
        self.assertGreater(sorted(cols["lines_used"])[n // 2], 0)
        self.assertLess(sorted(cols["line_residual_rms_px"])[n // 2], 1.5)

    def mode_ate(self, run, mode):
        """metroloc-odometry in `mode` on `run`; its frames.tum's SE(3)-aligned ATE against the truth."""
        r = self.run_cmd([ODOMETRY, "--run", run, "--quiet", "--threads", "1", "--set", f"odometry.mode={mode}"])
        self.assertEqual(r.returncode, 0, f"{mode}: {r.stderr}")
        est = run / f"frames_{mode}.tum"
        shutil.copy(run / "odometry" / "frames.tum", est)
        r = self.run_cmd([EVALUATE, "--est", est, "--ref", run / "truth" / "trajectory.tum", "--align", "se3"])
        self.assertEqual(r.returncode, 0, r.stderr)
        return json.loads(r.stdout)["ape"]["rmse"]

    def camera_run(self, name, seed, extra=()):
        run = self.tmp / name
        for cmd in ([SIM, "--scenario", "demo", "--seed", str(seed), "--run", run, "--set", "duration_scale=0.6",
                     "--set", "lidar.points_per_frame=20000", *extra, "--quiet", "--threads", "2"],
                    [INGEST, "--run", run, "--quiet", "--threads", "2"]):
            r = self.run_cmd(cmd)
            self.assertEqual(r.returncode, 0, f"{cmd[0].name}: {r.stderr}")
        return run

    def test_fused_beats_the_worse_and_outlives_the_camera(self):
        """Fused mode (issue 8): on a short demo run with its camera, more accurate than the worse of
        LIO and VIO alone; on one whose camera stops halfway, a state for every LiDAR frame all the
        same, and the stretch without the VIO reported."""
        run = self.camera_run("fused", FUSED_SEED)
        ates = {m: self.mode_ate(run, m) for m in ("lio", "vio", "fused")}
        print("\nATE (SE(3)) seed %d: lio %.3f m, vio %.3f m, fused %.3f m" % (FUSED_SEED, ates["lio"], ates["vio"], ates["fused"]))
        self.assertLess(ates["fused"], max(ates["lio"], ates["vio"]))
        diag = json.loads((run / "odometry" / "diagnostics.json").read_text())
        validator("odometry_diagnostics.schema.json").validate(diag)
        validator("odometry_vio_diagnostics.schema.json").validate(json.loads((run / "odometry" / "vio_diagnostics.json").read_text()))
        n = diag["frames"]
        self.assertTrue(all(len(v) == n for v in diag["columns"].values()))
        sensors = diag["columns"]["fused_sensors"]
        self.assertGreaterEqual(sensors.count("imu+lio+vio") / n, 0.8)
        # Standstill (odometry.fused.standstill): the demo stands still at its start, its station
        # and its end (a third of its frames); a zero-motion constraint only where the truth stands.
        truth_t, truth_p = [], []
        for l in (run / "truth" / "trajectory.tum").read_text().splitlines():
            if l and not l.startswith("#"):
                f = l.split()
                truth_t.append(float(f[0])), truth_p.append([float(x) for x in f[1:4]])
        def truth_speed(t):
            i = min(max(bisect.bisect_left(truth_t, t), 1), len(truth_t) - 1)
            return math.dist(truth_p[i], truth_p[i - 1]) / (truth_t[i] - truth_t[i - 1])
        still = [t for t, s in zip(diag["columns"]["t_s"], diag["columns"]["fused_standstill"]) if s]
        self.assertGreater(len(still) / n, 0.2)
        self.assertLess(len(still) / n, 0.45)
        self.assertLess(max(truth_speed(t) for t in still), 0.01)
        manifest = json.loads((run / "odometry" / "manifest.json").read_text())
        self.assertEqual(manifest["counts"]["frames_standstill"], len(still))
        # Repeatable whatever the heap's layout: with one malloc arena the image thread's
        # allocations interleave with the estimators', which moved the VIO's landmarks and (through
        # an address-sorted Ceres ordering) its rounding before commit 6796935.
        fused = (run / "frames_fused.tum").read_bytes()
        r = self.run_cmd([ODOMETRY, "--run", run, "--quiet", "--threads", "1", "--set", "odometry.mode=fused"],
                         env_extra={"GLIBC_TUNABLES": "glibc.malloc.arena_max=1"})
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual((run / "odometry" / "frames.tum").read_bytes(), fused, "fused odometry not repeatable")
        # lio_frames.tum: the LIO's own poses inside the fused run. Fed the fusion's prediction (the
        # default) they differ from the LIO alone's; without that feedback they are the lio mode's
        # frames.tum, bit for bit.
        lio_alone = (run / "frames_lio.tum").read_bytes()
        self.assertNotEqual((run / "odometry" / "lio_frames.tum").read_bytes(), lio_alone)
        r = self.run_cmd([ODOMETRY, "--run", run, "--quiet", "--threads", "1", "--set", "odometry.mode=fused",
                          "--set", "odometry.fused.feedback_scale_lio=0"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual((run / "odometry" / "lio_frames.tum").read_bytes(), lio_alone,
                         "without its feedback the LIO inside the fused run is not the LIO alone")
        # A fused setting out of range is a usage error naming it (checked once the inputs are
        # read), and the odometry already there is left as it was.
        before = (run / "odometry" / "frames.tum").read_bytes()
        for key, bad in (("initial_trust_region", "0"), ("initial_trust_region", "-1"),
                         ("initial_trust_region", "nan"), ("vio_gate_chi2", "-1"), ("vio_gate_chi2", "nan"),
                         ("vio_restart_after", "-1"), ("feedback_scale_lio", "2"), ("feedback_scale_vio", "-0.5"),
                         ("standstill_sigma_m", "0"), ("standstill_velocity_sigma_m_s", "-1"),
                         ("standstill_wheel_speed_m_s", "0"), ("standstill_imu_variance_ratio", "nan"),
                         ("hold_gauge", "maybe"), ("lio_relative_model", "exact")):
            r = self.run_cmd([ODOMETRY, "--run", run, "--quiet", "--set", "odometry.mode=fused",
                              "--set", f"odometry.fused.{key}={bad}"])
            self.assertEqual(r.returncode, 2, f"{key}={bad}: {r.stderr}")
            self.assertIn(f"odometry.fused.{key}", r.stderr)
            self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
        self.assertEqual((run / "odometry" / "frames.tum").read_bytes(), before)

        # The camera stops halfway (trajectory time; the truth's first stamp is the run's start).
        truth = [l.split() for l in (run / "truth" / "trajectory.tum").read_text().splitlines() if l and not l.startswith("#")]
        t0, t1 = float(truth[0][0]), float(truth[-1][0])
        stop = 0.5 * (t1 - t0)
        cut = self.camera_run("camera_stops", FUSED_SEED + 1, ("--set", f"camera.stop_s={stop:.1f}"))
        lio = self.mode_ate(cut, "lio")
        ate = self.mode_ate(cut, "fused")
        diag = json.loads((cut / "odometry" / "diagnostics.json").read_text())
        validator("odometry_diagnostics.schema.json").validate(diag)
        n = diag["frames"]
        lidar_frames = json.loads((cut / "ingest" / "manifest.json").read_text())["counts"]["lidar_frames"]
        self.assertGreaterEqual(n, lidar_frames - 1)
        tum = [l for l in (cut / "odometry" / "frames.tum").read_text().splitlines() if not l.startswith("#")]
        self.assertEqual(len(tum), n)
        t = diag["columns"]["t_s"]
        gaps = diag["fused_gaps"]["vio"]
        self.assertTrue(gaps, "no VIO gap reported")
        last = gaps[-1]
        self.assertEqual(last[1], t[-1])  # the gap runs to the end
        self.assertLess(abs(last[0] - (t[0] + stop)), 2.0)  # and starts where the camera stopped
        after = [s for s, x in zip(diag["columns"]["fused_sensors"], t) if x > last[0]]
        self.assertTrue(all("vio" not in s for s in after))
        self.assertGreaterEqual(sum("lio" in s for s in after) / len(after), 0.9)
        xyz = [[float(v) for v in l.split()[1:4]] for l in (cut / "truth" / "trajectory.tum").read_text().splitlines()
               if l and not l.startswith("#")]
        length = sum(sum((a - b) ** 2 for a, b in zip(p, q)) ** 0.5 for p, q in zip(xyz, xyz[1:]))
        print("camera stopping at %.1f s: fused ATE %.3f m, lio %.3f m, over %.0f m" % (stop, ate, lio, length))
        # Without the camera for half the run it is still an odometry: within the VIO's drift bound.
        self.assertLess(ate, VIO_TARGET_DRIFT * length)

    def test_errors(self):
        run = self.tmp / "empty"
        (run / "input").mkdir(parents=True)
        r = self.run_cmd([ODOMETRY, "--run", run, "--quiet"])
        self.assertEqual(r.returncode, 3, r.stderr)
        self.assertIn("ingest", r.stderr)
        r = self.run_cmd([ODOMETRY, "--run", run, "--quiet", "--set", "odometry.window_frame=3"])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("odometry.window_frame", r.stderr)
        r = self.run_cmd([ODOMETRY, "--run", run, "--quiet", "--set", "odometry.mode=lvi"])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("odometry.mode", r.stderr)
        self.assertFalse((run / "odometry").exists())


if __name__ == "__main__":
    unittest.main()
