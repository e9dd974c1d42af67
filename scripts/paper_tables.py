#!/usr/bin/python3
"""docs/RESULTS.md from the runs of scripts/paper-tables.sh: Table II (ATE per sequence and method,
SE(3)-aligned as the paper, and the refined trajectory georeferenced without alignment) and
Table III (mean time per submodule), mean and spread over the seeds, beside the paper's figures.

Every figure comes from a run's evaluate/report.json, odometry/diagnostics.json,
odometry/vio_diagnostics.json, refine/report.json or manifest.json; a run that is missing or failed
is counted as missing (n below the number of seeds), never filled in."""
import argparse
import json
import os
import platform
import statistics
from pathlib import Path

from report import dig  # scripts/report.py, beside this file

METHODS = {"lio": "MetroLIO", "vio": "MetroVIO", "fused": "MetroLoc"}
# The paper's Table II, ATE after SE(3) alignment (m), as quoted in issues 5 and 8 and docs/ODOMETRY.md;
# the figures not quoted there (rotations, exp3 for LIO and VIO) are left out rather than guessed.
PAPER_ATE_M = {("exp1-crossover-station", "lio"): 0.58, ("exp1-crossover-station", "vio"): 1.74,
               ("exp1-crossover-station", "fused"): 0.63, ("exp2-structured-tunnel", "lio"): 4.75,
               ("exp2-structured-tunnel", "vio"): 7.62, ("exp2-structured-tunnel", "fused"): 1.92,
               ("exp3-long-run", "fused"): 5.62}
# The paper's Table III as quoted in issues 5 and 8: time per frame on an i9-10980HK (ms).
PAPER_TIME = {"lio": "32-37", "vio": "19-21"}
PAPER_IMU_UPDATE_MS = 0.5  # Table III, IMUODOM
LIO_STEPS = ("time_deskew_ms", "time_features_ms", "time_match_ms", "time_solve_ms", "time_total_ms")
VIO_STEPS = ("time_track_ms", "time_depth_ms", "time_solve_ms", "time_marginalize_ms", "time_total_ms")


def load(path):
    try:
        return json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None


def last_error(run, stage):
    """The last line a failed stage wrote on stderr (paper-tables.sh keeps it in RUN/<stage>.stderr)."""
    err = run / f"{stage}.stderr"
    lines = err.read_text().strip().splitlines() if err.is_file() else []
    return lines[-1] if lines else ""


def stat(values, spec="{:.3f}"):
    v = [x for x in values if isinstance(x, (int, float))]
    if not v:
        return "–"
    if len(v) == 1:
        return spec.format(v[0]) + " (n=1)"
    return f"{spec.format(statistics.mean(v))} ± {spec.format(statistics.stdev(v))} (n={len(v)})"


def revisions(runs, presets, seeds, modes):
    """The git revisions of the stage binaries that made the runs (their manifests), not of the tree now."""
    revs = set()
    for preset in presets:
        for seed in seeds:
            for mode in modes:
                for stage in ("odometry", "refine", "evaluate"):
                    rev = dig(load(runs / f"{preset}-{seed}" / mode / stage / "manifest.json"), "tool", "git_revision")
                    if rev:
                        revs.add(rev)
    return ", ".join(sorted(revs)) or "unknown"


def machine(revs):
    cpu = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    load = " ".join(f"{x:.1f}" for x in os.getloadavg())
    return (f"{cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()}; stages built from git {revs}; "
            f"load average when the tables were written {load}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", required=True)
    ap.add_argument("--seeds", required=True)
    ap.add_argument("--presets", required=True)
    ap.add_argument("--modes", required=True)
    ap.add_argument("--commands", required=True, help="the log of the commands that made the runs")
    ap.add_argument("--invocation", default="scripts/paper-tables.sh")
    ap.add_argument("--out", required=True)
    ap.add_argument("--notes", default=str(Path(__file__).resolve().parent.parent / "docs" / "RESULTS-notes.md"),
                    help="markdown put after the comparison with the paper: why the shortfalls (default docs/RESULTS-notes.md)")
    a = ap.parse_args()
    runs, seeds, presets, modes = Path(a.runs), a.seeds.split(), a.presets.split(), a.modes.split()

    notes, t2, t3, against = [], [], [], []
    for preset in presets:
        for mode in modes:
            ate, rot, ref, lio, vio, refine_s = [], [], [], {k: [] for k in LIO_STEPS}, {k: [] for k in VIO_STEPS}, []
            cpu_frame, realtime, imu_update = [], [], []
            missing = []
            for seed in seeds:
                run = runs / f"{preset}-{seed}" / mode
                ev = load(run / "evaluate" / "report.json")
                if ev is None:
                    missing.append(f"seed {seed}: {last_error(run, 'odometry') or last_error(run, 'evaluate') or 'not run'}")
                    continue
                # VIO alone makes no LiDAR features, which the refinement needs: not refined, said once below.
                if mode != "vio" and not (run / "refine" / "manifest.json").is_file():
                    missing.append(f"seed {seed}, refine: {last_error(run, 'refine') or 'not run'}")
                al = dig(ev, "trajectories", "odometry_frames", "against_truth", "se3_aligned", "ape")
                ate.append(dig(al, "rmse"))
                rot.append(dig(al, "rotation_deg", "rmse"))
                ref.append(dig(ev, "trajectories", "refine", "against_truth", "georeferenced", "ape", "rmse"))
                d = load(run / "odometry" / "diagnostics.json")
                for k in LIO_STEPS:
                    col = dig(d, "columns", k)
                    if col:
                        lio[k].append(statistics.mean(col))
                # The IMU odometry update (fused mode): the median over the LiDAR frames (wall, ms), as
                # a run paused for a while (SIGSTOP) would make a mean meaningless.
                col = dig(d, "columns", "fused_time_ms")
                if mode == "fused" and col:
                    imu_update.append(statistics.median(col))
                v = load(run / "odometry" / "vio_diagnostics.json")
                for k in VIO_STEPS:
                    col = dig(v, "columns", k)
                    if col:
                        vio[k].append(statistics.mean(col))
                refine_s.append(dig(load(run / "refine" / "manifest.json"), "wall_s"))
                # The odometry stage's CPU time per LiDAR frame and against the recording's length:
                # what the machine's load does not inflate (the per-step columns are wall times).
                om = load(run / "odometry" / "manifest.json")
                t = dig(d, "columns", "t_s") or dig(v, "columns", "t_s")
                frames = len(dig(d, "columns", "t_s") or []) or dig(om, "counts", "frames")
                cpu = dig(om, "cpu_s")
                if mode == "vio":  # VIO alone has no LiDAR frames: per image
                    frames = len(dig(v, "columns", "t_s") or [])
                if isinstance(cpu, (int, float)) and frames:
                    cpu_frame.append(1000.0 * cpu / frames)
                if isinstance(cpu, (int, float)) and t and len(t) > 1 and cpu > 0:
                    realtime.append((t[-1] - t[0]) / cpu)
            if missing:
                notes.append(f"{preset}, {mode}: " + "; ".join(missing))
            paper = PAPER_ATE_M.get((preset, mode))
            name = f"{preset}, {METHODS.get(mode, mode)}"
            if paper and ate:
                m = statistics.mean(ate)
                worst = max(ate)
                verdict = "better than the paper" if worst < paper else ("short of the paper on its worst seed" if m < paper else "**short of the paper**")
                against.append(f"{name}: ATE {m:.3f} m (worst seed {worst:.3f} m) against the paper's {paper:.2f} m: {verdict}.")
            if mode in PAPER_TIME and cpu_frame:
                lo, hi = (float(x) for x in PAPER_TIME[mode].split("-"))
                c = statistics.mean(cpu_frame)
                unit = "image" if mode == "vio" else "LiDAR frame"
                verdict = "within or below the paper's range" if c <= hi else "**slower than the paper**"
                against.append(f"{name}: {c:.1f} ms of CPU {'an' if unit == 'image' else 'a'} {unit} against the paper's {PAPER_TIME[mode]} ms: {verdict}.")
            if mode == "fused" and imu_update:
                u = statistics.mean(imu_update)
                against.append(f"{name}: IMU odometry update {u:.2f} ms (median a frame) against the paper's "
                               f"{PAPER_IMU_UPDATE_MS} ms: " + ("within the paper's." if u <= PAPER_IMU_UPDATE_MS else "**slower than the paper**."))
            if mode == "fused" and realtime:
                r = statistics.mean(realtime)
                against.append(f"{name}: {r:.2f}x real time in CPU: " +
                               ("faster than real time on one core." if r > 1 else "**slower than real time on one core**."))
            t2.append([preset, METHODS.get(mode, mode), stat(ate), stat(rot), f"{paper:.2f}" if paper else "–", stat(ref)])
            # The total per frame: the LiDAR frame's in lio, the image's in vio (the fused mode: its LIO frame's).
            total = (vio if mode == "vio" else lio)["time_total_ms"]
            t3.append([preset, METHODS.get(mode, mode), *(stat(lio[k], "{:.1f}") for k in LIO_STEPS[:-1]),
                       *(stat(vio[k], "{:.1f}") for k in VIO_STEPS[:-1]),
                       stat(total, "{:.1f}"), PAPER_TIME.get(mode, "–"), stat(imu_update, "{:.2f}"),
                       f"{PAPER_IMU_UPDATE_MS}" if mode == "fused" else "–", stat(cpu_frame, "{:.1f}"),
                       stat(realtime, "{:.2f}"), stat(refine_s, "{:.0f}")])

    def table(head, rows):
        return "\n".join(["| " + " | ".join(head) + " |", "|" + "---|" * len(head)] + ["| " + " | ".join(r) + " |" for r in rows])

    commands = Path(a.commands).read_text().strip() if Path(a.commands).is_file() else ""
    md = [
        "# Results: the paper's Tables II and III on the simulator",
        "",
        f"Made by `{a.invocation}` (scripts/paper-tables.sh, scripts/paper_tables.py): the presets "
        f"{', '.join(f'`{p}`' for p in presets)} on seeds {', '.join(seeds)}, `metroloc-odometry` in modes "
        f"{', '.join(f'`{m}`' for m in modes)}, `metroloc-refine` after each, `metroloc-evaluate --run`. "
        "Mean ± sample standard deviation over the seeds (n: the seeds that completed), not the best seed.",
        "",
        f"Machine: {machine(revisions(runs, presets, seeds, modes))}.",
        "",
        "## Table II: ATE",
        "",
        "Odometry: `odometry/frames.tum` against the truth after SE(3) alignment, as the paper; refined: "
        "`refine/trajectory.tum` georeferenced (through the RTK start, no alignment), which the paper does not report; none in the MetroVIO rows, as VIO alone makes no LiDAR features, which the refinement needs. "
        "The paper's figures are those quoted in issues 5 and 8 (MetroLIO, MetroVIO, MetroLoc); the others are not "
        "quoted there and are left blank.",
        "",
        table(["sequence", "method", "ATE SE(3) (m)", "rotation SE(3) (deg)", "paper ATE (m)", "refined, unaligned (m)"], t2),
        "",
        "## Table III: mean time per submodule",
        "",
        "Per LiDAR frame (LIO: de-skew, features, matching, solve) and per image (VIO: tracking, LiDAR depth, solve, "
        "marginalisation), ms, the mean over the frames of a run, then over the seeds; the IMU odometry update (fused: "
        "`ImuCentricFuser::addState`, the window solve and marginalisation a LiDAR frame, the paper's IMUODOM): the median "
        "over the frames of a run, then the mean over the seeds; refine: the stage's wall time (s). "
        "The paper's per-frame totals on an i9-10980HK as quoted in issues 5 and 8. The step columns are wall "
        "times, which a loaded machine inflates; `CPU per frame` (the odometry stage's CPU time over its LiDAR "
        "frames, ms; per image in `vio` mode) and `x real time` (the recording's length over that CPU time) are not "
        "inflated by the load.",
        "",
        table(["sequence", "method", "deskew", "features", "match", "LIO solve", "track", "depth", "VIO solve", "marginalize",
               "total per frame", "paper total", "IMU odometry update", "paper IMUODOM", "CPU per frame", "x real time",
               "refine (s)"], t3),
        "",
    ]
    md += ["## Against the paper", "", "Computed from the tables above (means over the seeds); the paper's machine is an "
           "18-core i9-10980HK, this one 2 virtual cores.", "", *(f"- {x}" for x in against), ""]
    if a.notes and Path(a.notes).is_file():
        md += [Path(a.notes).read_text().strip(), ""]
    if notes:
        md += ["## Missing or failed runs", "", *(f"- {n}" for n in notes), ""]
    md += ["## Commands", "", "```", commands or "(none logged: every stage was already done)", "```", ""]
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text("\n".join(md))


if __name__ == "__main__":
    main()
