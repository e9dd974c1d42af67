#pragma once
// A segment of a run (docs/ODOMETRY.md, "Segments"): the time window of the recording the odometry
// covers (odometry.segment.start_s, end_s: seconds after the first IMU reading) and, for a segment
// that does not begin at the run's start, the state it starts from (odometry.segment.start_state:
// a metroloc.odometry_start_state/1 file, output_schema/odometry_start_state.schema.json, made by
// scripts/odometry_segments.py from another pass over the run).
#include <filesystem>
#include <limits>

#include "odometry/start_alignment.h"
#include "stagekit/config.h"

namespace metroloc {

struct OdometrySegment {
  double start_t_s = -std::numeric_limits<double>::infinity();  // recording time; -inf: the run's start
  double end_t_s = std::numeric_limits<double>::infinity();      // +inf: to the end
  std::filesystem::path start_state;                             // empty: the start alignment at rest
  bool whole_run() const { return start_state.empty() && end_t_s == std::numeric_limits<double>::infinity(); }
};

// The odometry.segment keys (`c`: the odometry section) against the first IMU reading's time:
// ConfigError naming the key (negative times, end before start, a start after 0 without a state
// file or a state file for a segment that begins at the run's start). `runDir` resolves a relative
// start_state.
OdometrySegment segmentOf(const Config& c, const std::filesystem::path& runDir, double t_first_imu_s);

// The state file: its state and sigmas, and the georeference of the frame the state is in (as the
// start alignment would have found it, for georef.json and the Earth model). InputError naming the
// file and the field.
odometry::StartAlignment readStartState(const std::filesystem::path& file);

}  // namespace metroloc
