// GNSS outage figures: the horizontal error of the estimate at fixed times into each outage window
// (10, 20, 30 s by default), with the estimate's reported horizontal 1-sigma sqrt(sd_e^2 + sd_n^2),
// and their mean / max over the windows. "Covered" counts (window, mark) pairs whose horizontal error is
// within k times that sigma (k = 2, 3). For a circular Gaussian error (sd_e = sd_n = s) the horizontal
// sigma is s*sqrt(2), and P(|e_h| <= 2 sigma_h) = 1 - exp(-4) = 98.2 %, P(<= 3 sigma_h) = 1 - exp(-9):
// a lenient test; an estimate outside it is clearly overconfident.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "gilnav/core/time.hpp"
#include "gilnav/io/trajectory.hpp"

namespace gilnav {

struct EpochError;

struct OutageWindow {
  GpsTime start, end;  // inclusive, like run.outages
};

struct OutageMark {
  double mark_s = 0.0;     // seconds into the outage
  GpsTime target;          // start + mark_s
  bool found = false;      // an associated estimate epoch within the tolerance of target
  GpsTime t;               // that epoch
  Eigen::Vector3d err_enu = Eigen::Vector3d::Zero();
  double err_h = 0.0;             // horizontal error [m]
  std::optional<double> sd_h;     // sqrt(sd_e^2 + sd_n^2) [m], where the estimate has sigmas
  SolutionStatus status = SolutionStatus::Unknown;
};

struct OutageResult {
  OutageWindow window;
  std::vector<OutageMark> marks;
};

struct OutageMarkSummary {
  double mark_s = 0.0;
  int windows = 0;           // windows with an epoch at this mark
  int missing = 0;           // windows without one
  int with_sigma = 0;        // of the found, those with a sigma
  double mean_err_h = 0.0, max_err_h = 0.0;
  double mean_sd_h = 0.0;    // over with_sigma
  double within_2sigma = 0.0, within_3sigma = 0.0;  // shares of with_sigma
};

struct OutageSummary {
  std::vector<OutageMarkSummary> per_mark;
  int pairs = 0;       // windows x marks
  int found = 0;       // pairs with an epoch
  int with_sigma = 0;  // of these, with a sigma
  double within_2sigma = 0.0, within_3sigma = 0.0;  // shares of with_sigma
};

// errors: the associated epochs in time order (EvalResult::errors). Each mark takes the nearest of them
// within tolerance_s of start + mark. Throws Error when a mark is negative or beyond a window's length.
std::vector<OutageResult> evaluate_outages(const std::vector<EpochError>& errors, const std::vector<OutageWindow>& windows,
                                           const std::vector<double>& marks_s, double tolerance_s);
OutageSummary summarize_outages(const std::vector<OutageResult>& outages, const std::vector<double>& marks_s);

}  // namespace gilnav
