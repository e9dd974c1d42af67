"""Every file metroloc-ingest writes for other stages validates against its schema in output_schema/:
report.json, streams.json and manifest.json, on the five real layouts and on synthetic recordings with
every sensor; and the schemas reject broken documents (so the validation can fail)."""
import copy
import json
import os
import shutil
import subprocess
import tempfile
import unittest
from pathlib import Path

import jsonschema

BUILD = Path(os.environ["METROLOC_BUILD"])
SOURCE = Path(os.environ["METROLOC_SOURCE"])
REAL = SOURCE.parent / "shared" / "data" / "real" / "ouster-os1-128"
INGEST = BUILD / "bin" / "metroloc-ingest"
MAKE_BAG = BUILD / "tests" / "bin" / "make_sim_bag"
SIZES = {"f64": 8, "f32": 4, "u64": 8, "u32": 4, "i32": 4, "u8": 1}
LAYOUTS = ["ouster_ros", "velodyne_pointcloud", "hesai_lidar", "hesai_ros_driver", "livox_ros_driver2"]


def validator(name):
    schema = json.loads((SOURCE / "output_schema" / name).read_text())
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema, format_checker=jsonschema.FormatChecker())


class IngestSchemas(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = Path(tempfile.mkdtemp(prefix="metroloc-ingest-schemas-"))
        cls.runs = {}
        if not REAL.is_dir():
            raise AssertionError(f"{REAL} is missing: the shared data must be beside the repository")
        for name in LAYOUTS:
            run = cls.tmp / name
            (run / "input").mkdir(parents=True)
            (run / "input" / "recording.bag").symlink_to(REAL / f"{name}.bag")
            shutil.copy(SOURCE / "config" / "rigs" / f"{name}.yaml", run / "input" / "rig.yaml")
            cls.runs[name] = run
        for name, args in {"sim-jpeg": ["--nan-points", "4"], "sim-raw": ["--raw-image", "bgr8", "--seconds", "0.5"]}.items():
            run = cls.tmp / name
            subprocess.run([str(MAKE_BAG), str(run)] + args, check=True)
            cls.runs[name] = run
        for name, run in cls.runs.items():
            r = subprocess.run([str(INGEST), "--run", str(run), "--quiet"], capture_output=True, text=True, timeout=120)
            if r.returncode != 0:
                raise AssertionError(f"{name}: {r.stderr}")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, True)

    def load(self, run, name):
        return json.loads((self.runs[run] / "ingest" / name).read_text())

    def test_reports_validate(self):
        v = validator("ingest_report.schema.json")
        for run in self.runs:
            with self.subTest(run=run):
                v.validate(self.load(run, "report.json"))
        # The synthetic recording has every sensor, and flags its NaN points.
        report = self.load("sim-jpeg", "report.json")
        self.assertEqual(set(report["sensors"]), {"lidar", "imu", "camera", "gnss", "wheel"})
        self.assertIn("lidar.nan_points", report["flags"])

    def test_streams_validate_and_match_the_files(self):
        v = validator("ingest_streams.schema.json")
        for run in self.runs:
            with self.subTest(run=run):
                streams = self.load(run, "streams.json")
                v.validate(streams)
                files = [s for s in streams["streams"].values()] + [streams["streams"]["lidar"]["points"]]
                for s in files:
                    f = self.runs[run] / "ingest" / s["file"]
                    self.assertEqual(f.stat().st_size, streams["header_bytes"] + s["count"] * s["record_bytes"], s["file"])
                    self.assertEqual(f.read_bytes()[:8].rstrip(b"\0").decode(), s["magic"])
                    # The fields tile the record: in order, no overlap, no hidden padding.
                    at = 0
                    for field in s["fields"]:
                        self.assertEqual(field["offset"], at, (s["file"], field["name"]))
                        at += SIZES[field["type"]] * field.get("count", 1)
                    self.assertEqual(at, s["record_bytes"], s["file"])

    def test_manifests_validate(self):
        v = validator("manifest.schema.json")
        for run in self.runs:
            with self.subTest(run=run):
                m = self.load(run, "manifest.json")
                v.validate(m)
                self.assertEqual(m["stage"], "ingest")
                self.assertGreater(m["counts"]["lidar_points"], 0)

    def test_schemas_reject_broken_documents(self):
        report = self.load("sim-jpeg", "report.json")
        streams = self.load("sim-jpeg", "streams.json")
        rv, sv = validator("ingest_report.schema.json"), validator("ingest_streams.schema.json")
        broken_reports = []
        r = copy.deepcopy(report); del r["sensors"]["imu"]; broken_reports.append(r)
        r = copy.deepcopy(report); r["sensors"]["lidar"]["points"]["nan"] = -1; broken_reports.append(r)
        r = copy.deepcopy(report); r["flags"].append("lidar.made_up"); broken_reports.append(r)
        r = copy.deepcopy(report); r["sensors"]["imu"]["gaps"]["events"].append({"t_s": 1.0}); broken_reports.append(r)
        r = copy.deepcopy(report); r["stamp_source"] = "gps"; broken_reports.append(r)
        for b in broken_reports:
            with self.assertRaises(jsonschema.ValidationError):
                rv.validate(b)
        s = copy.deepcopy(streams); s["streams"]["imu"]["fields"][0]["type"] = "float"
        with self.assertRaises(jsonschema.ValidationError):
            sv.validate(s)
        s = copy.deepcopy(streams); del s["streams"]["lidar"]["points"]
        with self.assertRaises(jsonschema.ValidationError):
            sv.validate(s)


if __name__ == "__main__":
    unittest.main()
