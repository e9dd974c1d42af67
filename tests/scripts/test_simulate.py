"""metroloc-simulate on the command line: presets, scenario errors, determinism, truth files."""
import hashlib
import json
import unittest

import jsonschema

from common import BIN, BUILD, SOURCE, TmpCase

SIM = BIN / "metroloc-simulate"
INGEST = BIN / "metroloc-ingest"
CHECK = BUILD / "tests" / "bin" / "sim_surface_check"
# Small and fast, but every sensor on: these are settings tests and operators rely on.
FAST = ["--set", "duration_scale=0.3", "--set", "lidar.points_per_frame=10000", "--set", "camera.width=192",
        "--set", "camera.height=108", "--set", "vehicle.station_dwell_s=2", "--set", "vehicle.start_dwell_s=2",
        "--quiet", "--threads", "2"]


def sha(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


class Simulate(TmpCase):
    def simulate(self, *args, expect=0):
        r = self.run_cmd([SIM, *args])
        self.assertEqual(r.returncode, expect, r.stderr)
        return r

    def test_lists_the_presets(self):
        r = self.simulate("--list")
        self.assertEqual(r.stdout.split(), ["demo", "exp1-crossover-station", "exp2-structured-tunnel", "exp3-long-run"])

    def test_scenario_errors_exit_2_and_write_nothing(self):
        out = self.tmp / "run"
        for args, needle in ((["--scenario", "nope"], "no preset 'nope'"),
                             (["--scenario", "demo", "--set", "lidar.points=5"], "lidar.points"),
                             (["--scenario", "demo", "--set", "vehicle.cruise_speed_kmh=fast"], "vehicle.cruise_speed_kmh"),
                             (["--scenario", "demo", "--set", "sections=[{kind: station, length_m: 100}]"], "60 m outdoors"),
                             (["--scenario", "demo", "--set", "sections=[{kind: outdoor, length_m: 100, colour: red}]"],
                              "sections[0]: unknown key 'colour'"),
                             (["--scenario", "demo", "--set", "line.horizontal=[{type: arc, length_m: 10}]"], "radius")):
            with self.subTest(args=args):
                r = self.simulate(*args, "--out", out, expect=2)
                self.assertIn(needle, r.stderr)
                self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
                self.assertFalse(out.exists() and any(out.iterdir()), "something was written")

    def test_preset_lengths_and_outdoor_start(self):
        want = {"demo": (280, 340), "exp1-crossover-station": (400, 440), "exp2-structured-tunnel": (790, 830),
                "exp3-long-run": (5100, 5300)}
        for preset, (lo, hi) in want.items():
            with self.subTest(preset=preset):
                out = self.tmp / preset
                # Only the line and the motion matter here: no LiDAR, camera or long dwell.
                self.simulate("--scenario", preset, "--out", out, "--quiet", "--set", "lidar.enabled=false",
                              "--set", "camera.enabled=false", "--set", "vehicle.station_dwell_s=1")
                s = json.loads((out / "truth" / "summary.json").read_text())
                self.assertTrue(lo <= s["length_m"] <= hi, s["length_m"])
                self.assertEqual(s["sections"][0]["kind"], "outdoor")
                self.assertGreaterEqual(s["sections"][0]["end_m"], 60.0)
                self.assertGreater(s["counts"]["gnss"], 50)  # RTK at the start
                speed_kmh = s["max_speed_mps"] * 3.6
                self.assertTrue(15 <= speed_kmh <= 45, speed_kmh)

    def test_same_seed_same_bytes_other_seed_other_bytes(self):
        a, b, c = self.tmp / "a", self.tmp / "b", self.tmp / "c"
        self.simulate("--scenario", "demo", "--out", a, "--seed", "5", *FAST)
        self.simulate("--scenario", "demo", "--out", b, "--seed", "5", *FAST[:-2], "--threads", "1")
        self.simulate("--scenario", "demo", "--out", c, "--seed", "6", *FAST)
        self.assertEqual(sha(a / "input" / "recording.bag"), sha(b / "input" / "recording.bag"))
        self.assertEqual(sha(a / "truth" / "trajectory.tum"), sha(b / "truth" / "trajectory.tum"))
        self.assertNotEqual(sha(a / "input" / "recording.bag"), sha(c / "input" / "recording.bag"))

    def test_truth_files_agree_with_the_recording(self):
        out = self.tmp / "run"
        self.simulate("--scenario", "demo", "--out", out, *FAST)
        s = json.loads((out / "truth" / "summary.json").read_text())
        rows = [l for l in (out / "truth" / "trajectory.tum").read_text().splitlines() if not l.startswith("#")]
        self.assertEqual(len(rows), s["counts"]["imu"])
        t = [float(r.split()[0]) for r in rows]
        dt = [b - a for a, b in zip(t, t[1:])]
        self.assertAlmostEqual(min(dt), 0.005, places=6)
        self.assertAlmostEqual(max(dt), 0.005, places=6)
        origin = json.loads((out / "truth" / "origin.json").read_text())
        self.assertEqual(set(origin) >= {"lat_deg", "lon_deg", "h_m"}, True)
        for doc, name in ((origin, "truth_origin"), (s, "truth_summary"),
                          (json.loads((out / "input" / "manifest.json").read_text()), "manifest")):
            schema = json.loads((SOURCE / "output_schema" / f"{name}.schema.json").read_text())
            jsonschema.Draft202012Validator(schema).validate(doc)
        m = json.loads((out / "input" / "manifest.json").read_text())
        self.assertEqual(m["stage"], "simulate")
        self.assertEqual({o["path"] for o in m["outputs"]}, {"recording.bag", "rig.yaml"})
        self.assertGreater(s["counts"]["lidar_frames"], 0)
        self.assertGreater(s["counts"]["images"], 0)
        # Labels: one record per LiDAR frame.
        data = (out / "truth" / "lidar_labels.bin").read_bytes()
        frames, pos = 0, 0
        while pos < len(data):
            n = int.from_bytes(data[pos + 8:pos + 12], "little")
            pos += 12 + n
            frames += 1
        self.assertEqual(pos, len(data))
        self.assertEqual(frames, s["counts"]["lidar_frames"])

    def test_settings_valid_for_every_preset(self):
        sets = ["lidar.points_per_frame=20000", "lidar.range_noise_m=0.03", "imu.rate_hz=400", "camera.enabled=false",
                "camera.width=640", "camera.height=360", "vehicle.cruise_speed_kmh=35",
                "scene.tunnel_inner_diameter_m=5.5", "line.min_curve_radius_m=350", "duration_scale=0.2"]
        for preset in ["demo", "exp1-crossover-station", "exp2-structured-tunnel", "exp3-long-run"]:
            with self.subTest(preset=preset):
                args = ["--scenario", preset, "--out", self.tmp / preset, "--quiet", "--set", "lidar.enabled=false"]
                for s in sets:
                    args += ["--set", s]
                if preset == "exp3-long-run":
                    args[args.index("duration_scale=0.2")] = "duration_scale=0.05"
                self.simulate(*args)
                rig = (self.tmp / preset / "input" / "rig.yaml").read_text()
                self.assertIn("rate_hz: 400", rig)


class RoundTrip(TmpCase):
    """Simulate, ingest, and measure what came back against the truth."""

    def roundtrip(self, seed, *extra):
        out = self.tmp / f"run{seed}"
        r = self.run_cmd([SIM, "--scenario", "demo", "--out", out, "--seed", seed, *FAST, *extra])
        self.assertEqual(r.returncode, 0, r.stderr)
        r = self.run_cmd([INGEST, "--run", out, "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        r = self.run_cmd([CHECK, out, "4", "5"])
        self.assertEqual(r.returncode, 0, r.stderr)
        return out, json.loads(r.stdout), json.loads((out / "truth" / "summary.json").read_text())

    def test_counts_stamps_and_points_match_the_truth(self):
        for seed in (3, 11):
            with self.subTest(seed=seed):
                out, c, s = self.roundtrip(seed)
                self.assertEqual(c["imu_samples"], s["counts"]["imu"])
                self.assertEqual(c["truth_poses"], s["counts"]["imu"])
                self.assertLess(c["imu_max_stamp_diff_s"], 1e-6)
                self.assertEqual(c["lidar_frames"], s["counts"]["lidar_frames"])
                rep = json.loads((out / "ingest" / "report.json").read_text())["sensors"]
                self.assertEqual(rep["camera"]["kept"], s["counts"]["images"])
                self.assertEqual(rep["gnss"]["kept"], s["counts"]["gnss"])
                self.assertEqual(rep["wheel"]["kept"], s["counts"]["wheel"])
                self.assertEqual(rep["lidar"]["points"]["kept"], s["counts"]["lidar_points"])
                for sensor in ("imu", "lidar", "camera"):
                    self.assertEqual(rep[sensor]["gaps"]["count"], 0, sensor)
                    self.assertEqual(rep[sensor]["duplicates"]["count"], 0, sensor)
                # Points placed with the true pose at their own time lie on the true surfaces: the
                # range error is the configured noise (2 cm), unbiased, and the labels agree.
                self.assertGreater(c["points_checked"], 20000)
                self.assertLess(c["points_farther_than_0.5m"], 0.01 * c["points_checked"])
                self.assertAlmostEqual(c["range_error_std_m"] / 0.02, 1.0, delta=0.1)
                self.assertLess(abs(c["range_error_mean_m"]), 0.002)
                self.assertGreater(c["label_agreement"], 0.97)

    def test_without_range_noise_points_are_on_the_surfaces(self):
        _, c, _ = self.roundtrip(5, "--set", "lidar.range_noise_m=0")
        self.assertLess(c["range_error_abs_p99_m"], 0.002)
        self.assertLess(c["distance_p99_m"], 0.002)


if __name__ == "__main__":
    unittest.main()
