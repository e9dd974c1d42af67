#pragma once
// Does a trajectory's own uncertainty hold its true error? For each track-frame axis, the true
// errors of the poses divided by the sigma the estimator gave for them (interpolated in time): the
// share within 1, 2 and 3 sigma (0.683, 0.954, 0.997 if the sigmas are right and the errors
// Gaussian) and the RMS of the normalised error (1 if right, above 1: the estimator is
// overconfident, below: pessimistic). Errors along a trajectory are correlated, so over one run the
// shares scatter far more than over independent samples: read them as a calibration check, not a test.
#include <cstddef>
#include <vector>

#include "evaluation/track_frame_errors.h"

namespace metroloc::evaluation {

struct AxisConsistency {
  double within_1_sigma = 0.0, within_2_sigma = 0.0, within_3_sigma = 0.0;
  double normalised_rms = 0.0;
};

struct UncertaintyConsistency {
  std::size_t poses = 0;  // paired poses inside the sigmas' time span
  AxisConsistency along, cross, vertical;
};

// `stamps_s` and `errors`: the paired poses and their true track-frame errors (same length);
// the sigmas: per time `sigma_t_s` (increasing), metres, all > 0. Throws std::invalid_argument on
// mismatched lengths, times that do not increase or a sigma that is not positive.
UncertaintyConsistency uncertaintyConsistency(const std::vector<double>& stamps_s, const TrackFrameErrors& errors,
                                              const std::vector<double>& sigma_t_s, const std::vector<double>& sigma_along_m,
                                              const std::vector<double>& sigma_cross_m,
                                              const std::vector<double>& sigma_vertical_m);

}  // namespace metroloc::evaluation
