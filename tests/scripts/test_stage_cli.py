"""The stage contract on the command line: --help, --version, exit codes, errors that name the key."""
import unittest

from common import BIN, STAGES, TmpCase, fake_bin, make_run


class StageCli(TmpCase):
    def setUp(self):
        super().setUp()
        self.bin = fake_bin(self.tmp)
        self.run_dir = make_run(self.tmp)

    def test_every_built_stage_answers_help_and_version(self):
        exes = sorted(BIN.glob("metroloc-*"))
        self.assertTrue(exes, f"no metroloc-* executables in {BIN}")
        for exe in exes + [self.bin / f"metroloc-{s}" for s in STAGES]:
            with self.subTest(exe=exe.name):
                r = self.run_cmd([exe, "--help"])
                self.assertEqual(r.returncode, 0, r.stderr)
                self.assertIn("--run", r.stdout)
                self.assertIn("--set", r.stdout)
                r = self.run_cmd([exe, "--version"])
                self.assertEqual(r.returncode, 0, r.stderr)
                self.assertRegex(r.stdout, r"^metroloc-[a-z]+ \d+\.\d+\.\d+ \(git ")

    def test_wrong_set_key_exits_2_names_the_key_and_writes_nothing(self):
        r = self.run_cmd([self.bin / "metroloc-ingest", "--run", self.run_dir, "--set", "ingest.gap_factr=2"])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("ingest.gap_factr", r.stderr)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1, "one line of error")
        self.assertFalse((self.run_dir / "ingest").exists())
        self.assertFalse((self.run_dir / "ingest.tmp").exists())

    def test_wrong_type_in_run_config_names_file_line_and_key(self):
        (self.run_dir / "config.yaml").write_text("ingest:\n  gap_factor: lots\n")
        r = self.run_cmd([self.bin / "metroloc-ingest", "--run", self.run_dir])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn(f"{self.run_dir}/config.yaml:2", r.stderr)
        self.assertIn("ingest.gap_factor", r.stderr)

    def test_unknown_key_in_config_file(self):
        cfg = self.tmp / "night.yaml"
        cfg.write_text("export:\n  voxel_leaf_m: 0.05\nrefin:\n  outer_rounds: 2\n")
        r = self.run_cmd([BIN / "metroloc-config", "--run", self.run_dir, "--all", "--config", cfg])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn(f"{cfg}:3", r.stderr)
        self.assertIn("'refin'", r.stderr)

    def test_usage_errors_exit_2(self):
        exe = self.bin / "metroloc-ingest"
        self.assertEqual(self.run_cmd([exe]).returncode, 2)  # --run missing
        self.assertEqual(self.run_cmd([exe, "--run", self.run_dir, "--bogus"]).returncode, 2)
        self.assertEqual(self.run_cmd([exe, "--run", self.run_dir, "--threads", "-1"]).returncode, 2)
        self.assertEqual(self.run_cmd([exe, "--run", self.run_dir, "--config", self.tmp / "nope.yaml"]).returncode, 2)

    def test_missing_input_exits_3_and_names_it(self):
        r = self.run_cmd([self.bin / "metroloc-refine", "--run", self.run_dir])
        self.assertEqual(r.returncode, 3, r.stderr)
        self.assertIn("odometry/manifest.json", r.stderr)
        self.assertFalse((self.run_dir / "refine").exists())
        self.assertFalse((self.run_dir / "refine.tmp").exists())

    def test_missing_run_folder_exits_3(self):
        r = self.run_cmd([self.bin / "metroloc-ingest", "--run", self.tmp / "no-such-run"])
        self.assertEqual(r.returncode, 3, r.stderr)
        self.assertIn("no-such-run", r.stderr)

    def test_quiet_prints_nothing_on_success(self):
        r = self.run_cmd([self.bin / "metroloc-ingest", "--run", self.run_dir, "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(r.stderr, "")
        r = self.run_cmd([self.bin / "metroloc-odometry", "--run", self.run_dir])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("done", r.stderr)


if __name__ == "__main__":
    unittest.main()
