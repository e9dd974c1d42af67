"""metroloc-refine on short simulated runs: the refined trajectory is closer to the truth than the
odometry's (both unaligned: the georeferenced frame is the point), the RTK anchor holds at the
start, the outputs match their schemas, and a recording without an RTK fix is refused unless
refine.allow_unanchored is set."""
import json
import math
import shutil
import struct
import unittest

import jsonschema

from common import BIN, SOURCE, TmpCase

SIM = BIN / "metroloc-simulate"
INGEST = BIN / "metroloc-ingest"
ODOMETRY = BIN / "metroloc-odometry"
REFINE = BIN / "metroloc-refine"
EVALUATE = BIN / "metroloc-evaluate"
SHORT = ["--set", "duration_scale=0.6", "--set", "lidar.points_per_frame=20000", "--set", "camera.enabled=false",
         "--quiet", "--threads", "2"]
SEEDS = (211, 212, 213)


def validator(name):
    return jsonschema.Draft202012Validator(json.loads((SOURCE / "output_schema" / name).read_text()))


def ecef(lat_deg, lon_deg, h):
    a, f = 6378137.0, 1 / 298.257223563
    e2 = f * (2 - f)
    la, lo = math.radians(lat_deg), math.radians(lon_deg)
    n = a / math.sqrt(1 - e2 * math.sin(la) ** 2)
    return ((n + h) * math.cos(la) * math.cos(lo), (n + h) * math.cos(la) * math.sin(lo), (n * (1 - e2) + h) * math.sin(la))


def enu_of(origin, point_ecef):
    """ENU coordinates at `origin` (lat, lon, h) of an ECEF point."""
    la, lo = math.radians(origin[0]), math.radians(origin[1])
    o = ecef(*origin)
    d = [p - q for p, q in zip(point_ecef, o)]
    e = -math.sin(lo) * d[0] + math.cos(lo) * d[1]
    n = -math.sin(la) * math.cos(lo) * d[0] - math.sin(la) * math.sin(lo) * d[1] + math.cos(la) * d[2]
    u = math.cos(la) * math.cos(lo) * d[0] + math.cos(la) * math.sin(lo) * d[1] + math.sin(la) * d[2]
    return (e, n, u)


def ecef_of(origin, enu):
    """Inverse of enu_of."""
    la, lo = math.radians(origin[0]), math.radians(origin[1])
    e, n, u = enu
    o = ecef(*origin)
    dx = -math.sin(lo) * e - math.sin(la) * math.cos(lo) * n + math.cos(la) * math.cos(lo) * u
    dy = math.cos(lo) * e - math.sin(la) * math.sin(lo) * n + math.cos(la) * math.sin(lo) * u
    dz = math.cos(la) * n + math.sin(la) * u
    return (o[0] + dx, o[1] + dy, o[2] + dz)


def tum(path):
    rows = []
    for line in path.read_text().splitlines():
        if line and not line.startswith("#"):
            rows.append([float(x) for x in line.split()])
    return rows


def origin_of(path):
    j = json.loads(path.read_text())
    return (j["lat_deg"], j["lon_deg"], j["h_m"])


class Refine(TmpCase):
    def make_run(self, seed):
        run = self.tmp / f"run{seed}"
        for cmd in ([SIM, "--scenario", "demo", "--seed", str(seed), "--run", run, *SHORT],
                    [INGEST, "--run", run, "--quiet", "--threads", "2"],
                    [ODOMETRY, "--run", run, "--quiet", "--threads", "2"],
                    [REFINE, "--run", run, "--quiet", "--threads", "2"],
                    [EVALUATE, "--run", run, "--quiet", "--threads", "2"]):
            r = self.run_cmd(cmd)
            self.assertEqual(r.returncode, 0, f"{cmd[0].name}: {r.stderr}")
        return run

    def start_error_m(self, run):
        """Distance of the refined first keyframe from the true IMU position at that time."""
        kf = tum(run / "refine" / "keyframes.tum")[0]
        truth = tum(run / "truth" / "trajectory.tum")
        t = min(truth, key=lambda r: abs(r[0] - kf[0]))
        self.assertLess(abs(t[0] - kf[0]), 0.01)
        p = enu_of(origin_of(run / "truth" / "origin.json"), ecef_of(origin_of(run / "refine" / "georef.json"), kf[1:4]))
        return math.dist(p, t[1:4])

    def test_refinement_beats_the_odometry_and_keeps_the_anchor(self):
        results, sigmas, consistency = [], [], []
        for seed in SEEDS:
            run = self.make_run(seed)
            with self.subTest(seed=seed):
                rep = json.loads((run / "evaluate" / "report.json").read_text())["trajectories"]
                odo = rep["odometry_frames"]["against_truth"]["georeferenced"]["ape"]["rmse"]
                ref = rep["refine"]["against_truth"]["georeferenced"]["ape"]["rmse"]
                start = self.start_error_m(run)
                results.append((seed, odo, ref, start))
                # Each seed within 10 cm of the truth unaligned (the odometry: 6 to 19 cm on these seeds).
                self.assertLess(ref, 0.08, f"seed {seed}: refined ATE {ref:.3f} m (odometry {odo:.3f} m), unaligned")
                self.assertLess(start, 0.05, f"seed {seed}: start {start:.3f} m from the truth")
                for name, schema in (("georef.json", "refine_georef.schema.json"),
                                     ("uncertainty.json", "refine_uncertainty.schema.json"),
                                     ("report.json", "refine_report.schema.json"),
                                     ("manifest.json", "manifest.schema.json")):
                    validator(schema).validate(json.loads((run / "refine" / name).read_text()))
                g = json.loads((run / "refine" / "georef.json").read_text())
                self.assertTrue(g["anchored"])
                self.assertGreater(g["gnss_fixes_used"], 20)
                # The IMU-rate trajectory covers the keyframes.
                kf, rate = tum(run / "refine" / "keyframes.tum"), tum(run / "refine" / "trajectory.tum")
                self.assertGreater(len(rate), 5 * len(kf))
                self.assertAlmostEqual(rate[0][0], kf[0][0], places=6)
                self.assertAlmostEqual(rate[-1][0], kf[-1][0], places=6)
                # The marginal covariance: every keyframe, small where the RTK fixes are, growing into the tunnel.
                u = json.loads((run / "refine" / "uncertainty.json").read_text())
                self.assertTrue(u["available"], u.get("note"))
                cols = u["columns"]
                self.assertEqual(len(cols["t_s"]), len(kf))
                horiz = [math.hypot(a, c) for a, c in zip(cols["sigma_along_m"], cols["sigma_cross_m"])]
                self.assertTrue(all(0 < h < 1.0 for h in horiz), f"seed {seed}: horizontal sigma out of (0, 1) m")
                self.assertLess(horiz[0], 0.03, f"seed {seed}: at the RTK start, horizontal sigma {horiz[0]:.3f} m")
                self.assertGreater(horiz[-1], 1.5 * horiz[0], f"seed {seed}: the uncertainty does not grow in the tunnel")
                sigmas.append((seed, horiz[0], horiz[-1]))
                # Evaluate checks those sigmas against the true errors: not wildly overconfident.
                uc = rep["refine"]["against_truth"]["georeferenced"]["uncertainty_consistency"]
                self.assertTrue(uc["available"], uc.get("reason"))
                for axis in ("along", "cross", "vertical"):
                    self.assertLess(uc[axis]["normalised_rms"], 5.0, f"seed {seed}: {axis} error / sigma RMS")
                consistency.append((seed, uc["along"]["normalised_rms"], uc["cross"]["normalised_rms"], uc["vertical"]["normalised_rms"]))
        print("\nerror / sigma RMS along, cross, vertical: " + ", ".join(f"{s}: {a:.2f} {c:.2f} {v:.2f}" for s, a, c, v in consistency))
        print("\nhorizontal sigma start -> end: " + ", ".join(f"{s}: {a * 100:.1f} -> {b * 100:.1f} cm" for s, a, b in sigmas))
        print("\nunaligned ATE odometry -> refined, start error: " +
              ", ".join(f"{s}: {o:.3f} -> {r:.3f} m, {e * 100:.1f} cm" for s, o, r, e in results))
        # Over the seeds the refinement lowers the true error (not yet on every seed: docs/REFINE.md).
        mean_odo = sum(r[1] for r in results) / len(results)
        mean_ref = sum(r[2] for r in results) / len(results)
        self.assertLess(mean_ref, mean_odo, f"mean unaligned ATE: refined {mean_ref:.3f} m, odometry {mean_odo:.3f} m")

        # The same run without an RTK fix (the receiver reports none): refused, unless allowed.
        run = self.tmp / f"run{SEEDS[0]}"
        nofix = self.tmp / "nofix"
        shutil.copytree(run / "ingest", nofix / "ingest")
        shutil.copytree(run / "odometry", nofix / "odometry")
        gnss = bytearray((nofix / "ingest" / "gnss.bin").read_bytes())
        count = struct.unpack_from("<Q", gnss, 16)[0]
        for i in range(count):
            struct.pack_into("<i", gnss, 32 + 112 * i + 104, -1)  # NavSatStatus: no fix
        (nofix / "ingest" / "gnss.bin").write_bytes(bytes(gnss))
        r = self.run_cmd([REFINE, "--run", nofix, "--quiet", "--threads", "2"])
        self.assertEqual(r.returncode, 3, r.stderr)
        self.assertIn("gnss.bin", r.stderr)
        self.assertIn("refine.allow_unanchored", r.stderr)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
        self.assertFalse((nofix / "refine").exists())
        r = self.run_cmd([REFINE, "--run", nofix, "--quiet", "--threads", "2", "--set", "refine.allow_unanchored=true"])
        self.assertEqual(r.returncode, 0, r.stderr)
        g = json.loads((nofix / "refine" / "georef.json").read_text())
        self.assertFalse(g["anchored"])
        self.assertEqual(g["gnss_fixes_used"], 0)

        # Odometry from VIO alone (no LiDAR frames in diagnostics.json, vio_diagnostics.json
        # beside it): a one-line error that says the refinement needs the LiDAR features.
        vio = self.tmp / "vio_only"
        shutil.copytree(run / "ingest", vio / "ingest")
        shutil.copytree(run / "odometry", vio / "odometry")
        (vio / "odometry" / "diagnostics.json").write_text(json.dumps(
            {"frames": 0, "columns": {"t_s": [], "accel_bias_m_s2": [], "gyro_bias_rad_s": []}}))
        (vio / "odometry" / "vio_diagnostics.json").write_text(json.dumps({"columns": {"t_s": []}}))
        r = self.run_cmd([REFINE, "--run", vio, "--quiet", "--threads", "2"])
        self.assertEqual(r.returncode, 3, r.stderr)
        self.assertIn("diagnostics.json", r.stderr)
        self.assertIn("odometry.mode=lio or fused", r.stderr)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
        self.assertFalse((vio / "refine").exists())

    def test_errors(self):
        run = self.tmp / "empty"
        (run / "input").mkdir(parents=True)
        r = self.run_cmd([REFINE, "--run", run, "--quiet"])
        self.assertEqual(r.returncode, 3, r.stderr)
        self.assertIn("ingest", r.stderr)
        r = self.run_cmd([REFINE, "--run", run, "--quiet", "--set", "refine.outer_round=3"])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("refine.outer_round", r.stderr)
        r = self.run_cmd([REFINE, "--run", run, "--quiet", "--set", "refine.linear_solver=dense"])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("refine.linear_solver", r.stderr)
        for bad in ("refine.max_plane_range_m=-1", "refine.gnss_correlated_fraction=0.99"):
            r = self.run_cmd([REFINE, "--run", run, "--quiet", "--set", bad])
            self.assertEqual(r.returncode, 2, r.stderr)
            self.assertIn(bad.split("=")[0], r.stderr)
        self.assertFalse((run / "refine").exists())


if __name__ == "__main__":
    unittest.main()
