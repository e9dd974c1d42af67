"""Every file a stage writes for others to read is valid against its schema in output_schema/."""
import json
import unittest

import jsonschema

from common import SOURCE, STAGES, TmpCase, fake_bin, make_run

SCHEMAS = SOURCE / "output_schema"


def validator(name):
    schema = json.loads((SCHEMAS / name).read_text())
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema, format_checker=jsonschema.FormatChecker())


class Schemas(TmpCase):
    def test_every_schema_is_valid_draft_2020_12(self):
        files = sorted(SCHEMAS.glob("*.schema.json"))
        self.assertTrue(files)
        for f in files:
            with self.subTest(schema=f.name):
                s = json.loads(f.read_text())
                self.assertEqual(s["$schema"], "https://json-schema.org/draft/2020-12/schema")
                jsonschema.Draft202012Validator.check_schema(s)

    def test_manifests_of_real_stage_runs_validate(self):
        bin_dir = fake_bin(self.tmp)
        run = make_run(self.tmp)
        v = validator("manifest.schema.json")
        for s in STAGES:
            r = self.run_cmd([bin_dir / f"metroloc-{s}", "--run", run, "--quiet", "--threads", "1"])
            self.assertEqual(r.returncode, 0, r.stderr)
            m = json.loads((run / s / "manifest.json").read_text())
            v.validate(m)
            self.assertEqual(m["stage"], s)
            self.assertEqual(m["threads"], 1)
        # The manifest's config is the stage's own section of the effective config.
        self.assertIn("voxel_leaf_m", json.loads((run / "export" / "manifest.json").read_text())["config"])

    def test_schema_rejects_a_broken_manifest(self):
        bin_dir = fake_bin(self.tmp)
        run = make_run(self.tmp)
        self.assertEqual(self.run_cmd([bin_dir / "metroloc-ingest", "--run", run, "--quiet"]).returncode, 0)
        m = json.loads((run / "ingest" / "manifest.json").read_text())
        v = validator("manifest.schema.json")
        for broken in ({k: x for k, x in m.items() if k != "inputs"},
                       dict(m, wall_s=-1),
                       dict(m, stage="ingset"),
                       dict(m, inputs=[{"path": "input/x.bag", "bytes": 1, "sha256": "zz"}])):
            with self.assertRaises(jsonschema.ValidationError):
                v.validate(broken)


if __name__ == "__main__":
    unittest.main()
