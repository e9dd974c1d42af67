#include "evaluation/association.h"

#include <stdexcept>

#include <gtest/gtest.h>

namespace metroloc::evaluation {
namespace {

using Indices = std::vector<std::size_t>;

TEST(AssociateByTime, PairsEachStampOfTheShorterWithTheNearestWithinMaxDiff) {
  const std::vector<double> ref = {0.0, 0.1, 0.2, 0.3, 0.4, 0.5};
  const std::vector<double> est = {0.004, 0.21, 0.33, 0.52};  // 0.33 and 0.52 are 0.03 and 0.02 off
  const Association a = associateByTime(ref, est, 0.01);
  EXPECT_EQ(a.est_index, (Indices{0, 1}));
  EXPECT_EQ(a.ref_index, (Indices{0, 2}));
  const Association wide = associateByTime(ref, est, 0.025);
  EXPECT_EQ(wide.est_index, (Indices{0, 1, 3}));
  EXPECT_EQ(wide.ref_index, (Indices{0, 2, 5}));
}

TEST(AssociateByTime, MaxDiffIsInclusive) {
  const Association a = associateByTime({1.0, 2.0}, {1.5}, 0.5);
  EXPECT_EQ(a.ref_index, (Indices{0}));  // both 0.5 away: the first
  EXPECT_EQ(associateByTime({1.0, 2.0}, {1.5}, 0.4999).size(), 0u);
}

TEST(AssociateByTime, TheShorterSeriesIsTheOneWalked) {
  // The estimate is longer here, so each reference stamp looks for its nearest estimate stamp.
  const std::vector<double> ref = {1.0, 2.0};
  const std::vector<double> est = {0.9, 0.99, 1.02, 1.98, 2.5};
  const Association a = associateByTime(ref, est, 0.05);
  EXPECT_EQ(a.ref_index, (Indices{0, 1}));
  EXPECT_EQ(a.est_index, (Indices{1, 3}));
  // Equally long: the estimate is walked.
  const Association b = associateByTime({1.0, 1.004}, {1.003, 2.0}, 0.01);
  EXPECT_EQ(b.est_index, (Indices{0}));
  EXPECT_EQ(b.ref_index, (Indices{1}));
}

TEST(AssociateByTime, AStampOfTheLongerMayServeTwiceAndDuplicatesGiveTheFirst) {
  const std::vector<double> ref = {0.0, 1.0, 1.0, 1.0, 2.0, 3.0};
  const std::vector<double> est = {0.995, 1.004, 2.9};
  const Association a = associateByTime(ref, est, 0.01);
  EXPECT_EQ(a.est_index, (Indices{0, 1}));
  EXPECT_EQ(a.ref_index, (Indices{1, 1}));
}

TEST(AssociateByTime, StampsBeyondEitherEnd) {
  const Association a = associateByTime({10.0, 11.0, 12.0}, {9.995, 12.004, 13.0}, 0.01);
  EXPECT_EQ(a.est_index, (Indices{0, 1}));
  EXPECT_EQ(a.ref_index, (Indices{0, 2}));
  EXPECT_EQ(associateByTime({}, {1.0}, 0.01).size(), 0u);
}

TEST(AssociateByIndex, PairsIWithIAndNeedsEqualCounts) {
  const Association a = associateByIndex(3, 3);
  EXPECT_EQ(a.ref_index, (Indices{0, 1, 2}));
  EXPECT_EQ(a.est_index, (Indices{0, 1, 2}));
  EXPECT_THROW(associateByIndex(3, 4), std::invalid_argument);
}

}  // namespace
}  // namespace metroloc::evaluation
