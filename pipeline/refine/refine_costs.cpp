#include "refine/refine_costs.h"

#include "refine/landmark_factors.h"

namespace metroloc::refine {

ceres::CostFunction* makePlaneLandmarkCost(const lidar::PointCluster& c, double sigma_m, double max_eff, double wt) {
  return PlaneLandmarkFactor::Create(c, sigma_m, max_eff, wt);
}
ceres::CostFunction* makeLineLandmarkCost(const lidar::PointCluster& c, double sigma_m, double max_eff, double wt) {
  return LineLandmarkFactor::Create(c, sigma_m, max_eff, wt);
}
ceres::CostFunction* makeLinePointPrior(const Eigen::Vector3d& c0, const Eigen::Vector3d& u0, double sigma_m) {
  return LinePointPrior::Create(c0, u0, sigma_m);
}
ceres::CostFunction* makeGnssPositionCost(const Eigen::Vector3d& z, const Eigen::Matrix3d& cov,
                                          const Eigen::Vector3d& lever, double dt_s) {
  return GnssPositionFactor::Create(z, cov, lever, dt_s);
}
ceres::CostFunction* makeGnssPositionWithErrorCost(const Eigen::Vector3d& z, const Eigen::Matrix3d& cov,
                                                   const Eigen::Vector3d& lever, double dt_s) {
  return GnssPositionWithErrorFactor::Create(z, cov, lever, dt_s);
}
ceres::CostFunction* makeGnssErrorProcessCost(const Eigen::Matrix3d& cov, double dt_s, double tau_s) {
  return GnssErrorProcessFactor::Create(cov, dt_s, tau_s);
}
ceres::CostFunction* makeGnssErrorStationaryCost(const Eigen::Matrix3d& cov) {
  return GnssErrorProcessFactor::CreateStationary(cov);
}
ceres::CostFunction* makeWheelSpeedCost(double speed_m_s, double sigma_m_s) {
  return WheelSpeedFactor::Create(speed_m_s, sigma_m_s);
}
ceres::CostFunction* makeBiasPrior(const Eigen::Vector3d& ba0, const Eigen::Vector3d& bg0, double sa, double sg) {
  return BiasPrior::Create(ba0, bg0, sa, sg);
}

}  // namespace metroloc::refine
