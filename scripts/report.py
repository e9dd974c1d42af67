#!/usr/bin/python3
"""The run's report page: RUN/report/index.html with its plots (PNG, matplotlib) beside it.

Run by metroloc-report (stages/report), which gives it the stage's temporary folder to write and
commits that folder atomically; by hand:

  /usr/bin/python3 scripts/report.py --run RUN --out DIR [--title T] [--section-spacing-m M]
                                     [--max-map-points N] [--error-file FILE]
  /usr/bin/python3 scripts/report.py --run RUN --summary   (for scripts/demo.sh: where, and key figures)

Reads evaluate/report.json (every figure printed comes from it), ingest/report.json (sensor spans
and gaps), odometry/ (trajectory, georef, diagnostics, vio_diagnostics when mode vio), refine/
(trajectory, georef, uncertainty), export/map.json and its LAS tiles, truth/ (trajectory, origin)
when present, and each stage's manifest.json (time, memory). Missing optional inputs (truth/, a
camera, an unavailable section of evaluate's report) give a note on the page. Bad input: one line
"<file>: <field>: <what>" (into --error-file, else stderr) and exit 3. docs/RUN_FOLDER.md.
"""
import argparse
import html
import json
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from pyproj import CRS, Transformer  # noqa: E402

SENSORS = ("lidar", "imu", "camera", "gnss", "wheel")
STAGE_MANIFESTS = (("simulate", "input/manifest.json"), ("ingest", "ingest/manifest.json"),
                   ("odometry", "odometry/manifest.json"), ("refine", "refine/manifest.json"),
                   ("export", "export/manifest.json"), ("evaluate", "evaluate/manifest.json"))
COLOURS = {"truth": "black", "odometry": "tab:orange", "refine": "tab:blue"}


class BadInput(Exception):
    """Exit 3: a missing or malformed input; the message names the file and the field."""


class Doc:
    """A JSON file and typed access to its fields, each error naming the file and the field."""

    def __init__(self, run, rel):
        self.rel = rel
        path = run / rel
        if not path.is_file():
            raise BadInput(f"{rel}: missing")
        try:
            self.data = json.loads(path.read_text())
        except (ValueError, UnicodeDecodeError) as e:
            raise BadInput(f"{rel}: not JSON: {e}") from None

    def get(self, dotted, kind=None, default=KeyError):
        o = self.data
        for key in dotted.split("."):
            if not isinstance(o, dict) or key not in o:
                if default is not KeyError:
                    return default
                raise BadInput(f"{self.rel}: {dotted}: missing")
            o = o[key]
        if kind is not None and not check(o, kind):
            raise BadInput(f"{self.rel}: {dotted}: not {KIND_NAMES[kind]}")
        return o

    def column(self, dotted, n=None):
        """A numeric column (list of numbers or of booleans) as a float array, of length n if given."""
        v = self.get(dotted, list)
        try:
            a = np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            raise BadInput(f"{self.rel}: {dotted}: not a list of numbers") from None
        if n is not None and len(a) != n:
            raise BadInput(f"{self.rel}: {dotted}: {len(a)} values, expected {n}")
        return a


KIND_NAMES = {float: "a number", int: "an integer", list: "a list", dict: "an object", str: "a string", bool: "a boolean"}


def check(o, kind):
    if kind is float:
        return isinstance(o, (int, float)) and not isinstance(o, bool)
    if kind is int:
        return isinstance(o, int) and not isinstance(o, bool)
    return isinstance(o, kind)


def read_tum(run, rel):
    """t and positions (n x 3) of a TUM trajectory."""
    path = run / rel
    if not path.is_file():
        raise BadInput(f"{rel}: missing")
    rows = []
    for i, line in enumerate(path.read_text().splitlines(), 1):
        if not line.strip() or line.startswith("#"):
            continue
        f = line.split()
        try:
            if len(f) != 8:
                raise ValueError
            rows.append([float(x) for x in f[:4]])
        except ValueError:
            raise BadInput(f"{rel}: line {i}: not 't x y z qx qy qz qw'") from None
    if len(rows) < 2:
        raise BadInput(f"{rel}: fewer than two poses")
    a = np.asarray(rows)
    return a[:, 0], a[:, 1:4]


def origin_of(doc, prefix=""):
    return tuple(doc.get(prefix + k, float) for k in ("lat_deg", "lon_deg", "h_m"))


class Frames:
    """ENU frames (each a geodetic origin) to the map's projected CRS, by PROJ."""

    def __init__(self, map_doc):
        self.crs = CRS.from_wkt(map_doc.get("crs.wkt", str))
        self.to_proj = Transformer.from_crs(CRS.from_epsg(4326), self.crs, always_xy=True)
        self.to_geo = Transformer.from_crs(self.crs, CRS.from_epsg(4326), always_xy=True)
        self.origin = origin_of(map_doc, "frame.origin.")
        self.xy0 = np.array(self.to_proj.transform(self.origin[1], self.origin[0]))

    @staticmethod
    def enu_to_geodetic(origin, p):
        lat, lon, h = origin
        t = Transformer.from_pipeline(
            f"+proj=pipeline +step +inv +proj=topocentric +ellps=WGS84 +lat_0={lat!r} +lon_0={lon!r} +h_0={h!r} "
            "+step +inv +proj=cart +ellps=WGS84 +step +proj=unitconvert +xy_in=rad +xy_out=deg")
        lon_deg, lat_deg, hh = t.transform(p[:, 0], p[:, 1], p[:, 2])
        return np.asarray(lon_deg), np.asarray(lat_deg), np.asarray(hh)

    def plan(self, origin, p):
        """Positions in an ENU frame at `origin` to plan coordinates: projected minus the map origin's."""
        lon, lat, h = self.enu_to_geodetic(origin, p)
        x, y = self.to_proj.transform(lon, lat)
        return np.stack([np.asarray(x) - self.xy0[0], np.asarray(y) - self.xy0[1]], axis=1), h


def las_points(run, rel, stride):
    """Every stride-th point of a LAS 1.4 tile (formats 6-8): projected x, y, z and the overlap flag."""
    path = run / rel
    if not path.is_file():
        raise BadInput(f"{rel}: missing (listed in export/map.json)")
    b = np.memmap(path, dtype=np.uint8, mode="r")
    if len(b) < 375 or bytes(b[0:4]) != b"LASF":
        raise BadInput(f"{rel}: not a LAS file")
    u = lambda off, t: np.frombuffer(b[off:off + np.dtype(t).itemsize].tobytes(), dtype=t)[0]  # noqa: E731
    fmt, rec, off = int(b[104]) & 0x3F, int(u(105, "<u2")), int(u(96, "<u4"))
    count = int(u(247, "<u8"))
    if fmt not in (6, 7, 8) or rec < 30 or off + count * rec > len(b):
        raise BadInput(f"{rel}: point format {fmt}, record {rec} B, {count} points: not a complete LAS 1.4 tile")
    scale = np.frombuffer(b[131:155].tobytes(), dtype="<f8")
    offset = np.frombuffer(b[155:179].tobytes(), dtype="<f8")
    dt = np.dtype({"names": ["X", "Y", "Z", "flags"], "formats": ["<i4", "<i4", "<i4", "u1"], "offsets": [0, 4, 8, 15],
                   "itemsize": rec})
    p = np.ndarray((count,), dtype=dt, buffer=b, offset=off)[::max(1, stride)]
    xyz = np.stack([p["X"] * scale[0] + offset[0], p["Y"] * scale[1] + offset[1], p["Z"] * scale[2] + offset[2]], axis=1)
    overlap = (p["flags"] & 0x80) != 0  # LAS 1.4 classification flag bit 3 (overlap), in the flags byte's top bit
    return xyz, overlap


def dig(o, *keys):
    """o[k0][k1]... or None where a key is missing or a level is not an object."""
    for k in keys:
        if not isinstance(o, dict) or k not in o:
            return None
        o = o[k]
    return o


def spans(t, mask):
    """Runs of True in mask over times t, as (t_begin, t_end) pairs."""
    out, start = [], None
    for ti, m in zip(t, mask):
        if m and start is None:
            start = ti
        if not m and start is not None:
            out.append((start, ti))
            start = None
    if start is not None:
        out.append((start, t[-1]))
    return out


def fmt(v, spec="{:.3f}", unit=""):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    return spec.format(v) + unit


class Report:
    def __init__(self, args):
        self.run = Path(args.run)
        self.out = Path(args.out)
        self.args = args
        self.figures = []  # (title, file, caption)
        self.notes = []
        self.sections = []  # html fragments

    # ---- inputs ----
    def load(self):
        r = self.run
        self.ev = Doc(r, "evaluate/report.json")
        self.ingest = Doc(r, "ingest/report.json")
        self.map = Doc(r, "export/map.json")
        self.unc = Doc(r, "refine/uncertainty.json")
        self.diag = Doc(r, "odometry/diagnostics.json")
        self.frames = Frames(self.map)
        self.traj = {}
        for name, rel, geo in (("odometry", "odometry/trajectory.tum", "odometry/georef.json"),
                               ("refine", "refine/trajectory.tum", "refine/georef.json")):
            t, p = read_tum(r, rel)
            self.traj[name] = (t, p, origin_of(Doc(r, geo)))
        self.truth = self.ev.get("truth.available", bool)
        if self.truth:
            t, p = read_tum(r, "truth/trajectory.tum")
            self.traj["truth"] = (t, p, origin_of(Doc(r, "truth/origin.json")))
        else:
            self.notes.append("No ground truth in this run (evaluate: " + html.escape(str(self.ev.get("truth.reason", default="truth/ absent")))
                              + "): no errors against it, no map accuracy histogram; the trajectories are shown without the truth.")
        self.plan = {k: self.frames.plan(v[2], v[1]) for k, v in self.traj.items()}
        # Distance along the refined trajectory, the x axis of the plots by time.
        t, p, _ = self.traj["refine"]
        self.s_of_t_t = t
        self.s_of_t_s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
        ch = self.ev.get("truth.chainage_m", list, default=None) if self.truth else None
        self.s0 = float(ch[0]) if ch and check(ch[0], float) else 0.0
        self.xlabel = "chainage (m)" if self.truth else "distance along the refined trajectory (m)"

    def s_of(self, t):
        return self.s0 + np.interp(np.asarray(t, dtype=float), self.s_of_t_t, self.s_of_t_s)

    # ---- output ----
    def save(self, fig, name, title, caption=""):
        fig.savefig(self.out / name, dpi=90, bbox_inches="tight")
        plt.close(fig)
        self.figures.append((title, name, caption))

    def map_points(self):
        """A sample of the map's core points (plan coordinates, height) over every tile, and the tiles' names."""
        tiles = self.map.get("tiles", list)
        for i, tile in enumerate(tiles):
            if not check(tile, dict) or not check(tile.get("points"), int):
                raise BadInput(f"export/map.json: tiles[{i}].points: missing or not an integer")
            if not check(dig(tile, "files", "las", "path"), str):
                raise BadInput(f"export/map.json: tiles[{i}].files.las.path: missing")
            b = tile.get("bounds")
            if b is not None and not all(check(dig(b, k), list) and len(b[k]) == 3 and all(check(x, float) for x in b[k])
                                         for k in ("min", "max")):
                raise BadInput(f"export/map.json: tiles[{i}].bounds: not null or {{min, max}} of 3 numbers")
        total = sum(t["points"] for t in tiles)
        stride = max(1, total // max(1, self.args.max_map_points))
        xs, zs = [], []
        for tile in tiles:
            rel = tile["files"]["las"]["path"]
            xyz, overlap = las_points(self.run, "export/" + rel, stride)
            xyz = xyz[~overlap]
            xs.append(xyz[:, :2] - self.frames.xy0)
            zs.append(xyz[:, 2])
        if not xs:
            return np.zeros((0, 2)), np.zeros(0), tiles
        return np.concatenate(xs), np.concatenate(zs), tiles

    # ---- plots ----
    def plot_top_view(self, xy, z):
        fig, ax = plt.subplots(figsize=(10, 6))
        if len(xy):
            ax.scatter(xy[:, 0], xy[:, 1], s=0.2, c="0.8", linewidths=0, rasterized=True, label="map points (sample)")
        for name in ("truth", "odometry", "refine"):
            if name in self.plan:
                q = self.plan[name][0]
                ax.plot(q[:, 0], q[:, 1], color=COLOURS[name], lw=1.2, label=name)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("easting from the map origin (m)")
        ax.set_ylabel("northing from the map origin (m)")
        ax.legend(loc="best", markerscale=10)
        ax.grid(alpha=0.3)
        self.save(fig, "top_view.png", "Trajectories over the map (top view)",
                  f"{self.map.get('crs.name', str)}, relative to the map's origin; trajectories from their own georef.json, by PROJ.")

    def plot_errors(self):
        trajs = self.ev.get("trajectories", dict)
        fig, axes = plt.subplots(3, 1, figsize=(10, 7), sharex=True)
        plotted = False
        for name in ("odometry", "refine"):
            g = trajs.get(name, {}).get("against_truth", {}).get("georeferenced", {})
            if not (isinstance(g, dict) and g.get("available")):
                continue
            series = f"trajectories.{name}.against_truth.georeferenced.track_frame.series."
            ch = self.ev.column(series + "chainage_m")
            for ax, axis in zip(axes, ("along", "cross", "vertical")):
                ax.plot(ch, self.ev.column(f"{series}{axis}_m", len(ch)), color=COLOURS[name], lw=1, label=name)
            plotted = True
        if not plotted:
            plt.close(fig)
            self.notes.append("No error along the line: evaluate/report.json has no georeferenced track-frame series.")
            return
        for ax, axis in zip(axes, ("along-track", "cross-track", "vertical")):
            ax.set_ylabel(f"{axis} (m)")
            ax.axhline(0, color="0.5", lw=0.5)
            ax.grid(alpha=0.3)
        axes[0].legend(loc="best")
        axes[-1].set_xlabel("chainage (m)")
        self.save(fig, "errors.png", "Error along the line, against the truth",
                  "Georeferenced (no alignment), in the track frame, one mean per evaluate.chainage_step_m (evaluate/report.json).")

    def plot_uncertainty(self):
        if not self.unc.get("available", bool):
            self.notes.append("No refinement uncertainty: refine/uncertainty.json: " +
                              html.escape(str(self.unc.get("note", default="available false"))))
            return
        t = self.unc.column("columns.t_s")
        s = self.s_of(t)
        fig, ax = plt.subplots(figsize=(10, 3.5))
        for axis, c in (("along", "tab:blue"), ("cross", "tab:green"), ("vertical", "tab:red")):
            ax.plot(s, 100 * self.unc.column(f"columns.sigma_{axis}_m", len(t)), color=c, label=axis)
        ax.set_xlabel(self.xlabel)
        ax.set_ylabel("1 sigma (cm)")
        ax.grid(alpha=0.3)
        ax.legend(loc="best")
        self.save(fig, "uncertainty.png", "Refinement uncertainty along the line",
                  "Marginal position sigma of each keyframe, track frame (refine/uncertainty.json).")

    def ingest_span(self, sensor):
        """(t_first, t_last, gap events, gap count) of a sensor in ingest/report.json, or None if absent."""
        sec = self.ingest.get(f"sensors.{sensor}", dict, default=None)
        if sec is None or sec.get("kept", 0) == 0:
            return None
        base = f"sensors.{sensor}"
        ev = self.ingest.get(base + ".gaps.events", list)
        gaps = []
        for i, e in enumerate(ev):
            if not (isinstance(e, dict) and check(e.get("t_s"), float) and check(e.get("dt_s"), float)):
                raise BadInput(f"ingest/report.json: {base}.gaps.events[{i}]: not {{t_s, dt_s}}")
            gaps.append((e["t_s"], e["t_s"] + e["dt_s"]))
        return (self.ingest.get(base + ".t_first_s", float), self.ingest.get(base + ".t_last_s", float), gaps,
                self.ingest.get(base + ".gaps.count", int))

    @staticmethod
    def minus(span, gaps):
        out, a = [], span[0]
        for g0, g1 in sorted(gaps):
            if g0 > a:
                out.append((a, g0))
            a = max(a, g1)
        if a < span[1]:
            out.append((a, span[1]))
        return out

    def plot_bands(self):
        n = self.diag.get("frames", int)
        rows = []  # (label, [(t0, t1)], colour)
        if n > 0:
            t = self.diag.column("columns.t_s", n)
            planes = self.diag.column("columns.plane_matches", n) > 0
            lines = self.diag.column("columns.line_matches", n) > 0
            rails = (self.diag.column("columns.rail_left_found", n) > 0) & (self.diag.column("columns.rail_right_found", n) > 0)
            degen = self.diag.column("columns.degenerate", n) > 0
            rows += [("LiDAR degenerate", spans(t, degen), "tab:red"),
                     ("LiDAR planes matched", spans(t, planes), "tab:blue"),
                     ("LiDAR lines matched", spans(t, lines), "tab:cyan"),
                     ("LiDAR both rails", spans(t, rails), "tab:purple")]
        else:
            self.notes.append("odometry/diagnostics.json holds no LiDAR frames (odometry mode vio): no LiDAR bands.")
        vio = self.run / "odometry" / "vio_diagnostics.json"
        cam = self.ingest_span("camera")
        if vio.is_file():
            v = Doc(self.run, "odometry/vio_diagnostics.json")
            tv = v.column("columns.t_s")
            few = v.column("columns.too_few_tracked", len(tv)) > 0
            rows.append(("camera tracked (VIO)", spans(tv, ~few), "tab:olive"))
        elif cam:
            rows.append(("camera images (not in lio)", self.minus(cam[:2], cam[2]), "0.6"))
        else:
            self.notes.append("No camera in this recording: no camera band, and the map is not coloured.")
        gnss = self.ingest_span("gnss")
        if gnss:
            fixes = sum(self.ingest.get(f"sensors.gnss.status.{k}", int, default=0) for k in ("fix", "sbas", "gbas"))
            rows.append((f"GNSS ({fixes} fixes)", self.minus(gnss[:2], gnss[2]) if fixes else [], "tab:green"))
        wheel = self.ingest_span("wheel")
        if wheel:
            rows.append(("wheel speed", self.minus(wheel[:2], wheel[2]), "tab:brown"))
        imu = self.ingest_span("imu")
        if imu:
            rows.append(("IMU", self.minus(imu[:2], imu[2]), "tab:gray"))
        fig, ax = plt.subplots(figsize=(10, 0.45 * len(rows) + 1.2))
        for i, (label, sp, colour) in enumerate(rows):
            for a, b in sp:
                s0, s1 = self.s_of([a, b])
                ax.broken_barh([(s0, max(s1 - s0, 0.2))], (i - 0.4, 0.8), color=colour)
        ax.set_yticks(range(len(rows)), [r[0] for r in rows])
        ax.set_ylim(-0.6, len(rows) - 0.4)
        ax.invert_yaxis()
        ax.set_xlabel(self.xlabel)
        ax.grid(axis="x", alpha=0.3)
        self.save(fig, "sensors.png", "What constrained each stretch",
                  "LiDAR rows per odometry frame (odometry/diagnostics.json; degenerate: a direction with less LiDAR "
                  "information than the thresholds); the other sensors where ingest/ has their data, gaps cut out.")

    def plot_gaps(self):
        fig, ax = plt.subplots(figsize=(10, 2.6))
        rows = []
        for i, s in enumerate(SENSORS):
            span = self.ingest_span(s)
            if span is None:
                rows.append(f"{s} (none)")
                continue
            listed = len(span[2])
            rows.append(f"{s} ({span[3]} gaps" + (f", {listed} listed)" if listed < span[3] else ")"))
            s0, s1 = self.s_of(span[:2])
            ax.plot([s0, s1], [i, i], color="0.7", lw=6, solid_capstyle="butt")
            for a, b in span[2]:
                g0, g1 = self.s_of([a, b])
                ax.plot([g0, max(g1, g0 + 0.5)], [i, i], color="tab:red", lw=10, solid_capstyle="butt")
        ax.set_yticks(range(len(rows)), rows)
        ax.invert_yaxis()
        ax.set_xlabel(self.xlabel)
        ax.grid(axis="x", alpha=0.3)
        self.save(fig, "gaps.png", "Sensor gaps (ingest)", "Grey: the sensor's data; red: gaps longer than ingest's threshold (ingest/report.json).")

    def stage_resources(self):
        rows = []
        for stage, rel in STAGE_MANIFESTS:
            if not (self.run / rel).is_file():
                continue
            m = Doc(self.run, rel)
            rows.append((stage, m.get("wall_s", float), m.get("cpu_s", float), m.get("peak_rss_bytes", int) / 2**20))
        if not rows:
            return rows
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.2))
        y = np.arange(len(rows))
        a1.barh(y - 0.2, [r[1] for r in rows], 0.4, label="wall")
        a1.barh(y + 0.2, [r[2] for r in rows], 0.4, label="CPU")
        a1.set_yticks(y, [r[0] for r in rows])
        a1.invert_yaxis()
        a1.set_xlabel("seconds")
        a1.legend(loc="best")
        a2.barh(y, [r[3] for r in rows], 0.6, color="tab:green")
        a2.set_yticks(y, [r[0] for r in rows])
        a2.invert_yaxis()
        a2.set_xlabel("peak memory (MiB)")
        for a in (a1, a2):
            a.grid(axis="x", alpha=0.3)
        self.save(fig, "stages.png", "Time and memory per stage", "From each stage's manifest.json (simulate: input/manifest.json).")
        return rows

    def plot_histogram(self):
        if not self.truth:
            return
        m = self.ev.get("map", dict)
        if not m.get("available"):
            self.notes.append("No map accuracy: evaluate/report.json: map: " + html.escape(str(m.get("reason", "unavailable"))))
            return
        h = self.ev.get("map.distance_m.histogram", dict, default=None)
        if h is None:
            self.notes.append("evaluate/report.json has no map.distance_m.histogram (an older metroloc-evaluate): no histogram.")
            return
        counts = self.ev.column("map.distance_m.histogram.counts")
        bin_m = self.ev.get("map.distance_m.histogram.bin_m", float)
        last = max(1, int(np.nonzero(counts)[0][-1]) + 1 if counts.any() else 1)
        edges = np.arange(last + 1) * bin_m * 100
        fig, ax = plt.subplots(figsize=(10, 3.5))
        ax.stairs(counts[:last], edges, fill=True, color="tab:blue")
        for key, c in (("median", "black"), ("p95", "tab:orange"), ("p99", "tab:red")):
            v = self.ev.get(f"map.distance_m.{key}", default=None)
            if check(v, float):
                ax.axvline(100 * v, color=c, lw=1, ls="--", label=f"{key} {100 * v:.1f} cm")
        ax.set_xlabel("distance of a map point to the true surface (cm)")
        ax.set_ylabel("points")
        ax.legend(loc="best")
        ax.grid(alpha=0.3)
        beyond = self.ev.get("map.distance_m.points_beyond_search", int)
        self.save(fig, "map_accuracy.png", "Map points' distance to the true surface",
                  f"{int(counts.sum())} points in bins of {bin_m * 1000:g} mm; {beyond} beyond the search radius are not shown (evaluate/report.json).")

    def plot_map_views(self, xy, z):
        if not len(xy):
            self.notes.append("The map has no points: no map views.")
            return
        fig, ax = plt.subplots(figsize=(10, 6))
        order = np.argsort(z)
        sc = ax.scatter(xy[order, 0], xy[order, 1], c=z[order], s=0.3, cmap="viridis", linewidths=0, rasterized=True)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("easting from the map origin (m)")
        ax.set_ylabel("northing from the map origin (m)")
        fig.colorbar(sc, ax=ax, label=f"height (m, {self.map.get('crs.heights', str)})")
        self.save(fig, "plan_view.png", "Plan view of the map, coloured by height", "A sample of the LAS tiles' points (export/tiles/).")
        self.plot_sections()

    def plot_sections(self):
        """Cross-sections: every section_spacing_m along the refined trajectory, the map's points in a 20 cm slab."""
        q, _ = self.plan["refine"]
        s = self.s_of_t_s
        spacing = self.args.section_spacing_m
        at = list(np.arange(spacing / 2, s[-1], spacing)) or [s[-1] / 2]
        at = at[: self.args.max_sections]
        tiles = self.map.get("tiles", list)
        fig, axes = plt.subplots(1, len(at), figsize=(min(4 * len(at), 16), 4), squeeze=False)
        for ax, d in zip(axes[0], at):
            i = int(np.clip(np.searchsorted(s, d), 1, len(s) - 1))
            c = q[i]
            j = int(np.clip(np.searchsorted(s, d + 2.0), 0, len(s) - 1))
            k = int(np.clip(np.searchsorted(s, d - 2.0), 0, len(s) - 1))
            u = q[j] - q[k]
            u = u / (np.linalg.norm(u) or 1.0)
            left = np.array([-u[1], u[0]])
            pts = []
            for tile in tiles:
                b = tile.get("bounds")
                if not b or not (b["min"][0] - 20 <= c[0] + self.frames.xy0[0] <= b["max"][0] + 20 and
                                 b["min"][1] - 20 <= c[1] + self.frames.xy0[1] <= b["max"][1] + 20):
                    continue
                xyz, overlap = las_points(self.run, "export/" + tile["files"]["las"]["path"], 1)
                rel = xyz[~overlap, :2] - self.frames.xy0 - c
                keep = (np.abs(rel @ u) < 0.1) & (np.abs(rel @ left) < 15)
                pts.append(np.stack([rel[keep] @ left, xyz[~overlap][keep, 2]], axis=1))
            p = np.concatenate(pts) if pts else np.zeros((0, 2))
            ax.scatter(p[:, 0], p[:, 1], s=0.5, c="tab:blue", linewidths=0, rasterized=True)
            ax.set_aspect("equal", adjustable="datalim")
            ax.set_title(f"at {self.s0 + d:.0f} m ({len(p)} points)")
            ax.set_xlabel("to the left of the track (m)")
            ax.grid(alpha=0.3)
        axes[0][0].set_ylabel(f"height (m, {self.map.get('crs.heights', str)})")
        self.save(fig, "sections.png", "Cross-sections of the map",
                  f"Every {spacing:g} m along the refined trajectory (report.section_spacing_m), the points within 10 cm of the section, looking along the track.")

    # ---- figures (all from evaluate/report.json) ----
    def figures_table(self):
        rows = []
        trajs = self.ev.get("trajectories", dict)
        for name, t in trajs.items():
            if not isinstance(t, dict) or not t.get("available"):
                continue
            a = t.get("against_truth", {})
            if not a.get("available"):
                continue
            g, al, rpe = a.get("georeferenced", {}), a.get("se3_aligned", {}), a.get("rpe", {})
            tf = g.get("track_frame", {})
            rows.append([name, fmt(g.get("ape", {}).get("rmse"), unit=" m"), fmt(al.get("ape", {}).get("rmse"), unit=" m"),
                         fmt(al.get("ape", {}).get("rotation_deg", {}).get("rmse"), unit="°"),
                         *(fmt(tf.get(k, {}).get("rmse_m"), unit=" m") for k in ("along", "cross", "vertical")),
                         fmt(rpe.get("rmse"), unit=" m")])
        out = ""
        if rows:
            out += table(["trajectory", "ATE georeferenced", "ATE SE(3)-aligned", "rotation SE(3)-aligned", "along", "cross",
                          "vertical", "RPE per %s m" % fmt(trajs.get("refine", {}).get("against_truth", {}).get("rpe", {}).get("delta"), "{:g}")], rows)
        m = self.ev.get("map", dict)
        if m.get("available"):
            d, c = m.get("distance_m", {}), m.get("completeness", {})
            out += table(["map points", "tiles", "distance median", "p95", "p99", "within 5 cm", "completeness"],
                         [[str(m.get("points")), str(m.get("tiles")), fmt(d.get("median"), unit=" m"), fmt(d.get("p95"), unit=" m"),
                           fmt(d.get("p99"), unit=" m"), fmt(d.get("within_radius", {}).get("share"), "{:.1%}"),
                           fmt(c.get("value"), "{:.1%}")]])
        r = self.ev.get("rail_extraction", dict, default={})
        if r.get("available"):
            out += table(["rail extraction", "precision", "recall (own rails)", "frames with both rails"],
                         [["", fmt(r.get("precision"), "{:.1%}"), fmt(r.get("recall_own_rails"), "{:.1%}"), fmt(r.get("both_rails_share"), "{:.1%}")]])
        dg = self.ev.get("without_truth.degeneracy", dict, default={})
        if dg.get("available"):
            out += table(["LiDAR degeneracy", "degenerate frames", "stretches", "longest", "total"],
                         [["", f"{dg.get('degenerate_frames')} of {dg.get('frames')}", str(dg.get("stretches_count")),
                           fmt(dg.get("longest_s"), "{:.1f}", " s"), fmt(dg.get("total_s"), "{:.1f}", " s")]])
        return out

    def write(self):
        self.load()
        xy, z, _ = self.map_points()
        self.plot_top_view(xy, z)
        if self.truth:
            self.plot_errors()
        self.plot_uncertainty()
        self.plot_bands()
        self.plot_gaps()
        resources = self.stage_resources()
        self.plot_histogram()
        self.plot_map_views(xy, z)
        title = self.args.title or self.run.resolve().name
        body = [f"<h1>{html.escape(title)}</h1>",
                f"<p>Run folder <code>{html.escape(str(self.run.resolve()))}</code>; evaluated by "
                f"{html.escape(str(self.ev.get('tool.name', default='')))} {html.escape(str(self.ev.get('tool.version', default='')))} "
                f"(git {html.escape(str(self.ev.get('tool.git_revision', default='')))}).</p>"]
        if self.notes:
            body.append("<div class='notes'><b>Notes</b><ul>" + "".join(f"<li>{n}</li>" for n in self.notes) + "</ul></div>")
        body.append("<h2>Key figures (evaluate/report.json)</h2>" + (self.figures_table() or "<p>No accuracy figures (no truth).</p>"))
        if resources:
            body.append("<h2>Stages</h2>" + table(["stage", "wall", "CPU", "peak memory"],
                                                   [[s, f"{w:.1f} s", f"{c:.1f} s", f"{m:.0f} MiB"] for s, w, c, m in resources]))
        for t, name, caption in self.figures:
            body.append(f"<h2>{html.escape(t)}</h2><figure><img src='{name}' alt='{html.escape(t)}'>"
                        f"<figcaption>{html.escape(caption)}</figcaption></figure>")
        page = ("<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'>"
                f"<title>{html.escape(title)}</title><style>{CSS}</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n")
        (self.out / "index.html").write_text(page)


CSS = ("body{font-family:sans-serif;max-width:1100px;margin:1em auto;padding:0 1em;color:#222}"
       "table{border-collapse:collapse;margin:0.5em 0 1em}td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}"
       "th{background:#f3f3f3}td:first-child{text-align:left}img{max-width:100%}figcaption{color:#555;font-size:90%}"
       ".notes{background:#fff7e0;border:1px solid #e0c070;padding:0.3em 1em;margin:1em 0}")


def table(head, rows):
    return ("<table><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in head) + "</tr>" +
            "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in r) + "</tr>" for r in rows) + "</table>")


def summary(run):
    """Lines for a terminal: where the map tiles and the page are, and the key figures (evaluate's,
    the manifests')."""
    ev, mp = Doc(run, "evaluate/report.json"), Doc(run, "export/map.json")
    tiles = mp.get("tiles", list)
    yield f"map tiles: {run / 'export' / 'tiles'}/ ({len(tiles)} tiles, {', '.join(mp.get('formats', list))}; {mp.get('crs.name', str)})"
    page = run / "report" / "index.html"
    yield f"report: {page}" if page.is_file() else "report: not made (metroloc-report has not run)"
    t = ev.get("trajectories", dict)
    for name in ("refine", "odometry"):
        a = t.get(name, {}).get("against_truth", {})
        if a.get("available"):
            yield (f"{name} ATE: {fmt(a.get('georeferenced', {}).get('ape', {}).get('rmse'), unit=' m')} georeferenced, "
                   f"{fmt(a.get('se3_aligned', {}).get('ape', {}).get('rmse'), unit=' m')} after SE(3) alignment")
        elif name == "refine":
            yield f"{name} ATE: no truth ({a.get('reason', 'unavailable')})"
    m = ev.get("map", dict)
    if m.get("available"):
        d = m.get("distance_m", {})
        yield (f"map accuracy: {m.get('points')} points, distance to the true surface median {fmt(d.get('median'), unit=' m')}, "
               f"p95 {fmt(d.get('p95'), unit=' m')}; completeness {fmt(m.get('completeness', {}).get('value'), '{:.1%}')}")
    else:
        yield f"map accuracy: {m.get('reason', 'unavailable')}"
    times = []
    for stage, rel in STAGE_MANIFESTS + (("report", "report/manifest.json"),):
        if (run / rel).is_file():
            md = Doc(run, rel)
            times.append(f"{stage} {md.get('wall_s', float):.1f} s ({md.get('peak_rss_bytes', int) / 2**20:.0f} MiB)")
    yield "time per stage (wall, peak memory): " + ", ".join(times)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", required=True)
    ap.add_argument("--out", help="folder to write index.html and the images into (exists)")
    ap.add_argument("--title", default="")
    ap.add_argument("--section-spacing-m", type=float, default=200.0)
    ap.add_argument("--max-sections", type=int, default=8)
    ap.add_argument("--max-map-points", type=int, default=400000)
    ap.add_argument("--error-file", help="write the one-line error of a bad input here instead of stderr")
    ap.add_argument("--summary", action="store_true", help="print where the map and the page are and the key figures")
    args = ap.parse_args()
    if not args.summary and not args.out:
        ap.error("--out is required (or --summary)")
    try:
        if args.summary:
            for line in summary(Path(args.run)):
                print(line)
        else:
            Report(args).write()
    except BadInput as e:
        if args.error_file:
            Path(args.error_file).write_text(str(e) + "\n")
        else:
            print(f"report.py: error: {e}", file=sys.stderr)
        return 3
    return 0


if __name__ == "__main__":
    sys.exit(main())
