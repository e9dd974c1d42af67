"""metroloc-evaluate --run on a tiny simulated, ingested run with fixture stage outputs of known
error: a rigid offset, an estimate in an ENU frame at another origin, an along-track drift, rail
points taken from the truth labels, degeneracy flags; then a run without truth and one with
nothing but ingest. Every report is validated against output_schema/evaluate_report.schema.json."""
import json
import math
import os
import shutil
import struct
import tempfile
import unittest
from pathlib import Path

import jsonschema

from common import BIN, BUILD, SOURCE, TmpCase

SIM = BIN / "metroloc-simulate"
INGEST = BIN / "metroloc-ingest"
EVALUATE = BIN / "metroloc-evaluate"
MAP_FIXTURE = BUILD / "tests" / "bin" / "map_fixture"
FAST = ["--set", "duration_scale=0.3", "--set", "lidar.points_per_frame=4000", "--set", "camera.enabled=false",
        "--set", "vehicle.station_dwell_s=2", "--set", "vehicle.start_dwell_s=2", "--quiet", "--threads", "2"]

# WGS 84
A, F = 6378137.0, 1 / 298.257223563
E2 = F * (2 - F)


def ecef(lat_deg, lon_deg, h):
    lat, lon = math.radians(lat_deg), math.radians(lon_deg)
    n = A / math.sqrt(1 - E2 * math.sin(lat) ** 2)
    return [(n + h) * math.cos(lat) * math.cos(lon), (n + h) * math.cos(lat) * math.sin(lon), (n * (1 - E2) + h) * math.sin(lat)]


def enu_axes(lat_deg, lon_deg):
    """Columns east, north, up in ECEF."""
    lat, lon = math.radians(lat_deg), math.radians(lon_deg)
    e = [-math.sin(lon), math.cos(lon), 0.0]
    n = [-math.sin(lat) * math.cos(lon), -math.sin(lat) * math.sin(lon), math.cos(lat)]
    u = [math.cos(lat) * math.cos(lon), math.cos(lat) * math.sin(lon), math.sin(lat)]
    return [e, n, u]


def matvec(cols, v):  # sum_i v_i * col_i
    return [sum(cols[i][k] * v[i] for i in range(3)) for k in range(3)]


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def quat_to_mat(qx, qy, qz, qw):
    return [[1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
            [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
            [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)]]


def mat_to_quat(R):
    # Shepperd: largest of trace and diagonal.
    t = R[0][0] + R[1][1] + R[2][2]
    if t > 0:
        s = math.sqrt(t + 1) * 2
        return [(R[2][1] - R[1][2]) / s, (R[0][2] - R[2][0]) / s, (R[1][0] - R[0][1]) / s, 0.25 * s]
    i = max(range(3), key=lambda k: R[k][k])
    j, k = (i + 1) % 3, (i + 2) % 3
    s = math.sqrt(1 + R[i][i] - R[j][j] - R[k][k]) * 2
    q = [0.0, 0.0, 0.0, (R[k][j] - R[j][k]) / s]
    q[i] = 0.25 * s
    q[j] = (R[j][i] + R[i][j]) / s
    q[k] = (R[k][i] + R[i][k]) / s
    return q


def read_tum(path):
    rows = []
    for line in path.read_text().splitlines():
        if line and not line.startswith("#"):
            rows.append([float(x) for x in line.split()])
    return rows


def write_tum(path, rows):
    path.write_text("# timestamp tx ty tz qx qy qz qw\n" + "".join(" ".join(repr(x) for x in r) + "\n" for r in rows))


def write_manifest(stage_dir, stage):
    """A minimal manifest of the schema, so the stage kit sees a completed stage."""
    m = {"schema": "metroloc.manifest/1", "stage": stage, "tool": {"name": f"metroloc-{stage}", "version": "0.0.1", "git_revision": "fixture"},
         "host": "test", "config": {}, "config_sha256": "0" * 64, "inputs": [], "outputs": [],
         "started_utc": "2026-01-01T00:00:00.000Z", "finished_utc": "2026-01-01T00:00:01.500Z", "wall_s": 1.5, "cpu_s": 2.25,
         "peak_rss_bytes": 123456789, "threads": 2, "counts": {}, "warnings": []}
    (stage_dir / "manifest.json").write_text(json.dumps(m))


def validator():
    schema = json.loads((SOURCE / "output_schema" / "evaluate_report.schema.json").read_text())
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


class EvaluateRun(TmpCase):
    base = None

    @classmethod
    def setUpClass(cls):
        cls.base_tmp = Path(tempfile.mkdtemp(prefix="metroloc-evalrun-"))
        cls.base = cls.base_tmp / "base"
        import subprocess
        for cmd in ([SIM, "--scenario", "demo", "--out", cls.base, "--seed", "4", *FAST], [INGEST, "--run", cls.base, "--quiet"]):
            r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, timeout=300)
            if r.returncode != 0:
                raise RuntimeError(r.stderr)
        cls.truth = read_tum(cls.base / "truth" / "trajectory.tum")
        cls.origin = json.loads((cls.base / "truth" / "origin.json").read_text())
        cls.schema = validator()

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.base_tmp, True)

    def make_run(self, name, truth=True):
        """A run folder sharing the base run's input/, ingest/ (and truth/)."""
        run = self.tmp / name
        run.mkdir()
        for d in ["input", "ingest"] + (["truth"] if truth else []):
            os.symlink(self.base / d, run / d)
        return run

    def add_odometry(self, run, rows, georef, extra=None):
        d = run / "odometry"
        d.mkdir()
        write_tum(d / "trajectory.tum", rows)
        (d / "georef.json").write_text(json.dumps(georef))
        for name, content in (extra or {}).items():
            (d / name).write_bytes(content) if isinstance(content, bytes) else (d / name).write_text(content)
        write_manifest(d, "odometry")

    def evaluate(self, run, *args, expect=0):
        r = self.run_cmd([EVALUATE, "--run", run, "--threads", "2", *args])
        self.assertEqual(r.returncode, expect, r.stderr)
        if expect != 0:
            return r
        report = json.loads((run / "evaluate" / "report.json").read_text())
        self.schema.validate(report)
        m = json.loads((run / "evaluate" / "manifest.json").read_text())
        self.assertEqual(m["stage"], "evaluate")
        return report, r

    def test_rigid_offset_georeferenced_and_aligned(self):
        run = self.make_run("offset")
        off = [0.3, -0.4, 0.1]
        rows = [[r[0], r[1] + off[0], r[2] + off[1], r[3] + off[2], *r[4:]] for r in self.truth]
        self.add_odometry(run, rows, dict(self.origin, georeferenced=True))
        report, r = self.evaluate(run)
        t = report["trajectories"]["odometry"]
        self.assertTrue(t["available"])
        a = t["against_truth"]
        self.assertEqual(a["pairs"], len(self.truth))
        geo = a["georeferenced"]
        self.assertAlmostEqual(geo["ape"]["rmse"], math.sqrt(0.26), places=6)
        self.assertAlmostEqual(geo["ape"]["max"], math.sqrt(0.26), places=6)
        self.assertLess(geo["ape"]["rotation_deg"]["max"], 1e-6)
        self.assertLess(a["se3_aligned"]["ape"]["rmse"], 1e-5)
        self.assertAlmostEqual(geo["track_frame"]["vertical"]["rmse_m"], 0.1, delta=0.005)
        # A constant offset does not change the motion.
        self.assertLess(a["rpe"]["rmse"], 1e-6)
        # The table on stdout.
        self.assertIn("odometry", r.stdout)
        self.assertIn("0.5099", r.stdout)
        # Stages: the fixture's manifest figures, and the real ingest's.
        self.assertEqual(report["stages"]["odometry"]["wall_s"], 1.5)
        self.assertEqual(report["stages"]["odometry"]["peak_rss_bytes"], 123456789)
        self.assertTrue(report["stages"]["ingest"]["available"])
        self.assertTrue(report["stages"]["simulate"]["available"])
        self.assertFalse(report["trajectories"]["refine"]["available"])
        self.assertFalse(report["map"]["available"])
        # --quiet: no table.
        _, q = self.evaluate(run, "--quiet")
        self.assertEqual(q.stdout, "")

    def test_estimate_in_enu_of_another_origin(self):
        # The truth's poses expressed in the ENU frame 600 m east, 400 m north and 12 m up (ECEF in
        # between): converted back, the estimate is the truth, positions and orientations.
        run = self.make_run("origin")
        o = self.origin
        lat1 = o["lat_deg"] + 400.0 / 110850.0
        lon1 = o["lon_deg"] + 600.0 / (111320.0 * math.cos(math.radians(o["lat_deg"])))
        h1 = o["h_m"] + 12.0
        X0, X1 = ecef(o["lat_deg"], o["lon_deg"], o["h_m"]), ecef(lat1, lon1, h1)
        ax0, ax1 = enu_axes(o["lat_deg"], o["lon_deg"]), enu_axes(lat1, lon1)
        # R_1_0[i][j] = axis_i(1) . axis_j(0)
        R10 = [[dot(ax1[i], ax0[j]) for j in range(3)] for i in range(3)]
        rows = []
        for r in self.truth:
            X = [a + b for a, b in zip(X0, matvec(ax0, r[1:4]))]
            d = [a - b for a, b in zip(X, X1)]
            p1 = [dot(ax1[i], d) for i in range(3)]
            R = quat_to_mat(*r[4:8])
            R1 = [[sum(R10[i][k] * R[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
            rows.append([r[0], *p1, *mat_to_quat(R1)])
        self.assertGreater(math.dist(rows[0][1:4], self.truth[0][1:4]), 700)
        self.add_odometry(run, rows, {"lat_deg": lat1, "lon_deg": lon1, "h_m": h1, "georeferenced": True})
        report, _ = self.evaluate(run)
        t = report["trajectories"]["odometry"]
        geo = t["against_truth"]["georeferenced"]
        self.assertLess(geo["ape"]["max"], 1e-4)
        # The ENU axes 720 m apart differ by about 0.0065 deg: had the orientations not been turned,
        # the rotation error would be that.
        self.assertGreater(t["georef"]["axes_rotation_deg"], 0.004)
        self.assertLess(geo["ape"]["rotation_deg"]["max"], 1e-5)
        self.assertAlmostEqual(t["georef"]["origin_in_truth_enu_m"][2], 12.0, delta=0.1)

    def test_along_track_drift_against_chainage(self):
        # The estimate runs 1 % ahead of the truth along its own path.
        run = self.make_run("drift")
        pts = [r[1:4] for r in self.truth]
        L = [0.0]
        for a, b in zip(pts, pts[1:]):
            L.append(L[-1] + math.dist(a, b))
        rows, j = [], 0
        for i, r in enumerate(self.truth):
            target = 1.01 * L[i]
            while j + 1 < len(L) and L[j + 1] < target:
                j += 1
            if j + 1 >= len(L):
                break
            u = (target - L[j]) / (L[j + 1] - L[j]) if L[j + 1] > L[j] else 0.0
            rows.append([r[0], *[pts[j][k] + u * (pts[j + 1][k] - pts[j][k]) for k in range(3)], *r[4:]])
        self.add_odometry(run, rows, dict(self.origin, georeferenced=True))
        report, _ = self.evaluate(run)
        geo = report["trajectories"]["odometry"]["against_truth"]["georeferenced"]
        tf = geo["track_frame"]
        self.assertAlmostEqual(tf["along"]["max_abs_m"], 0.01 * L[len(rows) - 1], delta=0.02)
        self.assertLess(tf["cross"]["max_abs_m"], 0.01)
        s = tf["series"]
        self.assertEqual(s["step_m"], 1.0)
        self.assertGreater(len(s["chainage_m"]), 80)
        self.assertTrue(all(b > a for a, b in zip(s["chainage_m"], s["chainage_m"][1:])))
        # Along-track error = 1 % of the distance travelled, which is the chainage since the start.
        c0 = s["chainage_m"][0]
        for c, e in zip(s["chainage_m"], s["along_m"]):
            self.assertAlmostEqual(e, 0.01 * (c - c0), delta=0.01)
        # RPE over 10 m: 1 % of it.
        self.assertAlmostEqual(report["trajectories"]["odometry"]["against_truth"]["rpe"]["mean"], 0.1, delta=0.01)

    def labels(self):
        data = (self.base / "truth" / "lidar_labels.bin").read_bytes()
        frames, pos = [], 0
        while pos < len(data):
            t0, n = struct.unpack_from("<dI", data, pos)
            frames.append((t0, data[pos + 12:pos + 12 + n]))
            pos += 12 + n
        return frames

    def rail_file(self, pick):
        """rail_points.bin for every simulated frame (ingest keeps every point of a simulated run):
        pick(labels) -> (left, right) index lists."""
        out = bytearray(b"MLRAIL1\0")
        for i, (t0, lab) in enumerate(self.labels()):
            left, right = pick(lab)
            out += struct.pack("<dIIII", t0, i, len(left), len(right), 0)
            out += struct.pack(f"<{len(left) + len(right)}I", *left, *right)
        return bytes(out)

    def test_rail_extraction_against_the_labels(self):
        rails = lambda lab: [i for i, l in enumerate(lab) if l == 1]
        cases = {
            # Every rail point, split in two: precision 1, recall 1.
            "all": lambda lab: (rails(lab)[::2], rails(lab)[1::2]),
            # Every other rail point, and as many non-rail points: precision 1/2, recall 1/2.
            "half": lambda lab: (rails(lab)[::2], [i for i, l in enumerate(lab) if l != 1][:len(rails(lab)[::2])]),
        }
        results = {}
        for name, pick in cases.items():
            run = self.make_run("rails_" + name)
            self.add_odometry(run, self.truth, dict(self.origin, georeferenced=True), {"rail_points.bin": self.rail_file(pick)})
            report, _ = self.evaluate(run)
            results[name] = report["rail_extraction"]
        a, h = results["all"], results["half"]
        n_frames = len(self.labels())
        self.assertTrue(a["available"])
        self.assertEqual(a["frames_scored"], n_frames)
        self.assertEqual(sum(a["frames_skipped"].values()), 0)
        self.assertEqual(a["precision"], 1.0)
        self.assertEqual(a["recall_all_rail_labels"], 1.0)
        self.assertEqual(a["recall_own_rails"], 1.0)
        self.assertGreater(a["points"]["own_rail"], 0)
        self.assertLess(a["points"]["own_rail"], a["points"]["labelled_rail"])  # other rails, far rails
        with_two = sum(1 for _, lab in self.labels() if sum(1 for l in lab if l == 1) >= 2)
        self.assertAlmostEqual(a["both_rails_share"], with_two / n_frames)
        self.assertAlmostEqual(h["precision"], 0.5, delta=0.01)
        self.assertAlmostEqual(h["recall_all_rail_labels"], 0.5, delta=0.01)
        self.assertAlmostEqual(h["recall_own_rails"], 0.5, delta=0.05)

    def test_map_against_the_true_surfaces(self):
        # Points on the true surfaces with 1 cm Gaussian noise per axis, 300 per m^2, in UTM from an
        # ENU frame at another origin: distances to the (planar, mostly) surfaces are half-normal,
        # median 0.674 sigma, p95 1.960 sigma, p99 2.576 sigma; a surface point is covered when a
        # point lies within 5 cm, for random points 1 - exp(-density pi (r^2 - sigma^2)) = 0.896
        # (the sampler is stratified per triangle: a little more).
        run = self.make_run("map")
        self.add_odometry(run, self.truth, dict(self.origin, georeferenced=True))
        r = self.run_cmd([MAP_FIXTURE, run, "0.01", "300", "12"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertGreater(json.loads(r.stdout)["points"], 100000)
        report, out = self.evaluate(run)
        m = report["map"]
        self.assertTrue(m["available"], m.get("reason"))
        self.assertEqual(m["points"], json.loads(r.stdout)["points"])
        d = m["distance_m"]
        self.assertEqual(d["points_beyond_search"], 0)
        # 1 cm noise: every point within 5 cm of the surface (a 5 sigma tail has 6e-7 of them).
        self.assertEqual(d["within_radius"]["radius_m"], 0.05)
        self.assertGreater(d["within_radius"]["share"], 0.9999)
        self.assertEqual(m["overlap_points_skipped"], 0)
        self.assertAlmostEqual(d["median"] / 0.00674, 1.0, delta=0.08)
        self.assertAlmostEqual(d["p95"] / 0.0196, 1.0, delta=0.08)
        self.assertAlmostEqual(d["p99"] / 0.02576, 1.0, delta=0.1)
        c = m["completeness"]
        self.assertGreater(c["value"], 0.88)
        self.assertLess(c["value"], 0.95)
        self.assertGreater(c["visible_area_m2"], 500)
        self.assertIn("completeness 0.9", out.stdout)
        # Only half the tile's points (every other one): coverage falls as the density halves,
        # to about 1 - exp(-150 pi 0.0024) = 0.68.
        data = bytearray((run / "export" / "tiles" / "tile_0000.las").read_bytes())
        offset, n = struct.unpack_from("<I", data, 96)[0], struct.unpack_from("<Q", data, 247)[0]
        rec = struct.unpack_from("<H", data, 105)[0]
        keep = bytearray(data[:offset])
        for i in range(0, n, 2):
            keep += data[offset + i * rec: offset + (i + 1) * rec]
        struct.pack_into("<Q", keep, 247, (n + 1) // 2)
        struct.pack_into("<Q", keep, 255, (n + 1) // 2)  # points by return: all first returns
        (run / "export" / "tiles" / "tile_0000.las").write_bytes(bytes(keep))
        half, _ = self.evaluate(run)
        self.assertAlmostEqual(half["map"]["completeness"]["value"], 0.68, delta=0.05)
        self.assertAlmostEqual(half["map"]["distance_m"]["median"], d["median"], delta=0.0005)

    def test_without_truth_degeneracy_and_gaps(self):
        run = self.make_run("notruth", truth=False)
        t = [1000.0 + 0.1 * i for i in range(50)]
        degenerate = [10 <= i < 20 or 30 <= i < 35 for i in range(50)]
        diag = {"frames": 50, "columns": {"t_s": t, "degenerate": degenerate, "points": [100] * 50}}
        self.add_odometry(run, self.truth, {"lat_deg": 30.0, "lon_deg": 114.0, "h_m": 0.0, "georeferenced": False},
                          {"diagnostics.json": json.dumps(diag)})
        report, r = self.evaluate(run)
        self.assertFalse(report["truth"]["available"])
        t_json = report["trajectories"]["odometry"]
        self.assertTrue(t_json["available"])
        self.assertFalse(t_json["against_truth"]["available"])
        self.assertGreater(t_json["path_length_m"], 50)
        d = report["without_truth"]["degeneracy"]
        self.assertEqual((d["frames"], d["degenerate_frames"], d["stretches_count"]), (50, 15, 2))
        self.assertAlmostEqual(d["stretches"][0]["t_begin_s"], 1001.0)
        self.assertAlmostEqual(d["stretches"][0]["t_end_s"], 1002.0)
        self.assertAlmostEqual(d["longest_s"], 1.0)
        self.assertTrue(report["without_truth"]["sensor_gaps"]["available"])
        self.assertEqual(report["without_truth"]["sensor_gaps"]["sensors"]["lidar"]["count"], 0)
        self.assertFalse(report["rail_extraction"]["available"])
        self.assertIn("no truth", r.stdout)

    def test_only_ingest(self):
        run = self.make_run("ingest_only")
        report, _ = self.evaluate(run)
        for name in ("odometry", "odometry_frames", "refine"):
            self.assertFalse(report["trajectories"][name]["available"])
            self.assertIn(f"metroloc-{name.split('_')[0]} has not run", report["trajectories"][name]["reason"])
        self.assertTrue(report["truth"]["available"])
        self.assertFalse(report["rail_extraction"]["available"])
        self.assertFalse(report["without_truth"]["degeneracy"]["available"])
        self.assertTrue(report["stages"]["ingest"]["available"])

    def test_errors(self):
        # Exclusive modes: exit 2 before anything is written.
        run = self.make_run("errors")
        r = self.evaluate(run, "--est", "x.tum", expect=2)
        self.assertIn("exclusive", r.stderr)
        self.assertFalse((run / "evaluate").exists())
        # A georef.json without lat_deg: exit 3, file and field named, one line.
        self.add_odometry(run, self.truth, {"lon_deg": 1.0, "h_m": 0.0})
        r = self.evaluate(run, "--quiet", expect=3)
        self.assertIn("odometry/georef.json: lat_deg: missing", r.stderr)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
        # A broken trajectory: exit 3 with file and line.
        (run / "odometry" / "trajectory.tum").write_text("1 2 3\n")
        r = self.evaluate(run, expect=3)
        self.assertIn("trajectory.tum:1", r.stderr)
        # No ingest at all.
        bare = self.tmp / "bare"
        bare.mkdir()
        r = self.evaluate(bare, expect=3)
        self.assertIn("ingest/manifest.json: missing", r.stderr)


if __name__ == "__main__":
    unittest.main()
