#include "stagekit/progress.h"

#include <gtest/gtest.h>

using metroloc::Progress;

TEST(Progress, LineShowsCountShareRateAndEta) {
  // 250 of 1000 frames in 10 s: 25/s, 750 left, 30 s to go.
  EXPECT_EQ(Progress::format("ingest", "frames", 250, 1000, 10.0), "[ingest] frames 250/1000 (25.0%) 25.0/s ETA 0:30");
}

TEST(Progress, LongEtaUsesHours) {
  EXPECT_EQ(Progress::format("refine", "iter", 1, 1000, 10.0), "[refine] iter 1/1000 (0.1%) 0.1/s ETA 2:46:30");
}

TEST(Progress, UnknownTotalShowsElapsed) {
  EXPECT_EQ(Progress::format("ingest", "messages", 500, 0, 5.0), "[ingest] messages 500 100.0/s elapsed 0:05");
}

TEST(Progress, NoRateYetGivesUnknownEta) {
  EXPECT_EQ(Progress::format("x", "y", 0, 10, 0.0), "[x] y 0/10 (0.0%) 0.0/s ETA ?");
}
