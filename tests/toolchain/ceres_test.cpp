// Ceres with SuiteSparse: the refinement's solver (SPARSE_NORMAL_CHOLESKY on CHOLMOD).
#include <ceres/ceres.h>
#include <gtest/gtest.h>

namespace {

struct LineResidual {
  LineResidual(double x, double y) : x_(x), y_(y) {}
  template <typename T>
  bool operator()(const T* ab, T* r) const {
    r[0] = T(y_) - (ab[0] * T(x_) + ab[1]);
    return true;
  }
  double x_, y_;
};

TEST(Toolchain, CeresSolvesWithSparseNormalCholeskyOnSuiteSparse) {
  ASSERT_TRUE(ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE));
  double ab[2] = {0.0, 0.0};
  ceres::Problem problem;
  for (int i = 0; i < 50; ++i) {
    const double x = i * 0.1;
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<LineResidual, 1, 2>(new LineResidual(x, 2.5 * x - 1.0)),
                             nullptr, ab);
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  options.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  ASSERT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
  EXPECT_NEAR(ab[0], 2.5, 1e-9);
  EXPECT_NEAR(ab[1], -1.0, 1e-9);
}

}  // namespace
