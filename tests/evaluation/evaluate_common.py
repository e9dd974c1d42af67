"""Shared by the metroloc-evaluate script tests: where the build, the source and the shared data are."""
import json
import os
import subprocess
from pathlib import Path

HERE = Path(__file__).resolve().parent
SOURCE = Path(os.environ.get("METROLOC_SOURCE", HERE.parents[1]))
BUILD = Path(os.environ.get("METROLOC_BUILD", SOURCE / "build"))
SHARED = Path(os.environ.get("METROLOC_SHARED", SOURCE.parent / "shared"))
EVALUATE = BUILD / "bin" / "metroloc-evaluate"
TRAJECTORIES = SHARED / "data" / "trajectories"
SCHEMA = SOURCE / "output_schema" / "evaluate_standalone.schema.json"


def run_evaluate(*args):
    return subprocess.run([str(EVALUATE), "--quiet", *[str(a) for a in args]], capture_output=True, text=True, timeout=120)


def evaluate_json(testcase, *args):
    r = run_evaluate(*args)
    testcase.assertEqual(r.returncode, 0, r.stderr)
    return json.loads(r.stdout)
