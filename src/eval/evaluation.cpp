#include "gilnav/eval/evaluation.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/core/rotation.hpp"
#include "gilnav/eval/nearest_epoch.hpp"

namespace gilnav {

void EvalOptions::load(Config& cfg) {
  cfg.get_positive("eval.time_tolerance_s", time_tolerance_s);
  cfg.get("eval.skip_s", skip_s, 0.0);
  cfg.get("eval.convergence_thresholds_m", convergence_thresholds_m);
  for (double t : convergence_thresholds_m)
    if (!(t > 0.0)) throw ConfigError(cfg.origin(), "eval.convergence_thresholds_m", "thresholds must be > 0");
}

std::string convergence_key(double threshold_m) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", threshold_m);
  std::string s = buf;
  std::replace(s.begin(), s.end(), '.', 'p');
  return "conv_h_" + s + "_s";
}

namespace {

ScalarStats scalar_stats(std::vector<double> v) {
  ScalarStats s;
  if (v.empty()) return s;
  double sum = 0.0, sq = 0.0;
  for (double x : v) {
    sum += x;
    sq += x * x;
    s.max = std::max(s.max, x);
  }
  const double n = static_cast<double>(v.size());
  s.mean = sum / n;
  s.rms = std::sqrt(sq / n);
  s.std = std::sqrt(std::max(0.0, sq / n - s.mean * s.mean));
  // 95th percentile, nearest rank.
  const size_t k = static_cast<size_t>(std::ceil(0.95 * n)) - 1;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  s.p95 = v[k];
  return s;
}

// Nearest estimate epoch to t with a solution, within tol; nullptr otherwise.
const TrajectoryEpoch* associate(const std::vector<TrajectoryEpoch>& est, const GpsTime& t, double tol) {
  return nearest_epoch(est, t, tol, [](const TrajectoryEpoch& e) { return e.status != SolutionStatus::None; });
}

struct Pair {
  const TrajectoryEpoch* est;
  const TrajectoryEpoch* truth;  // nullptr for a static truth
};

}  // namespace

EvalResult evaluate(const Truth& truth, const Trajectory& est, const EvalOptions& opt) {
  if (!truth.trajectory && !truth.static_p_ecef) throw Error("evaluate: no truth given");
  if (est.epochs.empty()) throw Error(est.source + ": no estimate epochs");
  EvalResult r;
  // The reference epochs: truth epochs, or the estimate's own epochs for a static truth.
  const std::vector<TrajectoryEpoch>& ref = truth.trajectory ? truth.trajectory->epochs : est.epochs;
  if (ref.empty()) throw Error(truth.name + ": no truth epochs");
  r.window_start = opt.from ? *opt.from : ref.front().t;
  r.window_end = opt.to ? *opt.to : ref.back().t;
  if (r.window_end < r.window_start) throw Error("evaluation window ends before it starts");
  const std::optional<GpsTime> score_start = r.window_start.checked_plus(opt.skip_s);
  if (!score_start) throw Error("eval.skip_s (--skip) = " + std::to_string(opt.skip_s) + " s is out of the time range");
  r.score_start = *score_start;

  // The estimate's nominal interval, and whether the truth is much denser than it.
  std::vector<double> dts;
  for (size_t i = 1; i < est.epochs.size(); ++i) dts.push_back(est.epochs[i].t - est.epochs[i - 1].t);
  if (!dts.empty()) {
    std::nth_element(dts.begin(), dts.begin() + static_cast<std::ptrdiff_t>(dts.size() / 2), dts.end());
    r.estimate_interval_s = dts[dts.size() / 2];
  }
  double truth_dt = 0.0;
  if (truth.trajectory && ref.size() > 1) truth_dt = (ref.back().t - ref.front().t) / static_cast<double>(ref.size() - 1);
  const bool decimate = truth.trajectory && r.estimate_interval_s > 0.0 && truth_dt > 0.0 && truth_dt < 0.5 * r.estimate_interval_s;
  // The truth epoch nearest to each point of the estimate's grid: phase in [-truth_dt / 2, truth_dt / 2).
  const auto on_estimate_grid = [&](const GpsTime& t) {
    double ph = std::fmod(t - est.epochs.front().t, r.estimate_interval_s);
    if (ph < 0.0) ph += r.estimate_interval_s;
    if (ph >= 0.5 * r.estimate_interval_s) ph -= r.estimate_interval_s;
    return ph >= -0.5 * truth_dt && ph < 0.5 * truth_dt;
  };

  int est_in_window = 0;
  for (const auto& e : est.epochs) {
    if (e.t < r.window_start || e.t > r.window_end) continue;
    ++est_in_window;
    if (e.status == SolutionStatus::None) ++r.no_solution_epochs;
  }

  std::vector<Pair> pairs;
  std::vector<bool> scored;
  for (const auto& t : ref) {
    if (t.t < r.window_start || t.t > r.window_end) continue;
    const bool in_score = t.t >= r.score_start;
    if (truth.trajectory) {
      if (in_score) ++r.truth_epochs;
      if (in_score && (!decimate || on_estimate_grid(t.t))) ++r.expected_epochs;
      if (const TrajectoryEpoch* e = associate(est.epochs, t.t, opt.time_tolerance_s)) {
        // A truth denser than the tolerance matches one estimate epoch several times: keep the nearest.
        if (!pairs.empty() && pairs.back().est == e) {
          if (std::abs(t.t - e->t) < std::abs(pairs.back().truth->t - e->t)) {
            pairs.back().truth = &t;
            scored.back() = in_score;
          }
          continue;
        }
        pairs.push_back({e, &t});
        scored.push_back(in_score);
      }
    } else {
      if (in_score) ++r.truth_epochs;
      if (in_score) ++r.expected_epochs;
      if (t.status != SolutionStatus::None) {
        pairs.push_back({&t, nullptr});
        scored.push_back(in_score);
      }
    }
  }
  if (pairs.empty()) {
    std::string why;
    if (est_in_window == 0)
      why = "; the estimate has no epoch in the window (it spans " + to_string(est.epochs.front().t) + " .. " +
            to_string(est.epochs.back().t) + " GPST)";
    else if (r.no_solution_epochs > 0)
      why = "; " + std::to_string(r.no_solution_epochs) + " of its " + std::to_string(est_in_window) +
            " epochs in the window have status 0 (no solution) and are not used";
    const std::string what = truth.trajectory ? "matches a truth epoch of " + truth.name + " within " +
                                                    std::to_string(opt.time_tolerance_s) + " s"
                                              : "has a solution";
    throw Error("no estimate epoch of " + est.source + " " + what + " inside the window " + to_string(r.window_start) +
                " .. " + to_string(r.window_end) + " GPST" + why);
  }

  std::vector<double> h, d3, u;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sq = Eigen::Vector3d::Zero();
  Eigen::Vector3d vsq = Eigen::Vector3d::Zero(), asq = Eigen::Vector3d::Zero(), asum = Eigen::Vector3d::Zero();
  double v3sq = 0.0, angle_sq = 0.0;
  NeesAccumulator nees_pos(3), nees_pos_h(2), nees_vel(3);
  const TrajectoryEpoch* prev_truth = nullptr;  // the last scored one (path length)
  for (size_t i = 0; i < pairs.size(); ++i) {
    const Eigen::Vector3d p_ref = pairs[i].truth ? pairs[i].truth->p_ecef : *truth.static_p_ecef;
    const Geodetic g = geodetic_from_ecef(p_ref);
    const Eigen::Matrix3d R = R_enu_ecef(g.lat, g.lon);
    const Eigen::Vector3d err = R * (pairs[i].est->p_ecef - p_ref);
    if (!err.allFinite())
      throw Error(est.source + ": the position error at " + to_string(pairs[i].est->t) + " GPST is not finite (positions out of range?)");
    r.errors.push_back({pairs[i].est->t, err, pairs[i].est->status, pairs[i].est->sd_enu});
    if (!scored[i]) continue;
    ++r.epochs;
    nees_pos.add(err, pairs[i].est->sd_enu);
    nees_pos_h.add(err, pairs[i].est->sd_enu);
    sum += err;
    sq += err.cwiseAbs2();
    r.max_enu = r.max_enu.cwiseMax(err.cwiseAbs());
    h.push_back(err.head<2>().norm());
    d3.push_back(err.norm());
    if (pairs[i].truth) {
      if (prev_truth) r.path_length_m += (pairs[i].truth->p_ecef - prev_truth->p_ecef).norm();
      prev_truth = pairs[i].truth;
      r.end_error_h_m = h.back();
    }
    u.push_back(std::abs(err.z()));
    const TrajectoryEpoch* te = pairs[i].truth;
    if (te && te->v_ecef && pairs[i].est->v_ecef) {
      const Eigen::Vector3d dv = R * (*pairs[i].est->v_ecef - *te->v_ecef);
      ++r.vel_epochs;
      nees_vel.add(dv, pairs[i].est->sd_v_enu);
      vsq += dv.cwiseAbs2();
      v3sq += dv.squaredNorm();
      r.vel_max_3d = std::max(r.vel_max_3d, dv.norm());
    }
    if (te && te->attitude && pairs[i].est->attitude) {
      const Euler& a = *pairs[i].est->attitude;
      const Euler& b = *te->attitude;
      const Eigen::Vector3d da(wrap_pi(a.roll - b.roll) * kRadToDeg, wrap_pi(a.pitch - b.pitch) * kRadToDeg,
                               wrap_pi(a.heading - b.heading) * kRadToDeg);
      ++r.att_epochs;
      asum += da;
      asq += da.cwiseAbs2();
      r.att_max_deg = r.att_max_deg.cwiseMax(da.cwiseAbs());
      const double angle_deg = so3_log(R_n_b_from_euler(b).transpose() * R_n_b_from_euler(a)).norm() * kRadToDeg;
      angle_sq += angle_deg * angle_deg;
      r.att_max_angle_deg = std::max(r.att_max_angle_deg, angle_deg);
    }
  }
  if (r.epochs == 0) throw Error("no estimate epoch inside the scored window (after --skip)");
  r.nees_pos = nees_pos.result();
  r.nees_pos_h = nees_pos_h.result();
  r.nees_vel = nees_vel.result();
  const double n = r.epochs;
  r.availability = r.expected_epochs > 0 ? std::min(1.0, n / r.expected_epochs) : 0.0;
  r.mean_enu = sum / n;
  r.rmse_enu = (sq / n).cwiseSqrt();
  r.std_enu = (sq / n - r.mean_enu.cwiseAbs2()).cwiseMax(0.0).cwiseSqrt();
  r.h = scalar_stats(h);
  r.d3 = scalar_stats(d3);
  r.u = scalar_stats(u);
  if (r.vel_epochs > 0) {
    r.vel_rmse_enu = (vsq / r.vel_epochs).cwiseSqrt();
    r.vel_rms_3d = std::sqrt(v3sq / r.vel_epochs);
  }
  if (r.att_epochs > 0) {
    r.att_mean_deg = asum / r.att_epochs;
    r.att_rmse_deg = (asq / r.att_epochs).cwiseSqrt();
    r.att_rms_angle_deg = std::sqrt(angle_sq / r.att_epochs);
  }
  // Convergence: the first epoch after which the horizontal error stays below the threshold until the
  // window end, measured from the window start, over every associated epoch of the window.
  for (double thr : opt.convergence_thresholds_m) {
    Convergence c;
    c.threshold_m = thr;
    long last_bad = -1;
    for (size_t i = 0; i < r.errors.size(); ++i)
      if (r.errors[i].enu.head<2>().norm() >= thr) last_bad = static_cast<long>(i);
    if (last_bad + 1 < static_cast<long>(r.errors.size())) c.time_s = r.errors[static_cast<size_t>(last_bad + 1)].t - r.window_start;
    r.convergence.push_back(c);
  }
  if (!opt.outages.empty()) {
    r.outages = evaluate_outages(r.errors, opt.outages, opt.outage_marks_s, opt.time_tolerance_s);
    r.outage_summary = summarize_outages(r.outages, opt.outage_marks_s);
  }
  return r;
}

}  // namespace gilnav
