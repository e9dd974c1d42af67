#include "sim/motion_profile.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace metroloc::sim {
namespace {

// Time and distance to change speed from 0 to v (or v to 0) with acceleration limit a and jerk j.
struct Ramp { double t, d, aPeak, tJerk, tConst; };
Ramp ramp(double v, double a, double j) {
  Ramp r{};
  if (v * j >= a * a) {  // trapezoidal acceleration
    r.aPeak = a;
    r.tJerk = a / j;
    r.tConst = v / a - a / j;
  } else {  // triangular
    r.aPeak = std::sqrt(v * j);
    r.tJerk = r.aPeak / j;
    r.tConst = 0;
  }
  r.t = 2 * r.tJerk + r.tConst;
  r.d = 0.5 * v * r.t;  // symmetric acceleration: mean speed v/2
  return r;
}

}  // namespace

MotionProfile::MotionProfile(const MotionSpec& spec, double line_length_m) : spec_(spec) {
  if (spec.cruise_speed_mps <= 0 || spec.max_accel_mps2 <= 0 || spec.max_decel_mps2 <= 0 || spec.max_jerk_mps3 <= 0)
    throw std::invalid_argument("motion: speeds, accelerations and jerk must be positive");
  const double end = spec.end_chainage_m > 0 ? spec.end_chainage_m : line_length_m - 5.0;
  s_ = spec.start_chainage_m;
  addHold(spec.start_dwell_s);
  std::vector<StationStop> stops = spec.stops;
  stops.push_back({end, spec.end_dwell_s});
  for (const auto& st : stops) {
    if (st.chainage_m <= s_ + 1e-6)
      throw std::invalid_argument("motion: stop at chainage " + std::to_string(st.chainage_m) +
                                  " m is not ahead of the previous one at " + std::to_string(s_) + " m");
    addMove(st.chainage_m - s_, spec.cruise_speed_mps);
    addHold(st.dwell_s);
  }
  duration_s_ = t_;
  segs_.push_back({t_, s_, 0, 0, 0});
}

void MotionProfile::addJerk(double duration, double jerk) {
  if (duration <= 0) return;
  segs_.push_back({t_, s_, v_, a_, jerk});
  const double T = duration;
  s_ += v_ * T + 0.5 * a_ * T * T + jerk * T * T * T / 6.0;
  v_ += a_ * T + 0.5 * jerk * T * T;
  a_ += jerk * T;
  t_ += T;
  maxSpeed_ = std::max(maxSpeed_, v_);
}

void MotionProfile::addHold(double duration) {
  v_ = a_ = 0;
  addJerk(duration, 0.0);
}

void MotionProfile::addMove(double D, double vMax) {
  const double j = spec_.max_jerk_mps3;
  auto total = [&](double v) { return ramp(v, spec_.max_accel_mps2, j).d + ramp(v, spec_.max_decel_mps2, j).d; };
  double v = vMax;
  if (total(v) > D) {  // too short to reach cruise: the highest speed that fits
    double lo = 0, hi = vMax;
    for (int i = 0; i < 200; ++i) {
      const double mid = 0.5 * (lo + hi);
      (total(mid) > D ? hi : lo) = mid;
    }
    v = lo;
  }
  const Ramp up = ramp(v, spec_.max_accel_mps2, j), down = ramp(v, spec_.max_decel_mps2, j);
  const double sStart = s_;
  addJerk(up.tJerk, j);
  addJerk(up.tConst, 0);
  addJerk(up.tJerk, -j);
  a_ = 0;
  v_ = v;
  addJerk((D - up.d - down.d) / v, 0);
  addJerk(down.tJerk, -j);
  addJerk(down.tConst, 0);
  addJerk(down.tJerk, j);
  s_ = sStart + D;  // exact by construction; removes rounding
  v_ = a_ = 0;
}

MotionState MotionProfile::at(double t) const {
  auto it = std::upper_bound(segs_.begin(), segs_.end(), t, [](double x, const Segment& s) { return x < s.t0; });
  const Segment& g = it == segs_.begin() ? segs_.front() : *(it - 1);
  const double T = std::max(0.0, t - g.t0);
  if (&g == &segs_.back()) return {g.s0, 0, 0, 0};
  return {g.s0 + g.v0 * T + 0.5 * g.a0 * T * T + g.j * T * T * T / 6.0, g.v0 + g.a0 * T + 0.5 * g.j * T * T,
          g.a0 + g.j * T, g.j};
}

}  // namespace metroloc::sim
