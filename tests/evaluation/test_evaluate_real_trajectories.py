"""metroloc-evaluate on the real trajectories in ../shared/data/trajectories (KITTI 00, TUM fr2/desk,
EuRoC V1_02) against an independent numpy/scipy reimplementation of evo's and the KITTI devkit's
definitions (evo_reference.py), and against evo's one published figure. Every printed output is
also validated against output_schema/evaluate_standalone.schema.json."""
import json
import math
import unittest

import jsonschema

import evo_reference
from evaluate_common import EVALUATE, SCHEMA, TRAJECTORIES, evaluate_json

# The acceptance asks for 1e-6 relative; the two implementations agree far closer than that, so the
# test holds them to 1e-9 (and 1e-12 absolute for figures at zero).
REL = 1e-9
ABS = 1e-12

KITTI_GT = ("KITTI_00_gt.txt", "kitti")
CASES = {
    # name: (estimate, reference, options)
    "kitti_orb_se3": (("KITTI_00_ORB.txt", "kitti"), KITTI_GT, dict(align="se3", drift=True)),
    "kitti_orb_none_rpe_100m": (("KITTI_00_ORB.txt", "kitti"), KITTI_GT, dict(align="none", delta=100, unit="m")),
    "kitti_orb_sim3_rpe_10frames": (("KITTI_00_ORB.txt", "kitti"), KITTI_GT, dict(align="sim3", delta=10)),
    "kitti_sptam_se3": (("KITTI_00_SPTAM.txt", "kitti"), KITTI_GT, dict(align="se3", drift=True)),
    "kitti_sptam_sim3_rpe_50m": (("KITTI_00_SPTAM.txt", "kitti"), KITTI_GT, dict(align="sim3", delta=50, unit="m")),
    "fr2_desk_se3": (("fr2_desk_ORB.txt", "tum"), ("fr2_desk_groundtruth.txt", "tum"), dict(align="se3")),
    "fr2_desk_sim3_rpe_0.5m": (("fr2_desk_ORB.txt", "tum"), ("fr2_desk_groundtruth.txt", "tum"),
                               dict(align="sim3", delta=0.5, unit="m")),
    "fr2_desk_none_tight_association": (("fr2_desk_ORB.txt", "tum"), ("fr2_desk_groundtruth.txt", "tum"),
                                        dict(align="none", max_diff=0.002)),
    "v102_se3": (("V102.txt", "tum"), ("V102_groundtruth.csv", "euroc"), dict(align="se3")),
    "v102_sim3_rpe_1m": (("V102.txt", "tum"), ("V102_groundtruth.csv", "euroc"), dict(align="sim3", delta=1, unit="m")),
}


def command_line(est, ref, opts):
    args = ["--est", TRAJECTORIES / est[0], "--est-format", est[1], "--ref", TRAJECTORIES / ref[0],
            "--ref-format", ref[1], "--align", opts.get("align", "se3"),
            "--rpe-delta", opts.get("delta", 1), "--rpe-unit", opts.get("unit", "frames"),
            "--max-diff", opts.get("max_diff", 0.01)]
    if opts.get("drift"):
        args.append("--kitti-drift")
    return args


class RealTrajectories(unittest.TestCase):
    outputs = {}

    @classmethod
    def setUpClass(cls):
        # The data must be there: a missing copy of shared/ is a failure, not a skip.
        missing = [p for p in ("KITTI_00_gt.txt", "KITTI_00_ORB.txt", "KITTI_00_SPTAM.txt", "fr2_desk_ORB.txt",
                               "fr2_desk_groundtruth.txt", "V102.txt", "V102_groundtruth.csv")
                   if not (TRAJECTORIES / p).is_file()]
        assert not missing, f"missing in {TRAJECTORIES}: {missing} (a copy of shared/ must sit beside the repository)"
        assert EVALUATE.is_file(), f"{EVALUATE} not built"
        schema = json.loads(SCHEMA.read_text())
        jsonschema.Draft202012Validator.check_schema(schema)
        cls.validator = jsonschema.Draft202012Validator(schema)

    def output(self, name):
        if name not in self.outputs:
            est, ref, opts = CASES[name]
            self.outputs[name] = evaluate_json(self, *command_line(est, ref, opts))
        return self.outputs[name]

    def assertStatistics(self, got, want, what):
        self.assertEqual(got["pairs"], want["pairs"], what)
        for key in ("rmse", "mean", "median", "std", "min", "max", "sse"):
            self.assertTrue(math.isclose(got[key], want[key], rel_tol=REL, abs_tol=ABS),
                            f"{what} {key}: metroloc {got[key]!r}, reference {want[key]!r}")

    def test_kitti_00_orb_se3_ape_is_evos_published_figure(self):
        # evo_ape kitti KITTI_00_gt.txt KITTI_00_ORB.txt -a: APE rmse 1.303450 m (printed to 6 decimals).
        got = self.output("kitti_orb_se3")["ape"]["rmse"]
        self.assertLessEqual(abs(got - 1.303450), 5e-7 + 1e-12, got)
        # The reference implementation reproduces it too, which is what makes it a reference.
        want = evo_reference.evaluate(TRAJECTORIES / "KITTI_00_ORB.txt", "kitti", TRAJECTORIES / "KITTI_00_gt.txt",
                                      "kitti", align="se3")["ape"]["rmse"]
        self.assertLessEqual(abs(want - 1.303450), 5e-7 + 1e-12, want)

    def test_kitti_00_orb_drift_is_consistent_with_orbslam2s_published_figures(self):
        # The ORB estimate appears to be ORB-SLAM2's stereo run on KITTI 00, whose paper (Mur-Artal and
        # Tardos, 2017, Table II) gives t_rel 0.70 %, r_rel 0.25 deg/100 m and ATE 1.3 m, to two digits.
        out = self.output("kitti_orb_se3")
        self.assertEqual(round(out["kitti_drift"]["translation_percent"], 2), 0.70)
        self.assertEqual(round(100 * out["kitti_drift"]["rotation_deg_per_m"], 2), 0.25)
        self.assertEqual(round(out["ape"]["rmse"], 1), 1.3)

    def test_every_case_matches_the_independent_reference(self):
        for name, (est, ref, opts) in CASES.items():
            with self.subTest(case=name):
                out = self.output(name)
                want = evo_reference.evaluate(TRAJECTORIES / est[0], est[1], TRAJECTORIES / ref[0], ref[1],
                                              align=opts.get("align", "se3"), delta=opts.get("delta", 1),
                                              unit=opts.get("unit", "frames"), max_diff=opts.get("max_diff", 0.01),
                                              drift=opts.get("drift", False))
                self.assertEqual(out["association"]["pairs"], want["pairs"])
                self.assertStatistics(out["ape"], want["ape"], "APE")
                self.assertStatistics(out["ape"]["rotation_deg"], want["ape_rotation_deg"], "APE rotation")
                self.assertStatistics(out["rpe"], want["rpe"], "RPE")
                self.assertStatistics(out["rpe"]["rotation_deg"], want["rpe_rotation_deg"], "RPE rotation")
                if opts.get("drift"):
                    d = out["kitti_drift"]
                    self.assertEqual(d["segments"], want["kitti_drift"]["segments"])
                    for key in ("translation_percent", "rotation_deg_per_m"):
                        self.assertTrue(math.isclose(d[key], want["kitti_drift"][key], rel_tol=REL), f"drift {key}")
                else:
                    self.assertNotIn("kitti_drift", out)

    def test_association_and_alignment_are_reported(self):
        fr2 = self.output("fr2_desk_se3")
        self.assertEqual(fr2["association"]["method"], "timestamp")
        self.assertEqual(fr2["association"]["max_diff_s"], 0.01)
        self.assertEqual(fr2["estimate"]["poses"], 2893)
        self.assertEqual(fr2["reference"]["poses"], 20957)
        # A tighter window pairs fewer poses.
        self.assertLess(self.output("fr2_desk_none_tight_association")["association"]["pairs"], fr2["association"]["pairs"])
        kitti = self.output("kitti_orb_se3")
        self.assertEqual(kitti["association"], {"method": "index", "pairs": 4541})
        self.assertEqual(kitti["alignment"]["scale"], 1.0)
        self.assertNotEqual(self.output("kitti_orb_sim3_rpe_10frames")["alignment"]["scale"], 1.0)
        self.assertEqual(self.output("kitti_orb_none_rpe_100m")["alignment"]["translation_m"], [0.0, 0.0, 0.0])
        self.assertEqual(self.output("v102_se3")["reference"]["format"], "euroc")

    def test_every_output_validates_against_the_schema(self):
        for name in CASES:
            with self.subTest(case=name):
                self.validator.validate(self.output(name))

    def test_the_schema_rejects_broken_outputs(self):
        good = self.output("kitti_orb_se3")
        broken = [
            {k: v for k, v in good.items() if k != "rpe"},
            dict(good, ape={k: v for k, v in good["ape"].items() if k != "rmse"}),
            dict(good, ape=dict(good["ape"], rmse=-1.0)),
            dict(good, association={"method": "index", "pairs": 4541, "max_diff_s": 0.01}),
            dict(good, alignment=dict(good["alignment"], method="affine")),
            dict(good, rpe=dict(good["rpe"], delta_unit="seconds")),
        ]
        for b in broken:
            with self.assertRaises(jsonschema.ValidationError):
                self.validator.validate(b)


if __name__ == "__main__":
    unittest.main()
