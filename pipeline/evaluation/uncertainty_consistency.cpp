#include "evaluation/uncertainty_consistency.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace metroloc::evaluation {

UncertaintyConsistency uncertaintyConsistency(const std::vector<double>& t, const TrackFrameErrors& e,
                                              const std::vector<double>& st, const std::vector<double>& sa,
                                              const std::vector<double>& sc, const std::vector<double>& sv) {
  if (e.along_m.size() != t.size() || e.cross_m.size() != t.size() || e.vertical_m.size() != t.size())
    throw std::invalid_argument("uncertaintyConsistency: errors and stamps differ in length");
  if (sa.size() != st.size() || sc.size() != st.size() || sv.size() != st.size())
    throw std::invalid_argument("uncertaintyConsistency: sigma columns differ in length");
  for (std::size_t i = 0; i < st.size(); ++i) {
    if (i > 0 && !(st[i] > st[i - 1])) throw std::invalid_argument("uncertaintyConsistency: sigma times do not increase");
    if (!(sa[i] > 0) || !(sc[i] > 0) || !(sv[i] > 0)) throw std::invalid_argument("uncertaintyConsistency: a sigma is not positive");
  }
  UncertaintyConsistency out;
  if (st.empty()) return out;
  struct Acc {
    double n1 = 0, n2 = 0, n3 = 0, ss = 0;
    void add(double z) {
      const double a = std::abs(z);
      n1 += a <= 1.0, n2 += a <= 2.0, n3 += a <= 3.0, ss += z * z;
    }
    AxisConsistency done(double n) const { return {n1 / n, n2 / n, n3 / n, std::sqrt(ss / n)}; }
  } along, cross, vertical;
  auto sigmaAt = [&](const std::vector<double>& s, std::size_t j, double w) { return (1 - w) * s[j] + w * s[j + 1]; };
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] < st.front() || t[i] > st.back()) continue;
    std::size_t j = 0;
    double w = 0.0;
    if (st.size() > 1) {
      j = static_cast<std::size_t>(std::upper_bound(st.begin(), st.end(), t[i]) - st.begin());
      j = std::clamp<std::size_t>(j, 1, st.size() - 1) - 1;
      w = (t[i] - st[j]) / (st[j + 1] - st[j]);
    }
    const auto sig = [&](const std::vector<double>& s) { return st.size() > 1 ? sigmaAt(s, j, w) : s[0]; };
    along.add(e.along_m[i] / sig(sa));
    cross.add(e.cross_m[i] / sig(sc));
    vertical.add(e.vertical_m[i] / sig(sv));
    ++out.poses;
  }
  if (out.poses == 0) return out;
  const double n = static_cast<double>(out.poses);
  out.along = along.done(n), out.cross = cross.done(n), out.vertical = vertical.done(n);
  return out;
}

}  // namespace metroloc::evaluation
