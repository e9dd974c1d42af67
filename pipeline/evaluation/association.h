#pragma once
// Pairing the poses of two trajectories: by time (evo's association, evo.core.sync) or by index.
#include <cstddef>
#include <vector>

namespace metroloc::evaluation {

// Pose ref_index[k] of the reference goes with pose est_index[k] of the estimate.
struct Association {
  std::vector<std::size_t> ref_index;
  std::vector<std::size_t> est_index;
  std::size_t size() const { return ref_index.size(); }
};

// evo's association by timestamp: each stamp of the shorter series (the estimate when both are
// equally long), in order, is paired with the nearest stamp of the longer series (the first of
// equally near ones) when the two are at most `max_diff_s` apart. A stamp of the longer series can
// be used more than once. Both series must be sorted (non-decreasing); duplicates are allowed.
Association associateByTime(const std::vector<double>& ref_stamps_s, const std::vector<double>& est_stamps_s,
                            double max_diff_s);

// Pose i with pose i, for files without time (KITTI). Throws std::invalid_argument unless the counts
// are equal.
Association associateByIndex(std::size_t ref_count, std::size_t est_count);

}  // namespace metroloc::evaluation
