// Stamp checks of one stream (formats/ingest/stream_check.h).
#include <gtest/gtest.h>

#include "formats/ingest/stream_check.h"
#include "stagekit/errors.h"

using namespace metroloc;

namespace {

MessageTimes at(double stamp_s, double bag_s) {
  return MessageTimes{static_cast<std::int64_t>(std::llround(stamp_s * 1e9)), static_cast<std::int64_t>(std::llround(bag_s * 1e9))};
}

}  // namespace

TEST(StreamCheck, CountsRateAndPeriods) {
  IngestConfig config;
  StreamCheck c("imu", 200.0, StampSource::kHeader, 0.0, config);
  for (int i = 0; i < 201; ++i) ASSERT_TRUE(c.accept(at(10.0 + i * 0.005, 20.0 + i * 0.005)));
  EXPECT_EQ(c.messages(), 201u);
  EXPECT_EQ(c.kept(), 201u);
  EXPECT_NEAR(c.rate_hz(), 200.0, 1e-9);
  const auto r = c.report();
  EXPECT_NEAR(r["period_s"]["min"].get<double>(), 0.005, 1e-12);
  EXPECT_NEAR(r["period_s"]["max"].get<double>(), 0.005, 1e-12);
  EXPECT_NEAR(r["bag_minus_stamp_s"]["mean"].get<double>(), 10.0, 1e-12);
  EXPECT_EQ(r["gaps"]["count"], 0);
  EXPECT_EQ(r["duplicates"]["count"], 0);
}

TEST(StreamCheck, FindsGapsDuplicatesOutOfOrderAndClockJumps) {
  IngestConfig config;  // gap_factor 3, max_backward_jump_s 0.001, clock_jump_s 0.5
  StreamCheck c("imu", 100.0, StampSource::kHeader, 0.0, config);
  EXPECT_EQ(c.accept(at(1.00, 1.00)), 1.00);
  EXPECT_TRUE(c.accept(at(1.01, 1.01)));
  EXPECT_FALSE(c.accept(at(1.01, 1.012)));   // duplicate: dropped
  EXPECT_FALSE(c.accept(at(1.0095, 1.013)));  // 0.5 ms back: out of order, dropped
  EXPECT_TRUE(c.accept(at(1.02, 1.02)));
  EXPECT_TRUE(c.accept(at(1.045, 1.045)));  // 2.5 periods: not a gap
  EXPECT_TRUE(c.accept(at(1.09, 1.09)));  // 4.5 periods: a gap
  EXPECT_TRUE(c.accept(at(11.10, 1.10)));  // the header clock jumps 10 s, the bag's does not: a jump (and a gap)
  EXPECT_EQ(c.duplicates(), 1u);
  EXPECT_EQ(c.outOfOrder(), 1u);
  EXPECT_EQ(c.gaps(), 2u);
  EXPECT_EQ(c.clockJumps(), 1u);
  EXPECT_EQ(c.kept(), 6u);
  EXPECT_EQ(c.messages(), 8u);
  const auto r = c.report();
  EXPECT_NEAR(r["gaps"]["events"][0]["t_s"].get<double>(), 1.045, 1e-12);
  EXPECT_NEAR(r["gaps"]["events"][0]["dt_s"].get<double>(), 0.045, 1e-12);
  EXPECT_NEAR(r["gaps"]["longest_s"].get<double>(), 10.01, 1e-9);
  EXPECT_NEAR(r["out_of_order"]["events"][0]["back_s"].get<double>(), 0.0005, 1e-12);
  EXPECT_NEAR(r["clock_jumps"]["events"][0]["stamp_step_s"].get<double>(), 10.01, 1e-9);
  EXPECT_NEAR(r["clock_jumps"]["events"][0]["bag_step_s"].get<double>(), 0.01, 1e-9);
}

TEST(StreamCheck, ABackwardJumpBeyondTheLimitIsAnInputError) {
  IngestConfig config;
  config.max_backward_jump_s = 0.001;
  StreamCheck c("lidar", 10.0, StampSource::kHeader, 0.0, config);
  c.accept(at(5.0, 5.0));
  c.accept(at(5.1, 5.1));
  try {
    c.accept(at(4.9, 5.2));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "header stamp goes back by 0.200000000 s, from 5.100000000 to 4.900000000 s (ingest.max_backward_jump_s = 0.001)");
  }
}

TEST(StreamCheck, BagTimeBaseAndTimeOffset) {
  IngestConfig config;
  StreamCheck c("camera", 20.0, StampSource::kBag, 0.25, config);
  EXPECT_NEAR(*c.accept(at(1.0, 2.0)), 2.25, 1e-12);
  // The header going back does not matter in the bag time base.
  EXPECT_NEAR(*c.accept(at(0.5, 2.05)), 2.30, 1e-12);
}

TEST(StreamCheck, EventListsAreCappedButCountsAreNot) {
  IngestConfig config;
  config.max_listed_events = 3;
  StreamCheck c("wheel", 50.0, StampSource::kHeader, 0.0, config);
  for (int i = 0; i < 10; ++i) c.accept(at(i * 1.0, i * 1.0));
  EXPECT_EQ(c.gaps(), 9u);
  EXPECT_EQ(c.report()["gaps"]["events"].size(), 3u);
}

TEST(StreamCheck, NanosecondsToSecondsKeepsEpochPrecision) {
  const std::int64_t t = 1650410295448622123;
  EXPECT_NEAR(nsToSeconds(t) - 1650410295.0, 0.448622123, 2.5e-7);
  EXPECT_DOUBLE_EQ(nsToSeconds(991587364520), 991.58736452);
  EXPECT_EQ(nsToSeconds(-1500000000), -1.5);
}
