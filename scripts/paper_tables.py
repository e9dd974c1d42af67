#!/usr/bin/python3
"""docs/RESULTS.md from the runs of scripts/paper-tables.sh: Table II (ATE per sequence and method,
SE(3)-aligned as the paper, and the refined trajectory georeferenced without alignment) and
Table III (mean time per submodule), mean and spread over the seeds, beside the paper's figures.

Every figure comes from a run's evaluate/report.json, odometry/diagnostics.json,
odometry/vio_diagnostics.json, refine/report.json or manifest.json; a run that is missing or failed
is counted as missing (n below the number of seeds), never filled in.

With --records DIR, each run's figures are also kept as one small JSON record,
DIR/<preset>-<seed>-<mode>.json (the figures above, the revisions of the binaries that made them and
the commands), and a run whose folder is gone is taken from its record: the tables can then be
completed over several sessions, a preset or a seed at a time, after the runs (gigabytes) are
deleted. The records say which binaries made them, and so do the tables."""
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


def run_revisions(run):
    """The git revisions of the stage binaries that made a run (their manifests), not of the tree now."""
    revs = set()
    for stage in ("odometry", "refine", "evaluate"):
        rev = dig(load(run / stage / "manifest.json"), "tool", "git_revision")
        if rev:
            revs.add(rev)
    return sorted(revs)


def run_record(run, preset, seed, mode, log_lines):
    """The figures the tables take from one run folder (preset-seed/mode), as a record."""
    rec = {"preset": preset, "seed": seed, "mode": mode, "error": None, "refine_error": None}
    base = str(run.parent)
    rec["commands"] = [l for l in log_lines if f"--run {base} " in l + " " or f"--run {base}/{mode} " in l + " "]
    rec["revisions"] = run_revisions(run)
    ev = load(run / "evaluate" / "report.json")
    if ev is None:
        rec["error"] = last_error(run, "odometry") or last_error(run, "evaluate") or "not run"
        return rec
    # VIO alone makes no LiDAR features, which the refinement needs: not refined, said once in the tables.
    if mode != "vio" and not (run / "refine" / "manifest.json").is_file():
        rec["refine_error"] = last_error(run, "refine") or "not run"
    al = dig(ev, "trajectories", "odometry_frames", "against_truth", "se3_aligned", "ape")
    rec["ate_m"] = dig(al, "rmse")
    rec["rot_deg"] = dig(al, "rotation_deg", "rmse")
    rec["refined_m"] = dig(ev, "trajectories", "refine", "against_truth", "georeferenced", "ape", "rmse")
    d = load(run / "odometry" / "diagnostics.json")
    rec["lio_steps_ms"] = {k: statistics.mean(dig(d, "columns", k)) for k in LIO_STEPS if dig(d, "columns", k)}
    # The IMU odometry update (fused mode): the median over the LiDAR frames (wall, ms), as a run
    # paused for a while (SIGSTOP) would make a mean meaningless.
    col = dig(d, "columns", "fused_time_ms")
    rec["imu_update_ms"] = statistics.median(col) if mode == "fused" and col else None
    v = load(run / "odometry" / "vio_diagnostics.json")
    rec["vio_steps_ms"] = {k: statistics.mean(dig(v, "columns", k)) for k in VIO_STEPS if dig(v, "columns", k)}
    rec["refine_wall_s"] = dig(load(run / "refine" / "manifest.json"), "wall_s")
    # The odometry stage's CPU time per LiDAR frame and against the recording's length: what the
    # machine's load does not inflate (the per-step columns are wall times).
    om = load(run / "odometry" / "manifest.json")
    t = dig(d, "columns", "t_s") or dig(v, "columns", "t_s")
    frames = len(dig(d, "columns", "t_s") or []) or dig(om, "counts", "frames")
    cpu = dig(om, "cpu_s")
    if mode == "vio":  # VIO alone has no LiDAR frames: per image
        frames = len(dig(v, "columns", "t_s") or [])
    rec["cpu_frame_ms"] = 1000.0 * cpu / frames if isinstance(cpu, (int, float)) and frames else None
    rec["realtime"] = (t[-1] - t[0]) / cpu if isinstance(cpu, (int, float)) and t and len(t) > 1 and cpu > 0 else None
    return rec


def records_for(runs, presets, seeds, modes, log_lines, keep):
    """A record for every preset, seed and mode: from its run folder when there is one (and then
    kept in `keep`), else from `keep`, else a record of a run not made."""
    out = {}
    for preset in presets:
        for seed in seeds:
            for mode in modes:
                run = runs / f"{preset}-{seed}" / mode
                name = f"{preset}-{seed}-{mode}.json"
                if run.is_dir():
                    rec = run_record(run, preset, seed, mode, log_lines)
                    if keep is not None and rec["error"] != "not run":
                        keep.mkdir(parents=True, exist_ok=True)
                        (keep / name).write_text(json.dumps(rec, indent=1, sort_keys=True) + "\n")
                elif keep is not None and (keep / name).is_file():
                    rec = json.loads((keep / name).read_text())
                else:
                    rec = {"preset": preset, "seed": seed, "mode": mode, "error": "not run", "refine_error": None,
                           "commands": [], "revisions": []}
                out[(preset, seed, mode)] = rec
    return out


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
    ap.add_argument("--records", help="keep each run's figures here as a JSON record, and take runs no longer on disk from it")
    ap.add_argument("--notes", default=str(Path(__file__).resolve().parent.parent / "docs" / "RESULTS-notes.md"),
                    help="markdown put after the comparison with the paper: why the shortfalls (default docs/RESULTS-notes.md)")
    a = ap.parse_args()
    runs, seeds, presets, modes = Path(a.runs), a.seeds.split(), a.presets.split(), a.modes.split()

    log_lines = Path(a.commands).read_text().splitlines() if Path(a.commands).is_file() else []
    records = records_for(runs, presets, seeds, modes, log_lines, Path(a.records) if a.records else None)
    notes, t2, t3, against = [], [], [], []
    for preset in presets:
        for mode in modes:
            ate, rot, ref, lio, vio, refine_s = [], [], [], {k: [] for k in LIO_STEPS}, {k: [] for k in VIO_STEPS}, []
            cpu_frame, realtime, imu_update = [], [], []
            missing = []
            for seed in seeds:
                rec = records[(preset, seed, mode)]
                if rec["error"] is not None:
                    missing.append(f"seed {seed}: {rec['error']}")
                    continue
                if rec["refine_error"] is not None:
                    missing.append(f"seed {seed}, refine: {rec['refine_error']}")
                ate.append(rec["ate_m"])
                rot.append(rec["rot_deg"])
                ref.append(rec["refined_m"])
                for k in LIO_STEPS:
                    if k in rec["lio_steps_ms"]:
                        lio[k].append(rec["lio_steps_ms"][k])
                for k in VIO_STEPS:
                    if k in rec["vio_steps_ms"]:
                        vio[k].append(rec["vio_steps_ms"][k])
                for dst, key in ((imu_update, "imu_update_ms"), (refine_s, "refine_wall_s"), (cpu_frame, "cpu_frame_ms"),
                                 (realtime, "realtime")):
                    if rec[key] is not None:
                        dst.append(rec[key])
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

    # The commands: the log's, and those of the runs taken from their records (their folders gone).
    commands = "\n".join(log_lines).strip()
    kept = [l for r in records.values() for l in r["commands"] if l not in log_lines]
    if kept:
        commands = "\n".join(["# from the records in " + a.records + " (runs no longer on disk):", *dict.fromkeys(kept),
                               *([commands] if commands else [])])
    revs = ", ".join(sorted({v for r in records.values() for v in r["revisions"]})) or "unknown"
    md = [
        "# Results: the paper's Tables II and III on the simulator",
        "",
        f"Made by `{a.invocation}` (scripts/paper-tables.sh, scripts/paper_tables.py): the presets "
        f"{', '.join(f'`{p}`' for p in presets)} on seeds {', '.join(seeds)}, `metroloc-odometry` in modes "
        f"{', '.join(f'`{m}`' for m in modes)}, `metroloc-refine` after each, `metroloc-evaluate --run`. "
        "Mean ± sample standard deviation over the seeds (n: the seeds that completed), not the best seed.",
        "",
        f"Machine: {machine(revs)}.",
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
