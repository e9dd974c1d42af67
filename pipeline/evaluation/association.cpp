#include "evaluation/association.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace metroloc::evaluation {

namespace {

// Index of the stamp in sorted `stamps` nearest to `t` (the first of equally near ones), as
// argmin(|stamps - t|) would give it.
std::size_t nearest(const std::vector<double>& stamps, double t) {
  const auto it = std::lower_bound(stamps.begin(), stamps.end(), t);
  std::size_t best = static_cast<std::size_t>(it - stamps.begin());
  if (best == stamps.size()) best = stamps.size() - 1;
  if (best > 0 && std::abs(stamps[best - 1] - t) <= std::abs(stamps[best] - t)) best = best - 1;
  // Equal stamps (or differences that round alike) just before: take the first of them.
  while (best > 0 && std::abs(stamps[best - 1] - t) == std::abs(stamps[best] - t)) --best;
  return best;
}

}  // namespace

Association associateByTime(const std::vector<double>& ref_stamps_s, const std::vector<double>& est_stamps_s,
                            double max_diff_s) {
  Association a;
  if (ref_stamps_s.empty() || est_stamps_s.empty()) return a;
  const bool estLonger = est_stamps_s.size() > ref_stamps_s.size();
  const auto& shorter = estLonger ? ref_stamps_s : est_stamps_s;
  const auto& longer = estLonger ? est_stamps_s : ref_stamps_s;
  auto& shortIndex = estLonger ? a.ref_index : a.est_index;
  auto& longIndex = estLonger ? a.est_index : a.ref_index;
  for (std::size_t i = 0; i < shorter.size(); ++i) {
    const std::size_t j = nearest(longer, shorter[i]);
    if (std::abs(longer[j] - shorter[i]) <= max_diff_s) {
      shortIndex.push_back(i);
      longIndex.push_back(j);
    }
  }
  return a;
}

Association associateByIndex(std::size_t ref_count, std::size_t est_count) {
  if (ref_count != est_count) {
    throw std::invalid_argument("pairing by index needs as many estimated poses as reference poses (" +
                                std::to_string(est_count) + " and " + std::to_string(ref_count) + ")");
  }
  Association a;
  a.ref_index.resize(ref_count);
  a.est_index.resize(ref_count);
  for (std::size_t i = 0; i < ref_count; ++i) a.ref_index[i] = a.est_index[i] = i;
  return a;
}

}  // namespace metroloc::evaluation
