#include "evaluation/uncertainty_consistency.h"

#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

namespace metroloc::evaluation {
namespace {

// Errors drawn with the sigmas the estimator claims (growing in time), then scaled.
UncertaintyConsistency draw(double scale, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  std::vector<double> t, st{0.0, 50.0, 100.0}, sa{0.01, 0.1, 0.2}, sc{0.02, 0.05, 0.3}, sv{0.01, 0.01, 0.1};
  TrackFrameErrors e;
  for (int i = 0; i < 20000; ++i) {
    const double ti = 100.0 * i / 19999.0;
    const double w = ti <= 50 ? ti / 50 : (ti - 50) / 50;
    const int j = ti <= 50 ? 0 : 1;
    auto s = [&](const std::vector<double>& v) { return (1 - w) * v[j] + w * v[j + 1]; };
    t.push_back(ti);
    e.along_m.push_back(scale * s(sa) * N(rng));
    e.cross_m.push_back(scale * s(sc) * N(rng));
    e.vertical_m.push_back(scale * s(sv) * N(rng));
  }
  t.push_back(120.0);  // outside the sigmas' span: not counted
  e.along_m.push_back(1.0), e.cross_m.push_back(1.0), e.vertical_m.push_back(1.0);
  return uncertaintyConsistency(t, e, st, sa, sc, sv);
}

TEST(UncertaintyConsistency, RightSigmasGiveTheGaussianShares) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const auto c = draw(1.0, seed);
    EXPECT_EQ(c.poses, 20000u);
    for (const auto& a : {c.along, c.cross, c.vertical}) {
      EXPECT_NEAR(a.within_1_sigma, 0.683, 0.015);
      EXPECT_NEAR(a.within_2_sigma, 0.954, 0.008);
      EXPECT_NEAR(a.within_3_sigma, 0.997, 0.003);
      EXPECT_NEAR(a.normalised_rms, 1.0, 0.03);
    }
  }
}

TEST(UncertaintyConsistency, OverconfidentSigmasShow) {
  const auto c = draw(2.5, 4u);  // errors 2.5x what the sigmas say
  EXPECT_NEAR(c.cross.normalised_rms, 2.5, 0.08);
  EXPECT_LT(c.cross.within_1_sigma, 0.35);
}

TEST(UncertaintyConsistency, RejectsBadSigmas) {
  TrackFrameErrors e;
  e.along_m = e.cross_m = e.vertical_m = {0.0};
  EXPECT_THROW(uncertaintyConsistency({0.0}, e, {0.0, 1.0}, {0.1, 0.0}, {0.1, 0.1}, {0.1, 0.1}), std::invalid_argument);
  EXPECT_THROW(uncertaintyConsistency({0.0}, e, {1.0, 0.0}, {0.1, 0.1}, {0.1, 0.1}, {0.1, 0.1}), std::invalid_argument);
  EXPECT_THROW(uncertaintyConsistency({0.0, 1.0}, e, {0.0}, {0.1}, {0.1}, {0.1}), std::invalid_argument);
}

}  // namespace
}  // namespace metroloc::evaluation
