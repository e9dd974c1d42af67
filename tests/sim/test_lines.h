#pragma once
// Lines used by the simulator tests.
#include "sim/line_geometry.h"

namespace metroloc::sim::testing {

// Straight, clothoid, left arc R=300 m with cant, clothoid, straight; 3 % gradient then -1 %.
inline LineSpec curvedLine() {
  LineSpec s;
  using T = AlignmentElement::Type;
  s.horizontal = {{T::Straight, 100, 0, true, 0},
                  {T::Clothoid, 60, 0, true, 0},
                  {T::Arc, 200, 300, true, 0.1},
                  {T::Clothoid, 60, 0, true, 0},
                  {T::Straight, 100, 0, true, 0}};
  s.vertical = {{150, 0.0}, {200, 0.03}, {170, -0.01}};
  s.start_heading_rad = 0.3;
  s.seed = 7;
  return s;
}

}  // namespace metroloc::sim::testing
