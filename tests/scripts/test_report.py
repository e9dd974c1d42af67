"""metroloc-report on a short simulated run through every stage: the page renders in headless
Chromium with every image loaded and no console error (a screenshot is taken), its figures are
evaluate/report.json's, its manifest matches the schema; a page with a missing image is caught by
the same check; the run without truth/ gets a note instead of the truth's plots; bad input is one
line naming the file and the field, exit 3, and no report/ written."""
import json
import re
import shutil
import struct
import subprocess
import tempfile
import unittest
from pathlib import Path

import jsonschema

from common import BIN, SOURCE, TmpCase
from headless_page import open_page

STAGES = ["ingest", "odometry", "refine", "export", "evaluate"]
SIM_ARGS = ["--set", "duration_scale=0.25", "--set", "lidar.points_per_frame=8000", "--set", "camera.enabled=false"]
FLAGS = ["--quiet", "--threads", "2"]
# Three cross-sections on the ~100 m of this run, and a small plot sample.
REPORT_SET = ["--set", "report.section_spacing_m=30", "--set", "report.max_map_points=100000",
              "--set", "report.title=short demo"]


def run_all(cmds):
    for cmd in cmds:
        r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, timeout=600)
        if r.returncode != 0:
            raise RuntimeError(f"{cmd[0]}: exit {r.returncode}: {r.stderr}")


def linked_run(src, dest):
    """A run folder without truth/: the stage folders up to export of `src`, linked."""
    dest.mkdir()
    for s in ("input", "ingest", "odometry", "refine", "export"):
        (dest / s).symlink_to(src / s)
    return dest


class Report(TmpCase):
    @classmethod
    def setUpClass(cls):
        cls.root = Path(tempfile.mkdtemp(prefix="metroloc-report-test-"))
        cls.run_dir = cls.root / "run"
        cmds = [[BIN / "metroloc-simulate", "--scenario", "demo", "--seed", "9", "--run", cls.run_dir, *SIM_ARGS, *FLAGS]]
        cmds += [[BIN / f"metroloc-{s}", "--run", cls.run_dir, *FLAGS] for s in STAGES]
        cmds.append([BIN / "metroloc-report", "--run", cls.run_dir, *FLAGS, *REPORT_SET])
        run_all(cmds)
        cls.report = cls.run_dir / "report"
        # The same run without truth/, evaluated again.
        cls.notruth = linked_run(cls.run_dir, cls.root / "notruth")
        run_all([[BIN / "metroloc-evaluate", "--run", cls.notruth, *FLAGS]])

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.root, True)

    def check_page(self, folder, expect_images):
        shot = self.tmp / "screenshot.png"
        page = open_page(folder / "index.html", screenshot=shot)
        self.assertEqual(page.errors, [], "console errors")
        names = [i["src"] for i in page.images]
        self.assertEqual(sorted(names), sorted(expect_images))
        for i in page.images:
            self.assertTrue(i["complete"], i)
            self.assertGreater(i["naturalWidth"], 100, i)
            self.assertGreater(i["naturalHeight"], 100, i)
        png = shot.read_bytes()
        self.assertEqual(png[:8], b"\x89PNG\r\n\x1a\n")
        w, h = struct.unpack(">II", png[16:24])
        self.assertEqual(w, 1200)
        self.assertGreater(h, 3000, "the screenshot holds the whole page")
        return page

    def test_page_renders_in_headless_chromium(self):
        expect = ["top_view.png", "errors.png", "uncertainty.png", "sensors.png", "gaps.png", "stages.png",
                  "map_accuracy.png", "plan_view.png", "sections.png"]
        page = self.check_page(self.report, expect)
        self.assertEqual(page.title, "short demo")
        html = (self.report / "index.html").read_text()
        self.assertNotIn("http://", html.replace("http://www.w3.org", ""))
        self.assertNotIn("https://", html)
        # The figures printed are evaluate's, as it wrote them.
        ev = json.loads((self.run_dir / "evaluate" / "report.json").read_text())
        ref = ev["trajectories"]["refine"]["against_truth"]
        self.assertIn(f"{ref['georeferenced']['ape']['rmse']:.3f} m", html)
        self.assertIn(f"{ref['se3_aligned']['ape']['rmse']:.3f} m", html)
        self.assertIn(f"{ev['map']['distance_m']['median']:.3f} m", html)
        self.assertIn(f"{ev['map']['completeness']['value']:.1%}", html)
        self.assertEqual(sum(ev["map"]["distance_m"]["histogram"]["counts"]) + ev["map"]["distance_m"]["points_beyond_search"],
                         ev["map"]["points"])
        self.assertRegex(html, r"sections\.png")
        self.assertRegex(html, r"\(\d+ points\)|Cross-sections")
        # No camera in this recording: said on the page.
        self.assertIn("No camera in this recording", html)
        # The manifest: the stage contract's, its inputs the upstream manifests, its outputs the page and plots.
        schema = json.loads((SOURCE / "output_schema" / "manifest.schema.json").read_text())
        m = json.loads((self.report / "manifest.json").read_text())
        jsonschema.Draft202012Validator(schema).validate(m)
        inputs = {i["path"] for i in m["inputs"]}
        for s in STAGES:
            self.assertIn(f"{s}/manifest.json", inputs)
        self.assertIn("truth/trajectory.tum", inputs)
        outputs = {o["path"] for o in m["outputs"]}
        self.assertEqual(outputs, {"index.html", *expect})
        self.assertEqual(m["counts"]["images"], len(expect))
        self.assertFalse((self.run_dir / "report.tmp").exists())

    def test_a_missing_image_is_caught(self):
        broken = self.tmp / "broken"
        shutil.copytree(self.report, broken)
        (broken / "gaps.png").unlink()
        page = open_page(broken / "index.html")
        self.assertTrue(any("gaps.png" in e for e in page.errors), page.errors)
        self.assertEqual([i["src"] for i in page.images if i["naturalWidth"] == 0], ["gaps.png"])

    def without_truth(self, name):
        """A run folder of its own without truth/: the stage folders linked, evaluate/ copied."""
        run = linked_run(self.run_dir, self.tmp / name)
        shutil.copytree(self.notruth / "evaluate", run / "evaluate")
        return run

    def test_without_truth_a_note_and_no_truth_plots(self):
        run = self.without_truth("notruth")
        r = self.run_cmd([BIN / "metroloc-report", "--run", run, *FLAGS])
        self.assertEqual(r.returncode, 0, r.stderr)
        html = (run / "report" / "index.html").read_text()
        self.assertIn("No ground truth in this run", html)
        self.check_page(run / "report", ["top_view.png", "uncertainty.png", "sensors.png", "gaps.png", "stages.png",
                                         "plan_view.png", "sections.png"])
        self.assertEqual(html.count("<h1>notruth</h1>"), 1)  # the title defaults to the run folder's name

    def test_bad_input_one_line_exit_3_nothing_written(self):
        run = self.without_truth("bad")
        ev = json.loads((run / "evaluate" / "report.json").read_text())
        (run / "evaluate" / "report.json").unlink()
        cases = [("evaluate/report.json", {k: v for k, v in ev.items() if k != "truth"}, "truth"),
                 ("evaluate/report.json", "{ not json", "not JSON")]
        for rel, content, what in cases:
            with self.subTest(what=what):
                (run / rel).write_text(content if isinstance(content, str) else json.dumps(content))
                r = self.run_cmd([BIN / "metroloc-report", "--run", run, *FLAGS])
                self.assertEqual(r.returncode, 3, r.stderr)
                lines = r.stderr.strip().splitlines()
                self.assertEqual(len(lines), 1, r.stderr)
                self.assertRegex(lines[0], r"^metroloc-report: error: evaluate/report\.json: " + re.escape(what))
                self.assertFalse((run / "report").exists())
                self.assertFalse((run / "report.tmp").exists())
        # A bad column in odometry's diagnostics (the file is the run's: a copy replaces the link).
        (run / "evaluate" / "report.json").write_text(json.dumps(ev))
        (run / "odometry").unlink()
        shutil.copytree(self.run_dir / "odometry", run / "odometry")
        d = json.loads((run / "odometry" / "diagnostics.json").read_text())
        d["columns"]["plane_matches"] = d["columns"]["plane_matches"][:-1]
        (run / "odometry" / "diagnostics.json").write_text(json.dumps(d))
        r = self.run_cmd([BIN / "metroloc-report", "--run", run, *FLAGS])
        self.assertEqual(r.returncode, 3, r.stderr)
        self.assertIn("odometry/diagnostics.json: columns.plane_matches:", r.stderr)
        self.assertFalse((run / "report").exists())
        # A missing upstream stage.
        shutil.rmtree(run / "odometry")
        r = self.run_cmd([BIN / "metroloc-report", "--run", run, *FLAGS])
        self.assertEqual(r.returncode, 3, r.stderr)
        self.assertIn("odometry/manifest.json", r.stderr)

    def test_config_errors_exit_2(self):
        for bad in ("report.section_spacing_m=0", "report.max_sections=0", "report.max_map_points=10"):
            r = self.run_cmd([BIN / "metroloc-report", "--run", self.tmp, *FLAGS, "--set", bad])
            self.assertEqual(r.returncode, 2, r.stderr)
            self.assertIn(bad.split("=")[0], r.stderr)


if __name__ == "__main__":
    unittest.main()
