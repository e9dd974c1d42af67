#pragma once
// The ingest stage's settings: the `ingest:` section of config/defaults.yaml, same names.

namespace metroloc {

struct IngestConfig {
  // A sensor's stamp going back by more than this is an error (exit 3); a smaller step back, or a
  // repeated stamp, drops the message (counted as out_of_order or duplicate). Seconds.
  double max_backward_jump_s = 0.001;
  // A gap: consecutive messages of a sensor more than gap_factor nominal periods (1 / rate_hz) apart.
  double gap_factor = 3.0;
  // A clock jump: between consecutive messages, the header stamp steps by more than this much more
  // or less than the bag record time does (the sensor's clock was reset or resynchronised). Seconds.
  double clock_jump_s = 0.5;
  // Warn when a sensor's measured rate differs from its rig rate_hz by more than this fraction.
  double rate_tolerance = 0.1;
  // Warn when header stamps and bag record times differ by more than this on average (the
  // sensor's clock is not the recorder's: expected without PTP, but later stages must not mix them). Seconds.
  double stamp_offset_warn_s = 1.0;
  // Warn when a LiDAR point's time lies outside [-tolerance, sweep_s + tolerance] of its frame
  // (a wrong lidar.time_encoding is the usual cause). Seconds.
  double point_time_tolerance_s = 0.01;
  // Events (gaps, duplicates, ...) listed per kind and sensor in report.json; all are counted.
  int max_listed_events = 20;
};

}  // namespace metroloc
