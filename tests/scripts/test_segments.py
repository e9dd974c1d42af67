"""The odometry in segments (scripts/odometry_segments.py, docs/ODOMETRY.md "Segments") on a short
simulated run. A one-piece odometry is the other pass the second segment's start state is taken
from; the two segments joined hold every LiDAR frame of the run once, in order, with no gap or
duplicate at the joint, in files the refinement reads; the second segment starts from the state it
is given (moved by a metre, its trajectory moves with it); bad segment settings and state files are
one-line errors naming the key or the file and field."""
import json
import math
import struct
import sys

import jsonschema

from common import BIN, SOURCE, TmpCase

SIM = BIN / "metroloc-simulate"
INGEST = BIN / "metroloc-ingest"
ODOMETRY = BIN / "metroloc-odometry"
REFINE = BIN / "metroloc-refine"
SEGMENTS = SOURCE / "scripts" / "odometry_segments.py"
SHORT = ["--set", "duration_scale=0.3", "--set", "lidar.points_per_frame=15000", "--set", "camera.enabled=false",
         "--quiet", "--threads", "2"]
SEED = 241
OVERLAP_S = 6.0


def tum(path):
    return [[float(x) for x in l.split()] for l in path.read_text().splitlines() if l and not l.startswith("#")]


def validator(name):
    return jsonschema.Draft202012Validator(json.loads((SOURCE / "output_schema" / name).read_text()))


def frame_times(path, magic, header_bytes, count_of, item_bytes):
    """The first f64 of each frame of features.bin or rail_points.bin (formats/README.md)."""
    data = path.read_bytes()
    assert data[:8] == magic, path
    pos, times = 8, []
    while pos < len(data):
        head = data[pos:pos + header_bytes]
        times.append(struct.unpack_from("<d", head)[0])
        pos += header_bytes + count_of(head) * item_bytes
    assert pos == len(data), path
    return times


class Segments(TmpCase):
    def check(self, cmd, code=0):
        r = self.run_cmd(cmd)
        self.assertEqual(r.returncode, code, f"{cmd[0]}: {r.stderr}")
        return r

    def test_two_segments_joined(self):
        whole = self.tmp / "whole"
        self.check([SIM, "--scenario", "demo", "--seed", SEED, "--run", whole, *SHORT])
        self.check([INGEST, "--run", whole, "--quiet", "--threads", "2"])
        self.check([ODOMETRY, "--run", whole, "--quiet", "--threads", "2"])
        # The segmented run: the same recording and ingest.
        run = self.tmp / "seg"
        run.mkdir()
        for d in ("input", "ingest", "truth"):
            (run / d).symlink_to(whole / d)
        self.check([sys.executable, SEGMENTS, "prepare", run, "--segments", "2", "--overlap-s", OVERLAP_S,
                    "--state-from", whole / "odometry", "--biases-from", whole / "odometry"])
        plan = json.loads((run / "segments" / "plan.json").read_text())
        state_file = run / "segments" / "1" / "start_state.json"
        state = json.loads(state_file.read_text())
        validator("odometry_start_state.schema.json").validate(state)
        for k in ("0", "1"):
            self.check([ODOMETRY, "--run", run / "segments" / k, "--quiet", "--threads", "1"])
        self.check([sys.executable, SEGMENTS, "join", run])

        # Complete: every frame of the one-piece odometry, once and in order, nothing else.
        one = tum(whole / "odometry" / "frames.tum")
        joined = tum(run / "odometry" / "frames.tum")
        self.assertEqual([round(r[0], 6) for r in joined], [round(r[0], 6) for r in one])
        diag = json.loads((run / "odometry" / "diagnostics.json").read_text())
        diag_one = json.loads((whole / "odometry" / "diagnostics.json").read_text())
        self.assertEqual(diag["frames"], len(one))
        self.assertEqual(diag["columns"]["frame_index"], diag_one["columns"]["frame_index"])
        validator("odometry_diagnostics.schema.json").validate(diag)
        validator("manifest.schema.json").validate(json.loads((run / "odometry" / "manifest.json").read_text()))
        feats = frame_times(run / "odometry" / "features.bin", b"MLFEAT2\0", 64,
                            lambda h: struct.unpack_from("<I", h, 12)[0], 152)
        self.assertEqual([round(t, 6) for t in feats], [round(r[0], 6) for r in one])
        rails = frame_times(run / "odometry" / "rail_points.bin", b"MLRAIL1\0", 24,
                            lambda h: sum(struct.unpack_from("<II", h, 12)), 4)
        self.assertEqual(len(rails), len(one))
        self.assertTrue(all(b > a for a, b in zip(rails, rails[1:])))
        # The segments kept frames on both sides of the cut, and the IMU-rate trajectory has no gap or
        # repeat at it.
        cut = plan["t_first_imu_s"] + plan["segments"][1]["keep_from_s"]
        seg = json.loads((run / "odometry" / "segments.json").read_text())
        self.assertTrue(all(n > 20 for n in seg["frames_kept"]), seg["frames_kept"])
        rate = [r[0] for r in tum(run / "odometry" / "trajectory.tum")]
        steps = [b - a for a, b in zip(rate, rate[1:])]
        self.assertGreater(min(steps), 0)
        median = sorted(steps)[len(steps) // 2]
        near_cut = [s for t, s in zip(rate, steps) if abs(t - cut) < 1.0]
        self.assertTrue(near_cut and max(near_cut) < 1.5 * median, (max(near_cut), median))
        self.assertAlmostEqual(rate[0], tum(whole / "odometry" / "trajectory.tum")[0][0], places=6)
        self.assertAlmostEqual(rate[-1], tum(whole / "odometry" / "trajectory.tum")[-1][0], places=6)
        # Both segments in one frame: where they overlap they agree to a few centimetres.
        joint = seg["joints"][0]
        self.assertGreater(joint["common_frames"], 40)
        self.assertLess(joint["position_difference_m"]["at_cut"], 0.05, joint)
        print(f"\njoint: {joint['common_frames']} common frames, poses {joint['position_difference_m']['at_cut'] * 1e3:.1f} mm "
              f"apart at the cut (max {joint['position_difference_m']['max'] * 1e3:.1f} mm)")

        # The second segment starts from its state: its first pose is the given one carried 0.1-0.2 s
        # by the IMU, i.e. the one-piece pass's pose at that frame.
        first = tum(run / "segments" / "1" / "odometry" / "frames.tum")[0]
        ref = min(one, key=lambda r: abs(r[0] - first[0]))
        self.assertLess(abs(ref[0] - first[0]), 1e-6)
        self.assertLess(math.dist(first[1:4], ref[1:4]), 0.02)
        print(f"segment 1's first pose: {math.dist(first[1:4], ref[1:4]) * 1e3:.1f} mm from the one-piece pass's")
        self.assertTrue(first[0] - state["t_s"] > 0 and first[0] - state["t_s"] < 0.25)
        m1 = json.loads((run / "segments" / "1" / "odometry" / "manifest.json").read_text())
        self.assertIn("start_state.json", [i["path"] for i in m1["inputs"]])
        # Moved a metre east, it starts a metre east and stays there (a short window).
        moved = dict(state, p_world_imu_m=[state["p_world_imu_m"][0] + 1.0, *state["p_world_imu_m"][1:]])
        (run / "moved.json").write_text(json.dumps(moved))
        w = plan["segments"][1]["start_s"]
        out = self.check([ODOMETRY, "--run", run / "segments" / "1", "--quiet", "--threads", "1",
                          "--set", "odometry.segment.start_state=../../moved.json",
                          "--set", f"odometry.segment.end_s={w + 3.0}"])
        got = tum(run / "segments" / "1" / "odometry" / "frames.tum")
        self.assertGreater(len(got), 20)
        by_t = {round(r[0], 6): r for r in one}
        for r in (got[0], got[-1]):
            o = by_t[round(r[0], 6)]
            self.assertAlmostEqual(r[1] - o[1], 1.0, delta=0.03)
            self.assertLess(math.hypot(r[2] - o[2], r[3] - o[3]), 0.03)

        # The joined folder is what the refinement reads.
        self.check([REFINE, "--run", run, "--quiet", "--threads", "2", "--set", "refine.uncertainty_every=0"])
        self.assertEqual(json.loads((run / "refine" / "report.json").read_text())["odometry_frames"], len(one))

        # Errors: a segment start without a state (usage, naming the key); a state file without its
        # sigmas (input, naming the file and field); segments in another mode.
        seg1 = run / "segments" / "1"
        r = self.check([ODOMETRY, "--run", seg1, "--quiet", "--set", 'odometry.segment.start_state=""'], 2)
        self.assertIn("odometry.segment.start_state", r.stderr)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
        bad = {k: v for k, v in state.items() if k != "sigmas"}
        (run / "bad.json").write_text(json.dumps(bad))
        r = self.check([ODOMETRY, "--run", seg1, "--quiet", "--set", "odometry.segment.start_state=../../bad.json"], 3)
        self.assertIn("bad.json: sigmas: missing", r.stderr)
        r = self.check([ODOMETRY, "--run", seg1, "--quiet", "--set", "odometry.mode=vio"], 2)
        self.assertIn("odometry.segment", r.stderr)
        r = self.check([ODOMETRY, "--run", seg1, "--quiet", "--set", "odometry.segment.end_s=1.0"], 2)
        self.assertIn("odometry.segment.end_s", r.stderr)
