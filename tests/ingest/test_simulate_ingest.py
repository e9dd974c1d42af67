"""A short simulated run round-trips: metroloc-simulate writes a recording, metroloc-ingest reads it
back, and what ingest stored matches what the simulator says it wrote (its input/manifest.json
counts) and the truth (IMU stamps = truth/trajectory.tum stamps), with nothing flagged."""
import json
import os
import shutil
import struct
import subprocess
import tempfile
import unittest
from pathlib import Path

BUILD = Path(os.environ["METROLOC_BUILD"])
SIMULATE = BUILD / "bin" / "metroloc-simulate"
INGEST = BUILD / "bin" / "metroloc-ingest"
SETTINGS = ["duration_scale=0.3", "lidar.points_per_frame=10000", "camera.width=160", "camera.height=90"]


def records(path, fmt):
    data = path.read_bytes()
    size = struct.calcsize(fmt)
    count = struct.unpack_from("<Q", data, 16)[0]
    assert len(data) == 32 + count * size, path
    return [struct.unpack_from(fmt, data, 32 + i * size) for i in range(count)]


class SimulateIngest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = Path(tempfile.mkdtemp(prefix="metroloc-sim-ingest-"))
        cls.run_dir = cls.tmp / "run"
        sets = [a for s in SETTINGS for a in ("--set", s)]
        r = subprocess.run([str(SIMULATE), "--scenario", "demo", "--out", str(cls.run_dir), "--quiet", "--seed", "3"] + sets,
                           capture_output=True, text=True, timeout=600)
        if r.returncode != 0:
            raise AssertionError(f"metroloc-simulate: {r.stderr}")
        r = subprocess.run([str(INGEST), "--run", str(cls.run_dir), "--quiet"], capture_output=True, text=True, timeout=600)
        if r.returncode != 0:
            raise AssertionError(f"metroloc-ingest: {r.stderr}")
        cls.sim = json.loads((cls.run_dir / "input" / "manifest.json").read_text())["counts"]
        cls.ingest = json.loads((cls.run_dir / "ingest" / "manifest.json").read_text())["counts"]
        cls.report = json.loads((cls.run_dir / "ingest" / "report.json").read_text())

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, True)

    def test_counts_match_what_the_simulator_wrote(self):
        pairs = {"imu": "imu_samples", "lidar_frames": "lidar_frames", "lidar_points": "lidar_points",
                 "images": "camera_images", "gnss": "gnss_fixes", "wheel": "wheel_speeds"}
        for sim_key, ingest_key in pairs.items():
            with self.subTest(stream=sim_key):
                self.assertGreater(self.sim[sim_key], 0)
                self.assertEqual(self.ingest[ingest_key], self.sim[sim_key])

    def test_imu_stamps_are_the_truth_stamps(self):
        imu = records(self.run_dir / "ingest" / "imu.bin", "<7dII")
        truth = [float(line.split()[0]) for line in (self.run_dir / "truth" / "trajectory.tum").read_text().splitlines()
                 if line and not line.startswith("#")]
        self.assertEqual(len(imu), len(truth))
        self.assertLess(max(abs(s[0] - t) for s, t in zip(imu, truth)), 1e-6)

    def test_nothing_is_flagged_and_rates_are_nominal(self):
        self.assertEqual(self.report["flags"], [], self.report["warnings"])
        for name, sensor in self.report["sensors"].items():
            with self.subTest(sensor=name):
                self.assertEqual(sensor["messages"], sensor["kept"])
                self.assertAlmostEqual(sensor["rate_hz"] / sensor["nominal_rate_hz"], 1.0, delta=0.01)
        points = self.report["sensors"]["lidar"]["points"]
        self.assertEqual(points["nan"] + points["zero"] + points["bad_time"], 0)
        self.assertGreaterEqual(points["point_time_s"]["min"], 0.0)
        self.assertLessEqual(points["point_time_s"]["max"], 0.1)


if __name__ == "__main__":
    unittest.main()
