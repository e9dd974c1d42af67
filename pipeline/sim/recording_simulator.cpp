#include "sim/recording_simulator.h"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>

namespace metroloc::sim {
namespace {

// Sensor events of one stretch of time, replayed in stamp order (ties: this order).
enum class Kind { Imu = 0, Wheel = 1, Gnss = 2, Lidar = 3, Camera = 4 };
struct Event {
  double t;  // trajectory time (without start_time_s)
  Kind kind;
  std::uint64_t index;
};

}  // namespace

RecordingCounts simulateRecording(const VehicleTrajectory& traj, const EarthModel& earth, const RecordingSetup& su,
                                  double lat0, double lon0, double h0, const std::function<bool(double)>& openSky,
                                  LidarSource* lidar, CameraSource* camera, RecordingSink& sink,
                                  const std::function<void(double, double)>& progress) {
  RecordingCounts counts;
  ImuSimulator imu(su.imu, earth, su.seed);
  GnssSimulator gnss(su.gnss, lat0, lon0, h0, openSky, su.seed);
  const double T = traj.duration_s();
  const double t0 = su.start_time_s;
  auto poseOf = [&](const Eigen::Isometry3d& T_imu_x) {
    return [&traj, T_imu_x](double t) { return traj.at(t).T_world_imu() * T_imu_x; };
  };
  const auto lidarPose = poseOf(su.T_imu_lidar);

  // Counts of each sensor's samples over [0, T] (index k at time k / rate).
  auto samples = [&](double rate) { return static_cast<std::uint64_t>(std::floor(T * rate + 1e-9)) + 1; };
  const std::uint64_t nImu = samples(su.imu.rate_hz);
  const double sweep = lidar ? lidar->sweep_s() : 0.1;
  const std::uint64_t nLidar =
      su.lidar_enabled && lidar ? static_cast<std::uint64_t>(std::floor((T - sweep) * su.lidar_rate_hz + 1e-9)) + 1 : 0;
  const std::uint64_t nCam = su.camera_enabled && camera ? samples(su.camera_rate_hz) : 0;
  const std::uint64_t nGnss = su.gnss_enabled ? samples(su.gnss.rate_hz) : 0;
  const std::uint64_t nWheel = su.wheel_enabled ? samples(su.wheel.rate_hz) : 0;

  const double chunk = 1.0;
  for (double c0 = 0; c0 <= T + 1e-9; c0 += chunk) {
    const double c1 = c0 + chunk;
    std::vector<Event> events;
    auto collect = [&](double rate, std::uint64_t n, Kind kind) {
      const std::uint64_t k0 = static_cast<std::uint64_t>(std::ceil(c0 * rate - 1e-9));
      for (std::uint64_t k = k0; k < n && k / rate < c1 - 1e-12; ++k) events.push_back({k / rate, kind, k});
    };
    collect(su.imu.rate_hz, nImu, Kind::Imu);
    collect(su.wheel.rate_hz, nWheel, Kind::Wheel);
    collect(su.gnss.rate_hz, nGnss, Kind::Gnss);
    if (c1 > su.window_start_s && c0 < su.window_end_s) {
      collect(su.lidar_rate_hz, nLidar, Kind::Lidar);
      collect(su.camera_rate_hz, nCam, Kind::Camera);
      events.erase(std::remove_if(events.begin(), events.end(),
                                  [&](const Event& e) {
                                    return ((e.kind == Kind::Lidar || e.kind == Kind::Camera) &&
                                            (e.t < su.window_start_s || e.t >= su.window_end_s)) ||
                                           (e.kind == Kind::Camera && su.camera_stop_s >= 0 && e.t >= su.camera_stop_s);
                                  }),
                   events.end());
    }
    std::stable_sort(events.begin(), events.end(), [](const Event& a, const Event& b) {
      return a.t < b.t || (a.t == b.t && static_cast<int>(a.kind) < static_cast<int>(b.kind));
    });
    const bool sensing = std::any_of(events.begin(), events.end(),
                                     [](const Event& e) { return e.kind == Kind::Lidar || e.kind == Kind::Camera; });
    if (sensing && (lidar || camera)) {  // the scene ahead of the vehicle for this stretch, and a little behind
      const double s0 = traj.at(c0).chainage_m - 20.0;
      const double s1 = traj.at(std::min(c1, T)).chainage_m + (lidar ? lidar->max_range_m() : 150.0) + 20.0;
      if (lidar) lidar->prepare(s0, s1);
      if (camera) camera->prepare(s0, s1);
    }
    // The LiDAR frames and images of this stretch, all at once (each is parallel inside too).
    std::vector<std::vector<SimLidarPoint>> scans(events.size());
    std::vector<std::vector<std::uint8_t>> images(events.size());
    tbb::parallel_for(std::size_t(0), events.size(), [&](std::size_t i) {
      const Event& e = events[i];
      if (e.kind == Kind::Lidar) {
        scans[i] = lidar->scan(e.index, e.t, lidarPose);
      } else if (e.kind == Kind::Camera) {
        const BodyState b = traj.at(e.t);  // exposure at e.t; the stamp carries the offset
        images[i] = sink.encodeImage(camera->render(e.index, e.t, b.chainage_m, b.T_world_imu() * su.T_imu_camera,
                                                    b.T_world_imu() * su.T_imu_headlight));
      }
    });
    for (std::size_t i = 0; i < events.size(); ++i) {
      const Event& e = events[i];
      switch (e.kind) {
        case Kind::Imu: {
          BodyState b = traj.at(e.t);
          ImuSample m = imu.sample(b, e.index);
          b.t_s += t0;
          m.t_s += t0;
          sink.truth(b, imu.gyroBias(), imu.accelBias());
          sink.imu(m);
          ++counts.imu;
          break;
        }
        case Kind::Wheel: {
          const BodyState b = traj.at(e.t);
          sink.wheel(e.t + t0, wheelSpeed(su.wheel, b, traj.motion().at(e.t).a_mps2, e.index, su.seed));
          ++counts.wheel;
          break;
        }
        case Kind::Gnss: {
          GnssFix f;
          if (gnss.fix(traj.at(e.t), e.index, f)) {
            f.t_s += t0;
            sink.gnss(f);
            ++counts.gnss;
          }
          break;
        }
        case Kind::Lidar: {
          sink.lidar(e.index, e.t + t0, scans[i]);
          ++counts.lidar_frames;
          counts.lidar_points += scans[i].size();
          std::vector<SimLidarPoint>().swap(scans[i]);
          break;
        }
        case Kind::Camera: {
          sink.image(e.index, e.t + t0 - su.camera_time_offset_s, images[i]);
          ++counts.images;
          std::vector<std::uint8_t>().swap(images[i]);
          break;
        }
      }
    }
    if (progress) progress(std::min(c1, T), T);
  }
  return counts;
}

}  // namespace metroloc::sim
