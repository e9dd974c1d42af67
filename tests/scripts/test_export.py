"""metroloc-export on a short simulated run (refine/ stood in by the true trajectory, so the map's
errors are the sensor's and the export's own): map.json and its schema, the tiles' digests and
counts, and the files read by independent readers: LAS by the npm package copc and by a parser
written here from the specification's offsets, Draco by the npm package draco3d, OpenVDB by
vdb_print; LAS coordinates converted back with GeographicLib's GeoConvert and CartConvert to the
ENU points of the VDB point grid within 1 mm; the WKT by GDAL's gdalsrsinfo. Then the map's
accuracy against the true surfaces (metroloc-evaluate) and the errors."""
import hashlib
import json
import shutil
import struct
import subprocess
import unittest
from pathlib import Path

import jsonschema
import numpy as np
from scipy.spatial import cKDTree

from common import BIN, BUILD, SOURCE, TmpCase

SIM = BIN / "metroloc-simulate"
INGEST = BIN / "metroloc-ingest"
EXPORT = BIN / "metroloc-export"
EVALUATE = BIN / "metroloc-evaluate"
MAKE_REFINE = SOURCE / "tests" / "export" / "make_refine.py"
JS = SOURCE / "tests" / "export" / "js"
VDB_DUMP = BUILD / "tests" / "bin" / "vdb_points_dump"
SHORT_WITH_CAMERA = ["--set", "duration_scale=0.3", "--set", "lidar.points_per_frame=10000", "--quiet", "--threads", "2"]
SHORT = SHORT_WITH_CAMERA + ["--set", "camera.enabled=false"]
TILE = ["--set", "export.tile_length_m=40"]


def las_points(path):
    """The LAS file parsed from the specification's offsets (LAS 1.4 R15, formats 6 and 7)."""
    b = Path(path).read_bytes()
    h = {"signature": b[0:4], "global_encoding": struct.unpack_from("<H", b, 6)[0], "version": (b[24], b[25]),
         "header_size": struct.unpack_from("<H", b, 94)[0], "offset_to_points": struct.unpack_from("<I", b, 96)[0],
         "vlrs": struct.unpack_from("<I", b, 100)[0], "format": b[104], "record_length": struct.unpack_from("<H", b, 105)[0],
         "legacy_count": struct.unpack_from("<I", b, 107)[0], "scale": struct.unpack_from("<3d", b, 131),
         "offset": struct.unpack_from("<3d", b, 155), "max_min": struct.unpack_from("<6d", b, 179),
         "count": struct.unpack_from("<Q", b, 247)[0], "by_return": struct.unpack_from("<15Q", b, 255)}
    n, rec, off = h["count"], h["record_length"], h["offset_to_points"]
    dt = np.dtype([("X", "<i4"), ("Y", "<i4"), ("Z", "<i4"), ("intensity", "<u2"), ("returns", "u1"), ("flags", "u1"),
                   ("classification", "u1"), ("user_data", "u1"), ("scan_angle", "<i2"), ("source", "<u2"), ("gps", "<f8")]
                  + ([("pad", f"V{rec - 30}")] if rec > 30 else []))
    p = np.frombuffer(b, dtype=dt, count=n, offset=off)
    xyz = np.stack([p["X"] * h["scale"][0] + h["offset"][0], p["Y"] * h["scale"][1] + h["offset"][1],
                    p["Z"] * h["scale"][2] + h["offset"][2]], axis=1)
    return h, p, xyz


class ExportedRun(TmpCase):
    """A short simulated demo run (SEED, SIM_ARGS), ingested, refine/ from the truth, exported in
    40 m tiles, once for the class: root, run_dir, map (map.json)."""
    SEED, SIM_ARGS = "5", SHORT

    @classmethod
    def setUpClass(cls):
        import tempfile
        cls.root = Path(tempfile.mkdtemp(prefix=f"metroloc-export-test-{cls.__name__}-"))
        cls.run_dir = cls.root / "run"
        for cmd in ([SIM, "--scenario", "demo", "--seed", cls.SEED, "--run", cls.run_dir, *cls.SIM_ARGS],
                    [INGEST, "--run", cls.run_dir, "--quiet", "--threads", "2"],
                    ["/usr/bin/python3", MAKE_REFINE, cls.run_dir, "--from", "truth"],
                    [EXPORT, "--run", cls.run_dir, "--quiet", "--threads", "2", *TILE]):
            r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, timeout=600)
            if r.returncode != 0:
                raise RuntimeError(f"{cmd[0]}: exit {r.returncode}: {r.stderr}")
        cls.map = json.loads((cls.run_dir / "export" / "map.json").read_text())

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.root, True)


class Export(ExportedRun):

    def tile_file(self, tile, kind):
        return self.run_dir / "export" / tile["files"][kind]["path"]

    def test_map_json_schema_counts_digests(self):
        schema = json.loads((SOURCE / "output_schema" / "export_map.schema.json").read_text())
        jsonschema.Draft202012Validator(schema).validate(self.map)
        m = self.map
        tiles = m["tiles"]
        # 40 m tiles over the line: consecutive, the first from 0, the last to the end.
        self.assertGreaterEqual(len(tiles), 2)
        self.assertEqual(tiles[0]["chainage_m"]["begin"], 0.0)
        self.assertAlmostEqual(tiles[-1]["chainage_m"]["end"], m["chainage_m"][1], places=6)
        for a, b in zip(tiles, tiles[1:]):
            self.assertEqual(a["chainage_m"]["end"], b["chainage_m"]["begin"])
        c = m["counts"]
        self.assertEqual(c["points_written"], sum(t["points"] for t in tiles))
        self.assertEqual(c["core_points"], sum(t["core_points"] for t in tiles))
        self.assertEqual(c["removed_radius"], sum(t["removed_radius"] for t in tiles))
        self.assertEqual(c["points_read"], c["points_out_of_range"] + c["points_without_pose"] + c["points_accumulated"])
        self.assertEqual(c["points_late"], 0)
        for t in tiles:
            self.assertEqual(t["points"], t["voxels"] - t["removed_radius"] - t["removed_statistical"])
            self.assertEqual(t["points"], t["core_points"] + t["overlap_points"])
            self.assertEqual(sorted(t["files"]), ["drc", "las", "vdb"])
            for kind, f in t["files"].items():
                data = (self.run_dir / "export" / f["path"]).read_bytes()
                self.assertEqual(len(data), f["bytes"])
                self.assertEqual(hashlib.sha256(data).hexdigest(), f["sha256"])
        # The manifest (valid) has the filter counts and lists every file.
        man = json.loads((self.run_dir / "export" / "manifest.json").read_text())
        mschema = json.loads((SOURCE / "output_schema" / "manifest.schema.json").read_text())
        jsonschema.Draft202012Validator(mschema, format_checker=jsonschema.FormatChecker()).validate(man)
        for k in ("removed_radius", "removed_statistical", "points_written", "tiles"):
            self.assertIn(k, man["counts"])
        outs = {o["path"] for o in man["outputs"]}
        self.assertIn("map.json", outs)
        self.assertEqual(sum(1 for o in outs if o.startswith("tiles/")), 3 * len(tiles))
        self.assertIn("refine/trajectory.tum", {i["path"] for i in man["inputs"]})

    def test_independent_readers_las_and_draco(self):
        for t in self.map["tiles"]:
            if t["points"] == 0:
                continue
            r = subprocess.run(["node", JS / "read_map.cjs", self.tile_file(t, "las"), self.tile_file(t, "drc"), "3000"],
                               capture_output=True, text=True, timeout=120)
            self.assertEqual(r.returncode, 0, r.stderr)
            js = json.loads(r.stdout)
            las, drc = js["las"], js["draco"]
            h, p, xyz = las_points(self.tile_file(t, "las"))
            with self.subTest(tile=t["name"], reader="copc"):
                self.assertEqual((las["majorVersion"], las["minorVersion"]), (1, 4))
                self.assertEqual(las["pointDataRecordFormat"], 6)
                self.assertTrue(las["globalEncoding"] & 16)  # WKT bit
                self.assertEqual(las["pointCount"], t["points"])
                self.assertEqual(las["viewPointCount"], t["points"])
                self.assertEqual(las["pointCountByReturn"][0], t["points"])
                self.assertEqual(las["overlapPoints"], t["overlap_points"])
                self.assertEqual(las["wkt"], self.map["crs"]["wkt"])
                self.assertEqual(las["vlrs"][0]["userId"], "LASF_Projection")
                self.assertEqual(las["vlrs"][0]["recordId"], 2112)
                self.assertEqual(las["scale"], [0.001] * 3)
                # Bounds: the header's, the points', map.json's agree to the 1 mm records.
                np.testing.assert_allclose(las["min"], xyz.min(axis=0), atol=1e-9)
                np.testing.assert_allclose(las["max"], xyz.max(axis=0), atol=1e-9)
                np.testing.assert_allclose(las["min"], t["bounds"]["min"], atol=0.0005 + 1e-9)
                np.testing.assert_allclose(las["max"], t["bounds"]["max"], atol=0.0005 + 1e-9)
                # copc's points are the specification parser's (the same sampled indices).
                step = max(1, t["points"] // 3000)
                idx = np.arange(0, t["points"], step)[:len(las["points"])]
                cp = np.array(las["points"])
                np.testing.assert_allclose(cp[:, :3], xyz[idx], atol=1e-9)
                np.testing.assert_array_equal(cp[:, 3], p["intensity"][idx])
                np.testing.assert_array_equal(cp[:, 4], p["classification"][idx])
                np.testing.assert_allclose(cp[:, 5], p["gps"][idx], rtol=0, atol=1e-6)
                np.testing.assert_array_equal(cp[:, 6], (p["flags"][idx] >> 3) & 1)
                self.assertTrue(set(np.unique(p["classification"])) <= {1, 10})
                self.assertEqual(h["legacy_count"], 0)
                # GPS time: adjusted standard (the recording is in Unix time), inside the tile's span.
                self.assertTrue(h["global_encoding"] & 1)
                off = self.map["gps_time"]["offset_s"]
                self.assertGreaterEqual(p["gps"].min(), t["time_s"][0] + off - 1e-6)
                self.assertLessEqual(p["gps"].max(), t["time_s"][1] + off + 1e-6)
            with self.subTest(tile=t["name"], reader="draco3d"):
                self.assertEqual(drc["numPoints"], t["points"])
                self.assertTrue(drc["intensityAttribute"])
                md = drc["metadata"]
                self.assertEqual(md["crs_wkt"], self.map["crs"]["wkt"])
                origin = np.array([md["origin_x"], md["origin_y"], md["origin_z"]])
                np.testing.assert_allclose(origin, t["files"]["drc"]["origin"])
                # Every decoded point is a LAS point to 1 mm (quantization + float32 + LAS's 0.5 mm).
                dp = np.array(drc["points"])
                d, j = cKDTree(xyz).query(dp[:, :3] + origin, k=2)
                self.assertLess(d[:, 0].max(), 0.001 + 0.0005 * np.sqrt(3))
                # Its intensity, where the match is unambiguous (two voxel means can be 1 mm apart).
                clear = d[:, 1] > 0.004
                self.assertGreater(clear.mean(), 0.9)
                np.testing.assert_array_equal(dp[clear, 3], p["intensity"][j[clear, 0]])

    def test_vdb_print_lists_the_grids(self):
        t = max(self.map["tiles"], key=lambda t: t["points"])
        r = subprocess.run(["vdb_print", "-l", str(self.tile_file(t, "vdb"))], capture_output=True, text=True, timeout=60)
        self.assertEqual(r.returncode, 0, r.stderr)
        out = r.stdout
        blocks = {b.split("\n", 1)[0].strip(): b for b in out.split("Name: ")[1:]}
        self.assertEqual(sorted(blocks), ["density", "points"], out)
        # The density grid has one active voxel per map point (each map point is one voxel's mean).
        active = next(l for l in blocks["density"].splitlines() if "Number of active voxels" in l)
        self.assertEqual(int(active.split(":")[1].replace(",", "")), t["points"], active)
        for key in ("projected_crs_wkt", "enu_origin_lat_deg", "metroloc_frame: ENU", "voxel_size_m"):
            self.assertIn(key, blocks["density"])
            self.assertIn(key, blocks["points"])

    def test_cartconvert_round_trip_to_enu_within_1mm(self):
        t = max(self.map["tiles"], key=lambda t: t["points"])
        _, _, xyz = las_points(self.tile_file(t, "las"))
        r = subprocess.run([VDB_DUMP, self.tile_file(t, "vdb")], capture_output=True, text=True, timeout=60)
        self.assertEqual(r.returncode, 0, r.stderr)
        enu = np.loadtxt(r.stdout.splitlines())
        self.assertEqual(len(enu), t["points"])
        pick = xyz[np.linspace(0, len(xyz) - 1, 25).astype(int)]
        crs = self.map["crs"]
        self.assertIsNotNone(crs["epsg"])
        zone, hemi = crs["epsg"] % 100, "n" if crs["epsg"] // 100 == 326 else "s"
        # Projected -> geodetic: GeoConvert (UTM in, latitude longitude out).
        g = subprocess.run(["GeoConvert", "-g", "-p", "9"], input="".join(f"{zone}{hemi} {e:.4f} {n:.4f}\n" for e, n, _ in pick),
                           capture_output=True, text=True, timeout=30)
        self.assertEqual(g.returncode, 0, g.stderr)
        latlon = np.loadtxt(g.stdout.splitlines())
        o = self.map["frame"]["origin"]
        # Geodetic -> the map's ENU: CartConvert with the ENU origin.
        c = subprocess.run(["CartConvert", "-l", repr(o["lat_deg"]), repr(o["lon_deg"]), repr(o["h_m"]), "-p", "9"],
                           input="".join(f"{la!r} {lo!r} {h!r}\n" for (la, lo), h in zip(latlon, pick[:, 2])),
                           capture_output=True, text=True, timeout=30)
        self.assertEqual(c.returncode, 0, c.stderr)
        back = np.loadtxt(c.stdout.splitlines())
        d, _ = cKDTree(enu).query(back)
        # LAS keeps 1 mm records (0.5 mm per axis at most); the rest is the export's georeferencing.
        self.assertLess(d.max(), 0.001, d)

    def test_wkt_parses_with_gdal(self):
        wkt = self.map["crs"]["wkt"]
        r = subprocess.run(["gdalsrsinfo", "-o", "proj4", wkt], capture_output=True, text=True, timeout=30)
        self.assertEqual(r.returncode, 0, r.stderr)
        zone = self.map["crs"]["epsg"] % 100
        self.assertIn("+proj=utm", r.stdout)
        self.assertIn(f"+zone={zone}", r.stdout)
        self.assertIn("+datum=WGS84", r.stdout)
        e = subprocess.run(["gdalsrsinfo", "-e", wkt], capture_output=True, text=True, timeout=30)
        self.assertIn(f"EPSG:{self.map['crs']['epsg']}", e.stdout)

    def test_map_accuracy_with_the_true_trajectory(self):
        # A copy of the run to evaluate (evaluate/ would otherwise change the shared run).
        run = self.tmp / "eval"
        shutil.copytree(self.run_dir, run, symlinks=True)
        r = self.run_cmd([EVALUATE, "--run", run, "--quiet", "--threads", "2"])
        self.assertEqual(r.returncode, 0, r.stderr)
        m = json.loads((run / "evaluate" / "report.json").read_text())["map"]
        self.assertTrue(m["available"], m.get("reason"))
        self.assertEqual(m["points"], self.map["counts"]["core_points"])
        self.assertEqual(m["overlap_points_skipped"], self.map["counts"]["points_written"] - self.map["counts"]["core_points"])
        d = m["distance_m"]
        # Through the true poses the error is the LiDAR's 2 cm range noise, averaged in the voxels
        # (measured: 99.9 % within 5 cm, median 4.5 mm, p99 3.3 cm).
        self.assertGreater(d["within_radius"]["share"], 0.995, d)
        self.assertLess(d["median"], 0.008, d)
        self.assertLess(d["p99"], 0.045, d)
        # Completeness of this sparse run (10k points a frame; measured 0.86 with the default filters,
        # 0.91 without: they also thin far, sparse surfaces).
        self.assertGreater(m["completeness"]["value"], 0.82, m["completeness"])

    def test_errors(self):
        run = self.tmp / "bad"
        shutil.copytree(self.run_dir, run, symlinks=True, ignore=shutil.ignore_patterns("export"))
        r = self.run_cmd([EXPORT, "--run", run, "--quiet", "--set", "export.crs=utm:61"])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("export.crs", r.stderr)
        r = self.run_cmd([EXPORT, "--run", run, "--quiet", "--set", "export.formats=[las, ply]"])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("export.formats", r.stderr)
        r = self.run_cmd([EXPORT, "--run", run, "--quiet", "--set", "export.tile_overlap_m=0.01"])
        self.assertEqual(r.returncode, 2, r.stderr)
        r = self.run_cmd([EXPORT, "--run", run, "--quiet", "--set", "export.page_cache_mb=-1"])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("export.page_cache_mb: must be >= 0", r.stderr)
        self.assertFalse((run / "export").exists())
        (run / "refine" / "georef.json").write_text('{"lat_deg": 30.5}')
        r = self.run_cmd([EXPORT, "--run", run, "--quiet"])
        self.assertEqual(r.returncode, 3, r.stderr)
        self.assertIn("refine/georef.json: lon_deg", r.stderr)
        shutil.rmtree(run / "refine")
        r = self.run_cmd([EXPORT, "--run", run, "--quiet"])
        self.assertEqual(r.returncode, 3, r.stderr)
        self.assertIn("refine/manifest.json", r.stderr)
        self.assertFalse((run / "export").exists())


if __name__ == "__main__":
    unittest.main()


class ExportColour(ExportedRun):
    """Camera colour on a short simulated run with the camera on (refine/ from the truth): point
    format 7 read by copc, the colour the specification parser reads, the share of map points a
    camera saw as map.json says, Draco's COLOR attribute, and colour tied to the surface: the
    grey of the map follows the LiDAR's reflectance (both see the materials' albedo), which a
    colour taken from the wrong pixels would not."""
    SEED, SIM_ARGS = "21", SHORT_WITH_CAMERA

    def test_colour_in_the_three_formats(self):
        schema = json.loads((SOURCE / "output_schema" / "export_map.schema.json").read_text())
        jsonschema.Draft202012Validator(schema).validate(self.map)
        self.assertEqual(self.map["colour"]["source"], "camera")
        self.assertGreater(self.map["colour"]["images_used"], 100)
        coloured = 0
        for t in self.map["tiles"]:
            if t["points"] == 0:
                continue
            las_file = self.run_dir / "export" / t["files"]["las"]["path"]
            h, p, xyz = las_points(las_file)
            self.assertEqual(h["format"], 7)
            self.assertEqual(t["files"]["las"]["point_format"], 7)
            b = las_file.read_bytes()
            c = np.frombuffer(b, dtype=np.dtype([("core", "V30"), ("rgb", "<3u2")]), count=h["count"], offset=h["offset_to_points"])
            rgb = c["rgb"].astype(np.int64)
            seen = rgb.max(axis=1) > 0
            self.assertEqual(int(seen.sum()), t["coloured_points"])
            self.assertTrue((rgb[seen] > 0).all())  # a colour seen is never 0: (0, 0, 0) means none
            coloured += int(seen.sum())
            r = subprocess.run(["node", JS / "read_map.cjs", las_file, self.run_dir / "export" / t["files"]["drc"]["path"], "2000"],
                               capture_output=True, text=True, timeout=120)
            self.assertEqual(r.returncode, 0, r.stderr)
            js = json.loads(r.stdout)
            self.assertEqual(js["las"]["pointDataRecordFormat"], 7)
            step = max(1, t["points"] // 2000)
            idx = np.arange(0, t["points"], step)[:len(js["las"]["points"])]
            np.testing.assert_array_equal(np.array(js["las"]["points"])[:, 8:11], rgb[idx])
            self.assertEqual(js["draco"]["numAttributes"], 4)  # position, intensity, COLOR, classification
            # Colour follows the surface: grey against LiDAR intensity, and against it shuffled.
            from scipy.stats import spearmanr
            grey = rgb[seen].mean(axis=1)
            inten = p["intensity"][seen].astype(float)
            rho = spearmanr(grey, inten).correlation
            shuffled = spearmanr(grey, np.random.default_rng(1).permutation(inten)).correlation
            print(f"{t['name']}: {seen.mean():.3f} coloured, grey~intensity rho {rho:.3f} (shuffled {shuffled:.3f})")
            self.assertGreater(rho, 0.1)
            self.assertLess(abs(shuffled), 0.02)
        self.assertEqual(coloured, self.map["counts"]["coloured_points"])
        self.assertGreater(coloured, 0.5 * self.map["counts"]["points_written"])

    def test_colour_off(self):
        out = self.root / "off"
        shutil.copytree(self.run_dir, out, symlinks=True, ignore=shutil.ignore_patterns("export"))
        r = subprocess.run([str(EXPORT), "--run", str(out), "--quiet", "--set", "export.camera_colour=false",
                            "--set", "export.formats=[las]", *TILE], capture_output=True, text=True, timeout=600)
        self.assertEqual(r.returncode, 0, r.stderr)
        m = json.loads((out / "export" / "map.json").read_text())
        self.assertIsNone(m["colour"]["source"])
        self.assertEqual(m["counts"]["coloured_points"], 0)
        h, _, _ = las_points(out / "export" / m["tiles"][0]["files"]["las"]["path"])
        self.assertEqual(h["format"], 6)
