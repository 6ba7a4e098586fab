// Latencies [ms] in fixed log-spaced bins (20 per decade, 1 us .. 100 s): percentiles without storing
// samples or allocating, resolution about 12 % of the value. Exact maximum kept beside.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace gilnav {

class LatencyHistogram {
 public:
  static constexpr int kPerDecade = 20;
  static constexpr double kMinMs = 1e-3;
  static constexpr int kBins = 8 * kPerDecade + 2;  // [0, 1 us), 8 decades, [100 s, inf)

  void add(double ms) {
    ++bins_[bin_of(ms)];
    ++count_;
    max_ms_ = std::max(max_ms_, ms);
  }
  void add(const LatencyHistogram& o) {
    for (int i = 0; i < kBins; ++i) bins_[i] += o.bins_[i];
    count_ += o.count_;
    max_ms_ = std::max(max_ms_, o.max_ms_);
  }
  void clear() { *this = LatencyHistogram(); }
  int64_t count() const { return count_; }
  double max_ms() const { return max_ms_; }
  // Upper edge of the bin holding the q-quantile (capped by the maximum); 0 when empty.
  double quantile_ms(double q) const {
    if (count_ == 0) return 0.0;
    const double target = q * static_cast<double>(count_);
    int64_t acc = 0;
    for (int i = 0; i < kBins; ++i) {
      acc += bins_[i];
      if (static_cast<double>(acc) >= target) return std::min(upper_edge(i), max_ms_);
    }
    return max_ms_;
  }

 private:
  static int bin_of(double ms) {
    if (!(ms >= kMinMs)) return 0;
    const int i = 1 + static_cast<int>(std::floor(std::log10(ms / kMinMs) * kPerDecade));
    return std::min(i, kBins - 1);
  }
  static double upper_edge(int i) { return i == 0 ? kMinMs : kMinMs * std::pow(10.0, static_cast<double>(i) / kPerDecade); }
  std::array<int64_t, kBins> bins_{};
  int64_t count_ = 0;
  double max_ms_ = 0.0;
};

}  // namespace gilnav
