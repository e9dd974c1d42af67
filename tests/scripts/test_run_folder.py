"""The atomic stage folder, end to end: a stage killed halfway leaves no half output."""
import json
import os
import signal
import subprocess
import time
import unittest

from common import TmpCase, fake_bin, make_run


class RunFolder(TmpCase):
    def setUp(self):
        super().setUp()
        self.bin = fake_bin(self.tmp)
        self.run_dir = make_run(self.tmp)
        self.exe = self.bin / "metroloc-ingest"

    def start_hanging(self):
        env = dict(os.environ, METROLOC_FAKE_HANG_S="60")
        p = subprocess.Popen([str(self.exe), "--run", str(self.run_dir), "--quiet"], env=env,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        half = self.run_dir / "ingest.tmp" / "part1.bin"
        deadline = time.time() + 30
        while not half.exists():
            self.assertIsNone(p.poll(), "the stage ended before it was half done")
            self.assertLess(time.time(), deadline, "the stage never got halfway")
            time.sleep(0.02)
        return p

    def complete_run(self):
        r = self.run_cmd([self.exe, "--run", self.run_dir, "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        return json.loads((self.run_dir / "ingest" / "manifest.json").read_text())

    def test_complete_run_commits_folder_with_manifest(self):
        m = self.complete_run()
        self.assertEqual(m["stage"], "ingest")
        self.assertFalse((self.run_dir / "ingest.tmp").exists())
        self.assertEqual(sorted(o["path"] for o in m["outputs"]), ["output.txt", "part1.bin", "part2.bin"])
        self.assertEqual({i["path"] for i in m["inputs"]}, {"input/recording.bag", "input/rig.yaml"})

    def test_killed_first_run_leaves_no_stage_folder(self):
        for sig in (signal.SIGKILL, signal.SIGTERM, signal.SIGINT):
            with self.subTest(signal=sig.name):
                p = self.start_hanging()
                p.send_signal(sig)
                p.wait(timeout=30)
                self.assertNotEqual(p.returncode, 0)
                self.assertFalse((self.run_dir / "ingest").exists(), "a half output became visible")

    def test_killed_rerun_keeps_previous_complete_output(self):
        before = self.complete_run()
        p = self.start_hanging()
        p.kill()
        p.wait(timeout=30)
        after = json.loads((self.run_dir / "ingest" / "manifest.json").read_text())
        self.assertEqual(before, after)
        self.assertEqual(sorted(f.name for f in (self.run_dir / "ingest").iterdir()),
                         ["manifest.json", "output.txt", "part1.bin", "part2.bin"])
        # The next run clears the stale temporary folder and completes.
        self.assertTrue((self.run_dir / "ingest.tmp").exists())
        self.complete_run()
        self.assertFalse((self.run_dir / "ingest.tmp").exists())

    def test_failing_stage_exits_1_keeps_previous_output_and_cleans_up(self):
        before = self.complete_run()
        r = self.run_cmd([self.exe, "--run", self.run_dir], {"METROLOC_FAKE_FAIL": "ingest"})
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("metroloc-ingest: error: told to fail", r.stderr)
        self.assertEqual(before, json.loads((self.run_dir / "ingest" / "manifest.json").read_text()))
        self.assertFalse((self.run_dir / "ingest.tmp").exists())

    def test_second_run_of_the_same_stage_is_refused_while_one_runs(self):
        p = self.start_hanging()
        try:
            r = self.run_cmd([self.exe, "--run", self.run_dir])
            self.assertEqual(r.returncode, 1, r.stderr)
            self.assertIn("already running", r.stderr)
            self.assertTrue((self.run_dir / "ingest.tmp" / "part1.bin").exists(), "the refused run touched the running one")
        finally:
            p.kill()
            p.wait()


if __name__ == "__main__":
    unittest.main()
