#pragma once
// A point cloud map against the true surfaces of the simulator's scene: how far each map point is
// from the nearest true surface (accuracy), and how much of the surface the LiDAR could have seen
// has a map point near it (completeness).
//
// Accuracy: for every map point, the distance to the nearest true surface (SceneWindow's
// nearest-surface query), searched up to search_radius_m; points with no surface that near count
// as farther (+inf: a percentile that falls on them is reported as unknown).
//
// Completeness: the true surfaces are sampled uniformly by area (sample_density_per_m2). A sample
// counts as "could be seen" when, from at least one LiDAR pose of the run (thinned to one per
// view_spacing_m of path), it lies inside the LiDAR's field of view (azimuth and elevation, as the
// simulated LiDAR's raster), between min_range_m and reach_m, the ray from the sensor reaches it
// unoccluded (the first hit is at the sample, within occlusion_tolerance_m), and the surface faces
// the ray at most max_incidence_deg off its normal. Completeness is the share of those samples that
// have a map point within completeness_radius_m. The reach is the evaluation's choice, not the
// sensor's maximum range: what a map of the tunnel should cover densely, not every grazing
// surface 150 m ahead.
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "sim/scene/scene_window.h"

namespace metroloc::evaluation {

struct MapAccuracyConfig {
  double search_radius_m = 0.5;         // point-to-surface distances searched this far
  double histogram_bin_m = 0.002;       // bin width of the distance histogram over [0, search_radius_m]
  double completeness_radius_m = 0.05;  // a surface sample is covered by a map point this near
  double sample_density_per_m2 = 16.0;  // surface samples per square metre (a 25 cm spacing)
  double reach_m = 20.0;                // surfaces farther than this from every LiDAR pose are not counted
  double max_incidence_deg = 80.0;      // ... nor surfaces seen only more grazing than this
  double view_spacing_m = 1.0;          // LiDAR poses thinned to one per this much path
  double occlusion_tolerance_m = 0.02;  // the ray's first hit may be this much short of the sample
  double window_m = 100.0;              // chainage processed at a time (the scene held in memory)
  std::uint64_t seed = 1;               // of the surface samples
};

// Where the LiDAR was and what it could see.
struct LidarViews {
  std::vector<Eigen::Isometry3d> T_world_lidar;  // in the scene's world frame, in time order
  double horizontal_fov_deg = 65.0;             // centred on +x of the LiDAR frame
  double vertical_fov_deg = 40.0;
  double min_range_m = 0.5;
};

struct MapAccuracy {
  // Accuracy of the map points.
  std::size_t points = 0;
  std::size_t points_beyond_search = 0;   // no true surface within search_radius_m
  std::optional<double> median_m, p95_m, p99_m, max_m;  // over all points; unset if beyond the search radius
  double mean_m = 0.0;                    // of the points within the search radius
  std::size_t points_within_radius = 0;   // within completeness_radius_m of a true surface
  // Points by distance: bin i holds [i, i+1) * histogram_bin_m (the last bin up to search_radius_m,
  // inclusive); the points beyond the search radius are not in it.
  std::vector<std::size_t> histogram;
  // Completeness.
  double chainage_begin_m = 0.0, chainage_end_m = 0.0;  // the surfaces sampled (the views' span and the reach)
  std::size_t views = 0;                  // LiDAR poses used after thinning
  std::size_t samples = 0;                // surface samples taken
  std::size_t visible_samples = 0;        // ... that the LiDAR could see
  std::size_t covered_samples = 0;        // ... and that have a map point near
  double visible_area_m2 = 0.0;           // visible_samples / density
  double completeness = 0.0;              // covered / visible (0 when nothing is visible)
  std::array<std::size_t, sim::kSurfaceLabelCount> visible_by_label{}, covered_by_label{};
};

// `p_world_map` in the scene's world frame (the truth's ENU). The scene window is prepared window
// by window along the line (its previous contents are dropped). Runs in parallel (TBB). Throws
// std::invalid_argument for a bad config or no views.
MapAccuracy mapAccuracy(const std::vector<Eigen::Vector3d>& p_world_map, sim::SceneWindow& scene, const LidarViews& views,
                        const MapAccuracyConfig& config);

}  // namespace metroloc::evaluation
