#pragma once
// Scene specs and sensor poses shared by the scene tests.
#include <Eigen/Geometry>

#include "sim/scene/scene_spec.h"
#include "sim/scene/track_frames.h"

namespace metroloc::sim::testing {

// One section of `kind` over [start, end), outdoor elsewhere.
inline SceneSpec singleSection(SectionKind kind, double start_m, double end_m) {
  SceneSpec spec;
  spec.sections.push_back({kind, start_m, end_m});
  return spec;
}

// A forward-looking sensor on the track centre line, height_m above the rails, pitched down.
inline Eigen::Isometry3d sensorOnTrack(const TrackGeometry& track, double s, double height_m = 2.0,
                                       double pitch_down_rad = 0.15) {
  Eigen::Isometry3d T = trackPose(track, s);
  T.translate(Eigen::Vector3d(0, 0, height_m));
  T.rotate(Eigen::AngleAxisd(pitch_down_rad, Eigen::Vector3d::UnitY()));
  return T;
}

}  // namespace metroloc::sim::testing
