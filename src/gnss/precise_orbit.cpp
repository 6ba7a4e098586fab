#include "gilnav/gnss/precise_orbit.hpp"

#include <algorithm>
#include <cmath>

namespace gilnav {

void neville_interpolate(const double* x, const Eigen::Vector3d* y, int n, double at, Eigen::Vector3d* value,
                         Eigen::Vector3d* derivative) {
  // P[i] holds the polynomial through points i..i+m at `at`, D[i] its derivative.
  Eigen::Vector3d P[32], D[32];
  n = std::min(n, 32);
  for (int i = 0; i < n; ++i) {
    P[i] = y[i];
    D[i].setZero();
  }
  for (int m = 1; m < n; ++m) {
    for (int i = 0; i + m < n; ++i) {
      const double xi = x[i], xj = x[i + m];
      const double inv = 1.0 / (xi - xj);
      const double a = at - xj, b = xi - at;
      D[i] = (P[i] - P[i + 1] + a * D[i] + b * D[i + 1]) * inv;
      P[i] = (a * P[i] + b * P[i + 1]) * inv;
    }
  }
  if (value) *value = P[0];
  if (derivative) *derivative = D[0];
}

PreciseOrbit::PreciseOrbit(const Sp3Data& sp3, const PreciseOrbitOptions& opt) : opt_(opt) {
  if (sp3.header.interval_s > 0) interval_s_ = sp3.header.interval_s;
  opt_.num_points = std::clamp(opt_.num_points, 2, 32);
  opt_.min_points = std::clamp(opt_.min_points, 2, opt_.num_points);
  if (opt_.max_extrapolation_s < 0) opt_.max_extrapolation_s = interval_s_;
  for (const auto& [sat, samples] : sp3.samples) {
    if (samples.empty()) continue;
    Series& s = series_[sat];
    for (const Sp3Sample& x : samples) {
      s.t.push_back(x.t);
      s.p_ecef_m.push_back(x.p_ecef_m);
      s.clock_s.push_back(x.clock_s);
      s.clock_event.push_back(x.clock_event ? 1 : 0);
    }
  }
}

std::optional<OrbitState> PreciseOrbit::state(SatId sat, const GpsTime& t) const {
  const auto it = series_.find(sat);
  if (it == series_.end()) return std::nullopt;
  const Series& s = it->second;
  const int n = static_cast<int>(s.t.size());
  const double max_gap = opt_.max_gap_factor * interval_s_;
  // k: last sample at or before t (-1 when t precedes all samples).
  const int k = static_cast<int>(std::upper_bound(s.t.begin(), s.t.end(), t) - s.t.begin()) - 1;
  int anchor;  // a sample of the contiguous run the query belongs to
  if (k < 0) {
    anchor = 0;
    if (s.t[0] - t > opt_.max_extrapolation_s) return std::nullopt;
  } else if (k == n - 1) {
    anchor = n - 1;
    if (t - s.t[n - 1] > opt_.max_extrapolation_s) return std::nullopt;
  } else if (s.t[k + 1] - s.t[k] <= max_gap) {
    anchor = k;
  } else {  // inside a gap: only within the extrapolation margin of one of its sides
    const double after = t - s.t[k], before = s.t[k + 1] - t;
    if (after <= before && after <= opt_.max_extrapolation_s)
      anchor = k;
    else if (before < after && before <= opt_.max_extrapolation_s)
      anchor = k + 1;
    else
      return std::nullopt;
  }
  // Contiguous run [lo, hi] around the anchor, looked at no further than one window each side.
  int lo = anchor, hi = anchor;
  const int reach = opt_.num_points;
  while (lo > 0 && anchor - lo < reach && s.t[lo] - s.t[lo - 1] <= max_gap) --lo;
  while (hi < n - 1 && hi - anchor < reach && s.t[hi + 1] - s.t[hi] <= max_gap) ++hi;
  const int run = hi - lo + 1;
  if (run < opt_.min_points) return std::nullopt;
  const int m = std::min(opt_.num_points, run);
  // Window of m samples centred on t: for even m, m/2 samples on each side of the bracketing
  // interval; for odd m, (m-1)/2 on each side of the nearest sample. Shifted to stay in the run.
  const int kk = std::clamp(k, lo, hi);
  int first;
  if (m % 2 == 0) {
    first = kk - m / 2 + 1;
  } else {
    const bool next_nearer = kk < hi && kk == k && (s.t[kk + 1] - t) < (t - s.t[kk]);
    first = (next_nearer ? kk + 1 : kk) - (m - 1) / 2;
  }
  first = std::clamp(first, lo, hi - m + 1);
  double x[32];
  // Abscissae in units of the interval, relative to the query (exact: GpsTime difference).
  for (int i = 0; i < m; ++i) x[i] = (s.t[first + i] - t) / interval_s_;
  OrbitState out;
  Eigen::Vector3d dp_dx;
  neville_interpolate(x, &s.p_ecef_m[first], m, 0.0, &out.p_ecef_m, &dp_dx);
  out.v_ecef_mps = dp_dx / interval_s_;
  out.extrapolated = t < s.t[lo] || t > s.t[hi];
  return out;
}

std::optional<Eigen::Vector3d> PreciseOrbit::position_ecef_m(SatId sat, const GpsTime& t) const {
  const auto s = state(sat, t);
  if (!s) return std::nullopt;
  return s->p_ecef_m;
}

std::optional<double> PreciseOrbit::sp3_clock_s(SatId sat, const GpsTime& t) const {
  const auto it = series_.find(sat);
  if (it == series_.end()) return std::nullopt;
  const Series& s = it->second;
  const auto ub = std::upper_bound(s.t.begin(), s.t.end(), t);
  if (ub == s.t.begin()) return std::nullopt;
  const size_t k = static_cast<size_t>(ub - s.t.begin()) - 1;
  if (s.t[k] == t) return std::isnan(s.clock_s[k]) ? std::nullopt : std::optional<double>(s.clock_s[k]);
  if (k + 1 >= s.t.size()) return std::nullopt;
  const double dt = s.t[k + 1] - s.t[k];
  if (dt > opt_.max_clock_gap_factor * interval_s_ || std::isnan(s.clock_s[k]) || std::isnan(s.clock_s[k + 1]) ||
      s.clock_event[k + 1])
    return std::nullopt;
  const double a = (t - s.t[k]) / dt;
  return s.clock_s[k] + a * (s.clock_s[k + 1] - s.clock_s[k]);
}

std::vector<SatId> PreciseOrbit::satellites() const {
  std::vector<SatId> v;
  for (const auto& kv : series_) v.push_back(kv.first);
  std::sort(v.begin(), v.end());
  return v;
}

std::vector<SatId> PreciseOrbit::missing(const std::vector<SatId>& wanted) const {
  std::vector<SatId> v;
  for (const SatId& s : wanted)
    if (!has(s)) v.push_back(s);
  return v;
}

std::optional<std::pair<GpsTime, GpsTime>> PreciseOrbit::span() const {
  std::optional<std::pair<GpsTime, GpsTime>> out;
  for (const auto& kv : series_) {
    const Series& s = kv.second;
    if (!out) {
      out = std::make_pair(s.t.front(), s.t.back());
    } else {
      out->first = std::min(out->first, s.t.front());
      out->second = std::max(out->second, s.t.back());
    }
  }
  return out;
}

}  // namespace gilnav
