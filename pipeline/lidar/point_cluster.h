#pragma once
// The second-order statistics of a set of points (BALM's "point cluster": Liu, Zhang, "BALM:
// Bundle Adjustment for Lidar Mapping", RA-L 2021; Liu et al., "Efficient and Consistent Bundle
// Adjustment on Lidar Point Clouds", T-RO 2023): count, sum and sum of outer products. They are
// additive, transform exactly under a rigid motion, and give the plane or line the points fit
// and the sum of squared point-to-plane distances to any plane without keeping the points:
//   sum_i (n.p_i + d)^2 = N (n^T C n + (n.mu + d)^2),  C the covariance, mu the mean.
//
// Range noise: a LiDAR point is noisy along its ray, so a cluster's scatter is the surface's plus
// sigma^2 r r^T per point. Seen at grazing incidence (a forward-looking LiDAR in a tunnel sees
// most of the lining so) this tilts the fitted normal towards the rays by about sigma^2 sin(a) /
// extent^2: a few milliradians, enough to turn the lining's planes into spurious, biased
// along-track constraints. The cluster therefore also sums sigma_i^2 r_i r_i^T (`noise_outer`),
// and its shape is taken from the surface covariance C - noise_outer / N (VoxelMap, Yuan et al.
// 2022, models the same noise per point).
//
// Motion: the points of a sweep were measured over its duration and de-skewed to its end with
// the odometry's motion at the time. The cluster also sums each point's age (time from the point
// to the frame's end, `sum_age_s`), so that a later, better motion estimate can re-de-skew it: a
// voxel's points come from one part of the sweep, so the correction is one rigid motion at the
// cluster's mean age (refine/deskew_correction.h).
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

namespace metroloc::lidar {

struct PointCluster {
  double n = 0.0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sum_outer = Eigen::Matrix3d::Zero();    // sum of p p^T
  Eigen::Matrix3d noise_outer = Eigen::Matrix3d::Zero();  // sum of sigma^2 r r^T (range noise along the ray r)
  double sum_age_s = 0.0;  // sum of the points' ages: time from the point to the frame's end (s)

  void add(const Eigen::Vector3d& p) {
    n += 1.0;
    sum += p;
    sum_outer += p * p.transpose();
  }
  // A point with range noise sigma_m along the unit ray direction `ray`.
  void add(const Eigen::Vector3d& p, const Eigen::Vector3d& ray, double sigma_m) {
    add(p);
    noise_outer += (sigma_m * sigma_m) * ray * ray.transpose();
  }
  // The same, measured age_s before the frame's end.
  void add(const Eigen::Vector3d& p, const Eigen::Vector3d& ray, double sigma_m, double age_s) {
    add(p, ray, sigma_m);
    sum_age_s += age_s;
  }
  void add(const PointCluster& o) {
    n += o.n;
    sum += o.sum;
    sum_outer += o.sum_outer;
    noise_outer += o.noise_outer;
    sum_age_s += o.sum_age_s;
  }
  Eigen::Vector3d mean() const { return sum / n; }
  double meanAge() const { return n > 0 ? sum_age_s / n : 0.0; }
  Eigen::Matrix3d covariance() const {
    const Eigen::Vector3d m = mean();
    return sum_outer / n - m * m.transpose();
  }
  // The covariance of the surface the points lie on: the scatter less the expected range noise.
  Eigen::Matrix3d surfaceCovariance() const { return covariance() - noise_outer / n; }
  // The statistics of the same points seen through T (x' = R x + t).
  PointCluster transformed(const Eigen::Isometry3d& T) const {
    const Eigen::Matrix3d R = T.linear();
    const Eigen::Vector3d t = T.translation();
    PointCluster c;
    c.n = n;
    c.sum = R * sum + n * t;
    const Eigen::Vector3d Rs = R * sum;
    c.sum_outer = R * sum_outer * R.transpose() + Rs * t.transpose() + t * Rs.transpose() + n * t * t.transpose();
    c.noise_outer = R * noise_outer * R.transpose();
    c.sum_age_s = sum_age_s;
    return c;
  }
};

// Eigen-decomposition of a cluster's surface covariance: eigenvalues ascending, vectors as columns.
struct ClusterShape {
  Eigen::Vector3d eigenvalues;  // m^2, ascending
  Eigen::Matrix3d eigenvectors;
  Eigen::Vector3d mean;
  // Plane: normal = smallest; thickness = sqrt(smallest eigenvalue), extent = sqrt(middle).
  Eigen::Vector3d normal() const { return eigenvectors.col(0); }
  // Line: direction = largest; spread across it = sqrt(middle eigenvalue).
  Eigen::Vector3d direction() const { return eigenvectors.col(2); }
};

inline ClusterShape shapeOf(const PointCluster& c) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(c.surfaceCovariance());
  return {es.eigenvalues(), es.eigenvectors(), c.mean()};
}

}  // namespace metroloc::lidar
