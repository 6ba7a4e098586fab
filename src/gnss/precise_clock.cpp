#include "gilnav/gnss/precise_clock.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "gilnav/gnss/precise_orbit.hpp"

namespace gilnav {
namespace {

// Most common spacing [s] of sorted epochs (rounded to 1 ms); 30 s when fewer than two.
double typical_interval_s(const std::vector<GpsTime>& t) {
  std::map<long long, int> count;
  for (size_t i = 1; i < t.size(); ++i) ++count[std::llround((t[i] - t[i - 1]) * 1000.0)];
  long long best = 30000;
  int best_n = 0;
  for (const auto& [ms, n] : count)
    if (n > best_n) {
      best = ms;
      best_n = n;
    }
  return best / 1000.0;
}

}  // namespace

PreciseClock::PreciseClock(const RinexClockData& clk, const PreciseOrbit* sp3_fallback, const PreciseClockOptions& opt)
    : sp3_(sp3_fallback), opt_(opt) {
  for (const auto& [sat, samples] : clk.satellites) {
    if (samples.empty()) continue;
    Series& s = series_[sat];
    s.t.reserve(samples.size());
    s.bias_s.reserve(samples.size());
    for (const ClockSample& c : samples) {
      s.t.push_back(c.t);
      s.bias_s.push_back(c.bias_s);
    }
    s.interval_s = typical_interval_s(s.t);
  }
}

PreciseClock::PreciseClock(const PreciseOrbit* sp3, const PreciseClockOptions& opt) : sp3_(sp3), opt_(opt) {}

bool PreciseClock::locate(const Series& s, const GpsTime& t, size_t* i, size_t* j) const {
  const size_t n = s.t.size();
  const size_t ub = static_cast<size_t>(std::upper_bound(s.t.begin(), s.t.end(), t) - s.t.begin());
  const double max_gap = opt_.max_gap_factor * s.interval_s;
  if (ub == 0) {  // before the first sample
    if (n < 2 || s.t[0] - t > opt_.max_extrapolation_s || s.t[1] - s.t[0] > max_gap) return false;
    *i = 0;
    *j = 1;
    return true;
  }
  const size_t k = ub - 1;
  if (s.t[k] == t) {
    *i = *j = k;
    return true;
  }
  if (k + 1 == n) {  // after the last sample
    if (n < 2 || t - s.t[k] > opt_.max_extrapolation_s || s.t[k] - s.t[k - 1] > max_gap) return false;
    *i = k - 1;
    *j = k;
    return true;
  }
  if (s.t[k + 1] - s.t[k] > max_gap) return false;
  *i = k;
  *j = k + 1;
  return true;
}

std::optional<double> PreciseClock::dt_s(SatId sat, const GpsTime& t) const {
  const auto it = series_.find(sat);
  if (it == series_.end()) return sp3_ ? sp3_->sp3_clock_s(sat, t) : std::nullopt;
  const Series& s = it->second;
  size_t i, j;
  if (!locate(s, t, &i, &j)) return std::nullopt;
  if (i == j) return s.bias_s[i];
  const double a = (t - s.t[i]) / (s.t[j] - s.t[i]);
  return s.bias_s[i] + a * (s.bias_s[j] - s.bias_s[i]);
}

std::optional<double> PreciseClock::rate(SatId sat, const GpsTime& t) const {
  const auto it = series_.find(sat);
  if (it == series_.end()) {
    if (!sp3_) return std::nullopt;
    const auto a = sp3_->sp3_clock_s(sat, t - 0.5), b = sp3_->sp3_clock_s(sat, t + 0.5);
    if (!a || !b) return std::nullopt;
    return *b - *a;
  }
  const Series& s = it->second;
  size_t i, j;
  if (!locate(s, t, &i, &j)) return std::nullopt;
  if (i == j) {  // at a sample: the following interval if usable, else the preceding one
    if (j + 1 < s.t.size() && s.t[j + 1] - s.t[j] <= opt_.max_gap_factor * s.interval_s)
      ++j;
    else if (i > 0 && s.t[i] - s.t[i - 1] <= opt_.max_gap_factor * s.interval_s)
      --i;
    else
      return std::nullopt;
  }
  return (s.bias_s[j] - s.bias_s[i]) / (s.t[j] - s.t[i]);
}

bool PreciseClock::has(SatId sat) const { return series_.count(sat) != 0 || (sp3_ && sp3_->has(sat)); }

std::vector<SatId> PreciseClock::missing(const std::vector<SatId>& wanted) const {
  std::vector<SatId> v;
  for (const SatId& s : wanted)
    if (!has(s)) v.push_back(s);
  return v;
}

std::vector<SatId> PreciseClock::satellites() const {
  std::vector<SatId> v;
  for (const auto& kv : series_) v.push_back(kv.first);
  if (sp3_)
    for (const SatId& s : sp3_->satellites())
      if (!series_.count(s)) v.push_back(s);
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace gilnav
