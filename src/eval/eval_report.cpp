// Text table, JSON and per-epoch CSV of an evaluation.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "gilnav/core/strings.hpp"
#include "gilnav/eval/evaluation.hpp"
#include "gilnav/io/output_file.hpp"

namespace gilnav {
namespace {

std::string minutes(const std::optional<double>& s) {
  if (!s) return "never";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f min", *s / 60.0);
  return buf;
}

nlohmann::json vec(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

nlohmann::json or_null(bool have, double v) { return have ? nlohmann::json(v) : nlohmann::json(); }

std::string nees_row(const char* name, const NeesStats& s) {
  if (s.epochs == 0) return strprintf("%-12s %7d  (no epoch with sigmas)\n", name, 0);
  return strprintf("%-12s %7d %9.2f %4d %7.1f %%  [%.3f, %.3f] %7.1f %%  <= %-7.3f x%.2f\n", name, s.epochs, s.mean, s.bounds.dof,
                   100.0 * s.inside_95, s.bounds.lower, s.bounds.upper, 100.0 * s.below_95, s.bounds.one_sided, s.sigma_scale());
}

std::string consistency_table(const EvalResult& r) {
  std::string o = "\nconsistency: NEES from the estimate's 1-sigma columns, covariance taken as diagonal in ENU (the file has no\n"
                  "cross terms), the truth as exact; consistent: mean = dof, 95 % inside and 95 % below\n";
  o += strprintf("%-12s %7s %9s %4s %9s  %-16s %9s  %-10s %s\n", "NEES", "epochs", "mean", "dof", "inside", "95 % interval", "below",
                 "one-sided", "sigma x");
  o += nees_row("position 3D", r.nees_pos);
  o += nees_row("position H", r.nees_pos_h);
  if (r.vel_epochs > 0) o += nees_row("velocity", r.nees_vel);
  if (r.nees_pos.no_sigma_epochs > 0)
    o += strprintf("             %d scored epochs without usable position sigmas (absent, zero or not finite) left out\n",
                   r.nees_pos.no_sigma_epochs);
  if (r.vel_epochs > 0 && r.nees_vel.no_sigma_epochs > 0)
    o += strprintf("             %d velocity epochs without usable velocity sigmas left out\n", r.nees_vel.no_sigma_epochs);
  return o;
}

std::string share(int n, double s) { return n > 0 ? strprintf("%.0f %%", 100.0 * s) : std::string("-"); }

std::string outage_table(const EvalResult& r) {
  const OutageSummary& s = r.outage_summary;
  std::string o = "\noutages: horizontal error at TOW0 + mark [m], (sigma_h = sqrt(sd_e^2 + sd_n^2) of the estimate), status\n";
  o += strprintf("%-22s", "window (GPST tow)");
  for (const auto& m : s.per_mark) o += strprintf(" %24s", strprintf("%g s", m.mark_s).c_str());
  o += "\n";
  for (const OutageResult& w : r.outages) {
    o += strprintf("%-22s", strprintf("%.1f:%.1f", w.window.start.tow(), w.window.end.tow()).c_str());
    for (const OutageMark& k : w.marks) {
      std::string cell = "no epoch";
      if (k.found) {
        cell = strprintf("%.2f", k.err_h) + (k.sd_h ? strprintf(" (%.2f)", *k.sd_h) : std::string(" (-)"));
        cell += k.status == SolutionStatus::Unknown ? std::string(" s?") : strprintf(" s%d", static_cast<int>(k.status));
      }
      o += strprintf(" %24s", cell.c_str());
    }
    o += "\n";
  }
  o += strprintf("%-10s %8s %9s %9s %13s %9s %9s\n", "mark [s]", "windows", "mean [m]", "max [m]", "mean sigma_h", "<= 2 sig", "<= 3 sig");
  for (const auto& m : s.per_mark) {
    o += strprintf("%-10g %8d %9.2f %9.2f %13s %9s %9s\n", m.mark_s, m.windows, m.mean_err_h, m.max_err_h,
                   m.with_sigma > 0 ? strprintf("%.2f", m.mean_sd_h).c_str() : "-", share(m.with_sigma, m.within_2sigma).c_str(),
                   share(m.with_sigma, m.within_3sigma).c_str());
    if (m.missing > 0) o += strprintf("           %d window(s) without an associated estimate epoch at this mark (within --tolerance)\n", m.missing);
  }
  o += strprintf("(window, mark) pairs: %d, with an epoch %d, with a sigma %d; error within 2 sigma_h %s, within 3 sigma_h %s\n", s.pairs,
                 s.found, s.with_sigma, share(s.with_sigma, s.within_2sigma).c_str(), share(s.with_sigma, s.within_3sigma).c_str());
  return o;
}

nlohmann::json nees_bounds_json(const NeesBounds& b) { return {{"lower", b.lower}, {"upper", b.upper}, {"one_sided", b.one_sided}}; }

void put_nees(nlohmann::json& j, const std::string& prefix, const NeesStats& s) {
  j[prefix + "_mean"] = or_null(s.epochs > 0, s.mean);
  j[prefix + "_inside_95"] = or_null(s.epochs > 0, s.inside_95);
  j[prefix + "_below_95"] = or_null(s.epochs > 0, s.below_95);
}

nlohmann::json outages_json(const EvalResult& r) {
  nlohmann::json list = nlohmann::json::array();
  for (const OutageResult& w : r.outages) {
    nlohmann::json marks = nlohmann::json::array();
    for (const OutageMark& k : w.marks) {
      nlohmann::json m = {{"mark_s", k.mark_s}, {"target_tow", k.target.tow()}, {"found", k.found}};
      if (k.found) {
        m["tow"] = k.t.tow();
        m["status"] = k.status == SolutionStatus::Unknown ? nlohmann::json() : nlohmann::json(static_cast<int>(k.status));
        m["err_e"] = k.err_enu.x();
        m["err_n"] = k.err_enu.y();
        m["err_h"] = k.err_h;
        m["sd_h"] = or_null(k.sd_h.has_value(), k.sd_h.value_or(0.0));
        m["err_over_sd_h"] = or_null(k.sd_h.has_value(), k.sd_h ? k.err_h / *k.sd_h : 0.0);
      }
      marks.push_back(m);
    }
    list.push_back({{"start_week", w.window.start.week()}, {"start_tow", w.window.start.tow()}, {"end_tow", w.window.end.tow()},
                    {"marks", marks}});
  }
  return list;
}

nlohmann::json outage_summary_json(const OutageSummary& s) {
  nlohmann::json per = nlohmann::json::array(), marks = nlohmann::json::array();
  for (const auto& m : s.per_mark) {
    marks.push_back(m.mark_s);
    per.push_back({{"mark_s", m.mark_s},
                   {"windows", m.windows},
                   {"missing", m.missing},
                   {"with_sigma", m.with_sigma},
                   {"mean_err_h", or_null(m.windows > 0, m.mean_err_h)},
                   {"max_err_h", or_null(m.windows > 0, m.max_err_h)},
                   {"mean_sd_h", or_null(m.with_sigma > 0, m.mean_sd_h)},
                   {"within_2sigma", or_null(m.with_sigma > 0, m.within_2sigma)},
                   {"within_3sigma", or_null(m.with_sigma > 0, m.within_3sigma)}});
  }
  return {{"marks_s", marks},
          {"pairs", s.pairs},
          {"found", s.found},
          {"with_sigma", s.with_sigma},
          {"within_2sigma", or_null(s.with_sigma > 0, s.within_2sigma)},
          {"within_3sigma", or_null(s.with_sigma > 0, s.within_3sigma)},
          {"per_mark", per}};
}

}  // namespace

std::string format_eval_table(const EvalResult& r, const std::string& truth_name, const std::string& est_name) {
  std::string o;
  o += "estimate: " + est_name + "\n";
  o += "truth:    " + truth_name + "\n";
  o += "window:   " + to_string(r.window_start) + " .. " + to_string(r.window_end) + " GPST, scored from " +
       to_string(r.score_start) + "\n";
  if (r.expected_epochs != r.truth_epochs)
    o += strprintf("epochs:   %d scored of %d expected at the estimate's %.3g s interval (%d truth epochs), availability %.1f %%\n",
                   r.epochs, r.expected_epochs, r.estimate_interval_s, r.truth_epochs, 100.0 * r.availability);
  else
    o += strprintf("epochs:   %d scored of %d truth epochs, availability %.1f %%\n", r.epochs, r.truth_epochs, 100.0 * r.availability);
  if (r.no_solution_epochs > 0)
    o += strprintf("          %d estimate epochs in the window have status 0 (no solution) and are not used\n", r.no_solution_epochs);
  o += "\n";
  o += strprintf("%-12s %9s %9s %9s\n", "[m]", "E", "N", "U");
  o += strprintf("%-12s %9.3f %9.3f %9.3f\n", "RMSE", r.rmse_enu.x(), r.rmse_enu.y(), r.rmse_enu.z());
  o += strprintf("%-12s %+9.3f %+9.3f %+9.3f\n", "mean", r.mean_enu.x(), r.mean_enu.y(), r.mean_enu.z());
  o += strprintf("%-12s %9.3f %9.3f %9.3f\n", "std", r.std_enu.x(), r.std_enu.y(), r.std_enu.z());
  o += strprintf("%-12s %9.3f %9.3f %9.3f\n", "max |err|", r.max_enu.x(), r.max_enu.y(), r.max_enu.z());
  o += "\n";
  o += strprintf("%-12s %9s %9s %9s %9s %9s\n", "[m]", "mean", "RMS", "std", "max", "p95");
  o += strprintf("%-12s %9.3f %9.3f %9.3f %9.3f %9.3f\n", "2D", r.h.mean, r.h.rms, r.h.std, r.h.max, r.h.p95);
  o += strprintf("%-12s %9.3f %9.3f %9.3f %9.3f %9.3f\n", "3D", r.d3.mean, r.d3.rms, r.d3.std, r.d3.max, r.d3.p95);
  o += strprintf("%-12s %9.3f %9.3f %9.3f %9.3f %9.3f\n", "|U|", r.u.mean, r.u.rms, r.u.std, r.u.max, r.u.p95);
  o += "\n";
  for (const auto& c : r.convergence) o += strprintf("convergence: H < %.2f m from %s\n", c.threshold_m, minutes(c.time_s).c_str());
  if (r.path_length_m > 0.0)
    o += strprintf("drift: %.1f m travelled, 2D error at the end %.3f m = %.3f %% of it, max %.3f %%\n", r.path_length_m, r.end_error_h_m,
                   r.drift_end_percent(), r.drift_max_percent());
  if (r.vel_epochs > 0)
    o += strprintf("velocity (%d epochs) RMSE E/N/U %.3f / %.3f / %.3f m/s, 3D RMS %.3f, max %.3f m/s\n", r.vel_epochs,
              r.vel_rmse_enu.x(), r.vel_rmse_enu.y(), r.vel_rmse_enu.z(), r.vel_rms_3d, r.vel_max_3d);
  if (r.att_epochs > 0)
    o += strprintf("attitude (%d epochs) RMSE roll/pitch/heading %.3f / %.3f / %.3f deg, max %.3f / %.3f / %.3f deg; "
                   "error angle RMS %.3f, max %.3f deg\n",
                   r.att_epochs, r.att_rmse_deg.x(), r.att_rmse_deg.y(), r.att_rmse_deg.z(), r.att_max_deg.x(), r.att_max_deg.y(),
                   r.att_max_deg.z(), r.att_rms_angle_deg, r.att_max_angle_deg);
  o += consistency_table(r);
  if (!r.outages.empty()) o += outage_table(r);
  return o;
}

std::string format_eval_json(const EvalResult& r) {
  nlohmann::json j;
  j["epochs"] = r.epochs;
  j["truth_epochs"] = r.truth_epochs;
  j["availability"] = r.availability;
  j["expected_epochs"] = r.expected_epochs;
  j["no_solution_epochs"] = r.no_solution_epochs;
  j["rmse_enu"] = vec(r.rmse_enu);
  j["mean_enu"] = vec(r.mean_enu);
  j["std_enu"] = vec(r.std_enu);
  j["max_enu"] = vec(r.max_enu);
  j["mean_2d"] = r.h.mean;
  j["rms_2d"] = r.h.rms;
  j["max_2d"] = r.h.max;
  j["std_2d"] = r.h.std;
  j["p95_2d"] = r.h.p95;
  j["mean_3d"] = r.d3.mean;
  j["rms_3d"] = r.d3.rms;
  j["max_3d"] = r.d3.max;
  j["std_3d"] = r.d3.std;
  j["p95_u"] = r.u.p95;
  if (r.path_length_m > 0.0) {
    j["path_length_m"] = r.path_length_m;
    j["end_error_2d"] = r.end_error_h_m;
    j["drift_percent"] = {{"end", r.drift_end_percent()}, {"max", r.drift_max_percent()}};
  }
  j["max_u"] = r.u.max;
  for (const auto& c : r.convergence) j[convergence_key(c.threshold_m)] = c.time_s ? nlohmann::json(*c.time_s) : nlohmann::json();
  j["window"] = {{"start_week", r.window_start.week()}, {"start_tow", r.window_start.tow()},
                 {"end_week", r.window_end.week()},     {"end_tow", r.window_end.tow()},
                 {"score_start_tow", r.score_start.tow()}};
  if (r.vel_epochs > 0) {
    j["vel_epochs"] = r.vel_epochs;
    j["vel_rmse_enu"] = vec(r.vel_rmse_enu);
    j["vel_rms_3d"] = r.vel_rms_3d;
    j["vel_max_3d"] = r.vel_max_3d;
  }
  if (r.att_epochs > 0) {
    j["att_epochs"] = r.att_epochs;
    j["att_rmse_deg"] = vec(r.att_rmse_deg);
    j["att_mean_deg"] = vec(r.att_mean_deg);
    j["att_max_deg"] = vec(r.att_max_deg);
    j["att_rms_angle_deg"] = r.att_rms_angle_deg;
    j["att_max_angle_deg"] = r.att_max_angle_deg;
  }
  j["nees_covariance"] = "diagonal_enu";
  j["nees_epochs"] = r.nees_pos.epochs;
  j["nees_no_sigma_epochs"] = r.nees_pos.no_sigma_epochs;
  put_nees(j, "nees_pos", r.nees_pos);
  j["nees_h_epochs"] = r.nees_pos_h.epochs;
  put_nees(j, "nees_h", r.nees_pos_h);
  j["nees_bounds_95"] = {{"dof2", nees_bounds_json(r.nees_pos_h.bounds)}, {"dof3", nees_bounds_json(r.nees_pos.bounds)}};
  if (r.vel_epochs > 0) {
    j["nees_vel_epochs"] = r.nees_vel.epochs;
    j["nees_vel_no_sigma_epochs"] = r.nees_vel.no_sigma_epochs;
    put_nees(j, "nees_vel", r.nees_vel);
  }
  if (!r.outages.empty()) {
    j["outages"] = outages_json(r);
    j["outage_summary"] = outage_summary_json(r.outage_summary);
  }
  return j.dump(2);
}

void write_eval_errors_csv(const std::string& path, const EvalResult& r) {
  OutputFile f(path);
  f.write("week,tow,e,n,u,h,status\n");
  for (const auto& e : r.errors) {
    f.printf("%d,%.6f,%.4f,%.4f,%.4f,%.4f,", e.t.week(), e.t.tow(), e.enu.x(), e.enu.y(), e.enu.z(), e.enu.head<2>().norm());
    if (e.status == SolutionStatus::Unknown)
      f.write("\n");
    else
      f.printf("%d\n", static_cast<int>(e.status));
  }
  f.close();
}

}  // namespace gilnav
