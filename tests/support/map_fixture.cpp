// Writes a fixture export/ of known quality into a simulated run, for the run-folder evaluation's
// map test: points sampled on the true surfaces (rebuilt from RUN/truth/scenario.yaml) along the
// driven stretch, within MAX_LATERAL_M of the track centre line, moved by isotropic Gaussian noise
// of SIGMA_M per axis, in an ENU frame at another origin (as refine's is), written as one LAS 1.4
// tile in UTM (export/tiles/tile_0000.las) with export/map.json and a minimal manifest. Prints {"points": N}.
//   map_fixture RUN SIGMA_M DENSITY_PER_M2 MAX_LATERAL_M
#include <cstdio>
#include <fstream>
#include <iostream>
#include <random>

#include <nlohmann/json.hpp>

#include "evaluation/track_chainage.h"
#include "formats/las/las_writer.h"
#include "formats/trajectory/tum.h"
#include "georef/georeference.h"
#include "sim/line_geometry.h"
#include "sim/scene/scene_window.h"
#include "sim/scene/surface_sampling.h"
#include "simulate/scenario.h"
#include "simulate/scene_sensors.h"
#include "stagekit/stage.h"

namespace fs = std::filesystem;
using namespace metroloc;

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: map_fixture RUN SIGMA_M DENSITY_PER_M2 MAX_LATERAL_M\n");
    return 2;
  }
  const fs::path run = argv[1];
  const double sigma = std::stod(argv[2]), density = std::stod(argv[3]), max_lateral = std::stod(argv[4]);
  const auto summary = nlohmann::json::parse(std::ifstream(run / "truth" / "summary.json"));
  const auto origin = nlohmann::json::parse(std::ifstream(run / "truth" / "origin.json"));
  const auto sc = simulate::loadScenario(configDir() / "scenarios", (run / "truth" / "scenario.yaml").string(), {},
                                         summary["seed"].get<std::uint64_t>());
  const sim::LineGeometry line(sc.line);
  sim::SceneWindow scene(simulate::sceneSpecOf(sc), line, simulate::sceneSeedOf(sc));
  std::vector<double> s;
  std::vector<Eigen::Vector3d> p;
  for (double c = 0; c <= line.length_m(); c += 1.0) s.push_back(c), p.push_back(line.frameAt(c).p_world_track);
  const evaluation::TrackChainage track(s, p);

  // The driven stretch.
  const PoseTrajectory truth = readTumTrajectory(run / "truth" / "trajectory.tum");
  const double s0 = track.locate(truth.T_world_body.front().translation()).chainage_m;
  const double s1 = track.locate(truth.T_world_body.back().translation()).chainage_m;

  // Frames: the truth's ENU and the map's (another origin), both to UTM.
  const georef::GeodeticPoint truth_origin{origin["lat_deg"].get<double>(), origin["lon_deg"].get<double>(), origin["h_m"].get<double>()};
  const georef::GeodeticPoint map_origin{truth_origin.lat_deg + 0.0004, truth_origin.lon_deg - 0.0003, truth_origin.h_m + 3.0};
  const georef::Georeference truth_frame(truth_origin), map_frame(map_origin);

  std::mt19937_64 rng(17);
  std::normal_distribution<double> noise(0.0, sigma);
  std::vector<Eigen::Vector3d> projected;
  scene.prepare(s0 - 30, s1 + 30);
  for (int k : scene.loadedChunks()) {
    for (const auto& q : sim::sampleSurfaces(*scene.chunk(k), density, 99 + k)) {
      const auto at = track.locate(q.point_world);
      if (std::abs(at.lateral_m) > max_lateral || at.chainage_m < s0 - 5 || at.chainage_m > s1 + 25) continue;
      const Eigen::Vector3d w = q.point_world + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
      projected.push_back(map_frame.projectedFromGeodetic(truth_frame.geodeticFromEnu(w)));
    }
  }
  std::array<double, 3> lo{1e300, 1e300, 1e300};
  for (const auto& q : projected)
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], q[a]);

  const fs::path out = run / "export";
  fs::create_directories(out / "tiles");
  LasWriterOptions o;
  o.offset = lasOffsetBelow(lo);
  o.wkt = map_frame.wkt();
  LasWriter writer(out / "tiles" / "tile_0000.las", o);
  for (const auto& q : projected) {
    LasPoint pt;
    pt.x = q.x(), pt.y = q.y(), pt.z = q.z();
    writer.add(pt);
  }
  writer.close();
  // The fields of map.json evaluate reads (output_schema/export_map.schema.json has them all).
  const nlohmann::json meta = {
      {"frame", {{"origin", {{"lat_deg", map_origin.lat_deg}, {"lon_deg", map_origin.lon_deg}, {"h_m", map_origin.h_m}}}}},
      {"crs", {{"spec", "utm"}, {"geoid", ""}}},
      {"tiles", {{{"name", "tile_0000"}, {"files", {{"las", {{"path", "tiles/tile_0000.las"}}}}}}}}};
  std::ofstream(out / "map.json") << meta.dump(2) << "\n";
  const nlohmann::json manifest = {
      {"schema", "metroloc.manifest/1"}, {"stage", "export"}, {"tool", {{"name", "metroloc-export"}, {"version", "0.0.1"}, {"git_revision", "fixture"}}},
      {"host", "test"}, {"config", nlohmann::json::object()}, {"config_sha256", std::string(64, '0')}, {"inputs", nlohmann::json::array()},
      {"outputs", nlohmann::json::array()}, {"started_utc", "2026-01-01T00:00:00.000Z"}, {"finished_utc", "2026-01-01T00:00:01.000Z"},
      {"wall_s", 1.0}, {"cpu_s", 1.0}, {"peak_rss_bytes", 1}, {"threads", 1}, {"counts", nlohmann::json::object()},
      {"warnings", nlohmann::json::array()}};
  std::ofstream(out / "manifest.json") << manifest.dump(2) << "\n";
  std::cout << nlohmann::json{{"points", projected.size()}, {"chainage_m", {s0, s1}}}.dump() << "\n";
  return 0;
}
