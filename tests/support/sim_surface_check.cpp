// Checks a simulated and ingested run against its truth, end to end: every LiDAR point read back
// from RUN/ingest/, placed in the world with the true pose at its own time and the rig's
// extrinsic, must lie on the true surfaces (rebuilt from RUN/truth/scenario.yaml) within the range
// noise, and carry the label of the surface it lies on. Also compares the IMU stream's stamps with
// the truth trajectory's. Prints one JSON object; the script test asserts on it.
//   sim_surface_check RUN [FRAME_STEP] [POINT_STEP]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "formats/ingest/reader.h"
#include "formats/rig.h"
#include "formats/trajectory/tum.h"
#include "sim/line_geometry.h"
#include "sim/scene/scene_window.h"
#include "simulate/scenario.h"
#include "simulate/scene_sensors.h"
#include "stagekit/stage.h"

namespace fs = std::filesystem;
using namespace metroloc;

namespace {

Eigen::Isometry3d interpolate(const PoseTrajectory& tr, double t) {
  auto it = std::lower_bound(tr.stamps_s.begin(), tr.stamps_s.end(), t);
  std::size_t j = std::clamp<std::size_t>(it - tr.stamps_s.begin(), 1, tr.size() - 1);
  const double a = std::clamp((t - tr.stamps_s[j - 1]) / (tr.stamps_s[j] - tr.stamps_s[j - 1]), 0.0, 1.0);
  const Eigen::Quaterniond q0(tr.T_world_body[j - 1].linear()), q1(tr.T_world_body[j].linear());
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q0.slerp(a, q1).toRotationMatrix();
  T.translation() = (1 - a) * tr.T_world_body[j - 1].translation() + a * tr.T_world_body[j].translation();
  return T;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  const std::size_t k = static_cast<std::size_t>(q * (v.size() - 1));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? NAN : s / v.size();
}

double stddev(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return v.size() < 2 ? NAN : std::sqrt(s / (v.size() - 1));
}

double absQuantile(std::vector<double> v, double q) {
  for (double& x : v) x = std::abs(x);
  return quantile(v, q);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: sim_surface_check RUN [FRAME_STEP] [POINT_STEP]\n");
    return 2;
  }
  const fs::path run = argv[1];
  const std::size_t frameStep = argc > 2 ? std::stoul(argv[2]) : 10, pointStep = argc > 3 ? std::stoul(argv[3]) : 7;
  const auto summary = nlohmann::json::parse(std::ifstream(run / "truth" / "summary.json"));
  const auto sc = simulate::loadScenario(configDir() / "scenarios", (run / "truth" / "scenario.yaml").string(), {},
                                         summary["seed"].get<std::uint64_t>());
  const sim::LineGeometry line(sc.line);
  sim::SceneWindow scene(simulate::sceneSpecOf(sc), line, simulate::sceneSeedOf(sc));
  const PoseTrajectory truth = readTumTrajectory(run / "truth" / "trajectory.tum");
  const Rig rig = readRigFile(run / "ingest" / "rig.yaml");
  Eigen::Isometry3d T_imu_lidar = Eigen::Isometry3d::Identity();
  const auto& q = rig.lidar.T_imu_lidar.rotation_xyzw;
  T_imu_lidar.linear() = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).toRotationMatrix();
  T_imu_lidar.translation() = Eigen::Vector3d(rig.lidar.T_imu_lidar.translation_m.data());

  const IngestReader in(run / "ingest");
  // IMU stamps against the truth.
  const auto imu = in.imu();
  double maxStampDiff = 0;
  for (std::size_t i = 0; i < std::min(imu.size(), truth.size()); ++i)
    maxStampDiff = std::max(maxStampDiff, std::abs(imu[i].t_s - truth.stamps_s[i]));

  // Labels per frame from truth/lidar_labels.bin.
  std::ifstream lab(run / "truth" / "lidar_labels.bin", std::ios::binary);
  const auto frames = in.lidarFrames();
  std::vector<double> dist, rangeErr;
  std::size_t labelled = 0, labelAgree = 0, far = 0;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    double t0;
    std::uint32_t n;
    lab.read(reinterpret_cast<char*>(&t0), 8);
    lab.read(reinterpret_cast<char*>(&n), 4);
    std::vector<std::uint8_t> labels(n);
    lab.read(reinterpret_cast<char*>(labels.data()), n);
    if (f % frameStep) continue;
    const auto pts = in.lidarPoints(f);
    if (pts.size() != n) {
      std::fprintf(stderr, "frame %zu: %zu points but %u labels\n", f, pts.size(), n);
      return 1;
    }
    // The scene around this frame.
    const double tMid = frames[f].t_start_s + 0.05;
    const Eigen::Vector3d pMid = interpolate(truth, tMid).translation();
    double sBest = 0, dBest = 1e18;
    for (double s = 0; s <= line.length_m(); s += 1.0) {
      const double d = (line.frameAt(s).p_world_track - pMid).squaredNorm();
      if (d < dBest) dBest = d, sBest = s;
    }
    scene.prepare(sBest - 20, sBest + 170);
    for (std::size_t i = 0; i < pts.size(); i += pointStep) {
      const auto& p = pts[i];
      const Eigen::Isometry3d T = interpolate(truth, frames[f].t_start_s + p.t_s) * T_imu_lidar;
      const Eigen::Vector3d w = T * Eigen::Vector3d(p.x_m, p.y_m, p.z_m);
      const auto sp = scene.nearestSurface(w, 0.5);
      if (!sp) {
        ++far;
        continue;
      }
      dist.push_back(sp->distance_m);
      // Along the ray: the measured range minus the true range to the first surface.
      const Eigen::Vector3d o = T.translation();
      const double r = (w - o).norm();
      const auto hit = scene.castRay(o, ((w - o) / r).cast<float>(), 400.0f);
      if (hit.hit()) rangeErr.push_back(r - hit.distance_m);
      ++labelled;
      if (static_cast<std::uint8_t>(sp->tag.label) == labels[i]) ++labelAgree;
    }
  }
  const nlohmann::json out = {
      {"imu_samples", imu.size()},
      {"truth_poses", truth.size()},
      {"imu_max_stamp_diff_s", maxStampDiff},
      {"lidar_frames", frames.size()},
      {"points_checked", dist.size() + far},
      {"points_farther_than_0.5m", far},
      {"distance_median_m", quantile(dist, 0.5)},
      {"distance_p95_m", quantile(dist, 0.95)},
      {"distance_p99_m", quantile(dist, 0.99)},
      {"label_agreement", labelled ? double(labelAgree) / labelled : 0.0},
      {"range_error_mean_m", mean(rangeErr)},
      {"range_error_std_m", stddev(rangeErr)},
      {"range_error_abs_p99_m", absQuantile(rangeErr, 0.99)}};
  std::cout << out.dump(2) << "\n";
  return 0;
}
