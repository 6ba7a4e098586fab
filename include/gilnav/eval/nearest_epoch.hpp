// Time association of the evaluation: the nearest element of a time-ordered sequence to t within a
// tolerance (elements with a member `t` of GpsTime), optionally only among those a predicate accepts.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "gilnav/core/time.hpp"

namespace gilnav {

// The element nearest to t (of the two around it) within tol that accept(element) takes; nullptr
// when none. Ties: the earlier one.
template <typename T, typename Accept>
const T* nearest_epoch(const std::vector<T>& v, const GpsTime& t, double tol, Accept&& accept) {
  auto it = std::lower_bound(v.begin(), v.end(), t, [](const T& e, const GpsTime& x) { return e.t < x; });
  const T* best = nullptr;
  double best_dt = tol;
  for (auto c : {it, it == v.begin() ? v.end() : it - 1}) {
    if (c == v.end()) continue;
    const double dt = std::abs(c->t - t);
    if (dt <= best_dt && accept(*c)) {
      best = &*c;
      best_dt = dt;
    }
  }
  return best;
}

}  // namespace gilnav
