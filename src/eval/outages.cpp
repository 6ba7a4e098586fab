#include "gilnav/eval/outages.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "gilnav/core/error.hpp"
#include "gilnav/core/strings.hpp"
#include "gilnav/eval/evaluation.hpp"
#include "gilnav/eval/nearest_epoch.hpp"

namespace gilnav {
std::vector<OutageResult> evaluate_outages(const std::vector<EpochError>& errors, const std::vector<OutageWindow>& windows,
                                           const std::vector<double>& marks_s, double tolerance_s) {
  std::vector<OutageResult> out;
  for (const OutageWindow& w : windows) {
    const double length = w.end - w.start;
    if (!(length > 0.0))
      throw Error(strprintf("outage window %.3f:%.3f (GPST tow) does not end after it starts", w.start.tow(), w.end.tow()));
    OutageResult r;
    r.window = w;
    for (double m : marks_s) {
      if (!std::isfinite(m) || m < 0.0 || m > length + 1e-9)
        throw Error(strprintf("outage mark %g s is outside the %g s outage %.3f:%.3f (GPST tow); give --outage-marks within "
                              "every window",
                              m, length, w.start.tow(), w.end.tow()));
      OutageMark k;
      k.mark_s = m;
      k.target = w.start + m;
      if (const EpochError* e = nearest_epoch(errors, k.target, tolerance_s, [](const EpochError&) { return true; })) {
        k.found = true;
        k.t = e->t;
        k.err_enu = e->enu;
        k.err_h = e->enu.head<2>().norm();
        k.status = e->status;
        if (e->sd_enu && std::isfinite(e->sd_enu->head<2>().norm()) && e->sd_enu->head<2>().norm() > 0.0)
          k.sd_h = e->sd_enu->head<2>().norm();
      }
      r.marks.push_back(k);
    }
    out.push_back(r);
  }
  return out;
}

OutageSummary summarize_outages(const std::vector<OutageResult>& outages, const std::vector<double>& marks_s) {
  OutageSummary s;
  int in2 = 0, in3 = 0;
  for (size_t j = 0; j < marks_s.size(); ++j) {
    OutageMarkSummary m;
    m.mark_s = marks_s[j];
    double sum = 0.0, sum_sd = 0.0;
    int m2 = 0, m3 = 0;
    for (const OutageResult& o : outages) {
      const OutageMark& k = o.marks[j];
      ++s.pairs;
      if (!k.found) {
        ++m.missing;
        continue;
      }
      ++m.windows;
      sum += k.err_h;
      m.max_err_h = std::max(m.max_err_h, k.err_h);
      if (!k.sd_h) continue;
      ++m.with_sigma;
      sum_sd += *k.sd_h;
      if (k.err_h <= 2.0 * *k.sd_h) ++m2;
      if (k.err_h <= 3.0 * *k.sd_h) ++m3;
    }
    if (m.windows > 0) m.mean_err_h = sum / m.windows;
    if (m.with_sigma > 0) {
      m.mean_sd_h = sum_sd / m.with_sigma;
      m.within_2sigma = static_cast<double>(m2) / m.with_sigma;
      m.within_3sigma = static_cast<double>(m3) / m.with_sigma;
    }
    s.found += m.windows;
    s.with_sigma += m.with_sigma;
    in2 += m2;
    in3 += m3;
    s.per_mark.push_back(m);
  }
  if (s.with_sigma > 0) {
    s.within_2sigma = static_cast<double>(in2) / s.with_sigma;
    s.within_3sigma = static_cast<double>(in3) / s.with_sigma;
  }
  return s;
}

}  // namespace gilnav
