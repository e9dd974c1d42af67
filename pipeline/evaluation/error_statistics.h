#pragma once
// Summary statistics of a set of errors, as evo reports them.
#include <cstddef>
#include <vector>

namespace metroloc::evaluation {

struct ErrorStatistics {
  double rmse = 0.0;    // sqrt(sse / pairs)
  double mean = 0.0;
  double median = 0.0;  // the mean of the two middle values for an even count
  double std = 0.0;     // population standard deviation (divides by pairs, as numpy.std)
  double min = 0.0;
  double max = 0.0;
  double sse = 0.0;     // sum of squared errors
  std::size_t pairs = 0;
};

// Throws std::invalid_argument if `errors` is empty.
ErrorStatistics computeStatistics(const std::vector<double>& errors);

}  // namespace metroloc::evaluation
