#pragma once
// The vehicle's progress along the line, s(t): at rest at the start, jerk-limited acceleration to
// the cruise speed, braking to a stop at each station, dwell, and a final stop. Piecewise constant
// jerk, so s(t) is C2 and evaluated exactly (no integration error).
#include <vector>

namespace metroloc::sim {

struct StationStop {
  double chainage_m = 0.0;  // where the vehicle stands still (front of the vehicle's IMU)
  double dwell_s = 20.0;
};

struct MotionSpec {
  double cruise_speed_mps = 11.1;  // 40 km/h
  double max_accel_mps2 = 0.8;     // metro service acceleration
  double max_decel_mps2 = 0.8;     // service braking
  double max_jerk_mps3 = 0.6;      // ride comfort limit
  double start_dwell_s = 10.0;     // at rest before departure (IMU initialisation)
  double end_dwell_s = 3.0;        // at rest after the final stop
  double start_chainage_m = 5.0;
  double end_chainage_m = 0.0;     // final stop; <= 0: line length minus 5 m
  std::vector<StationStop> stops;  // in increasing chainage
};

struct MotionState {
  double s_m, v_mps, a_mps2, jerk_mps3;
};

class MotionProfile {
 public:
  MotionProfile(const MotionSpec& spec, double line_length_m);
  MotionState at(double t_s) const;
  double duration_s() const { return duration_s_; }
  double maxSpeed_mps() const { return maxSpeed_; }

 private:
  struct Segment { double t0, s0, v0, a0, j; };
  void addMove(double distance_m, double cruise_mps);
  void addJerk(double duration_s, double jerk);
  void addHold(double duration_s);

  std::vector<Segment> segs_;
  double t_ = 0, s_ = 0, v_ = 0, a_ = 0;
  double duration_s_ = 0, maxSpeed_ = 0;
  MotionSpec spec_;
};

}  // namespace metroloc::sim
