// gilnav eval: score an estimated trajectory against a truth trajectory or a static point.
#include <cmath>
#include <cstdio>
#include <fstream>

#include "commands.hpp"
#include "time_arg.hpp"
#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/eval/evaluation.hpp"
#include "gilnav/io/output_file.hpp"
#include "gilnav/io/text_fields.hpp"
#include "gilnav/pipeline/run_config.hpp"

namespace gilnav::cli {
namespace {

struct EvalArgs {
  std::string truth, truth_xyz, est, truth_format = "auto", est_format = "auto";
  std::string from, to, config, errors_out;
  std::vector<std::string> sets, outages, outage_marks;
  double skip_s = -1.0, tolerance_s = -1.0;
  bool json = false;
};

Eigen::Vector3d parse_xyz(const std::string& s) {
  std::vector<std::string_view> f;
  split_fields(s, ',', f);
  Eigen::Vector3d p;
  if (f.size() != 3 || !parse_number(f[0], p.x()) || !parse_number(f[1], p.y()) || !parse_number(f[2], p.z()))
    throw Error("--truth-xyz: expected X,Y,Z in metres (ECEF), got '" + s + "'");
  if (!(p.cwiseAbs().maxCoeff() <= kMaxAbsEcefM))
    throw Error("--truth-xyz: '" + s + "' is beyond the plausible ECEF bound (|x|, |y|, |z| <= 1e8 m)");
  return p;
}

// "TOW0:TOW1" (GPST seconds of week, as replay's --outage) in the GPS week nearest to ref.
OutageWindow parse_outage(const std::string& s, const GpsTime& ref) {
  const size_t c = s.find(':');
  double a = 0.0, b = 0.0;
  if (c == std::string::npos || s.find(':', c + 1) != std::string::npos || !parse_number(std::string_view(s).substr(0, c), a) ||
      !parse_number(std::string_view(s).substr(c + 1), b) || a < 0.0 || !(b > a) || b > kSecondsPerWeek)
    throw Error("--outage: expected TOW0:TOW1 (GPST seconds of week, 0 <= TOW0 < TOW1 <= 604800), got '" + s + "'");
  OutageWindow w;
  w.start = parse_time_arg(std::string(s.substr(0, c)), "--outage", ref);
  w.end = w.start + (b - a);
  return w;
}

Trajectory read_reporting(const std::string& path, const std::string& format) {
  Trajectory t = read_trajectory(path, parse_trajectory_format(format));
  for (const auto& w : t.warnings) std::fprintf(stderr, "gilnav eval: warning: %s\n", w.c_str());
  return t;
}

int run_eval(const EvalArgs& a) {
  Config cfg = a.config.empty() ? Config() : Config::from_file(a.config);
  for (const auto& s : a.sets) cfg.set_override(s);
  RunConfig rc = RunConfig::load(cfg);
  EvalOptions opt = rc.eval;
  if (a.skip_s >= 0.0) opt.skip_s = a.skip_s;
  if (a.tolerance_s > 0.0) opt.time_tolerance_s = a.tolerance_s;

  const Trajectory est = read_reporting(a.est, a.est_format);
  Truth truth;
  if (!a.truth_xyz.empty()) {
    truth.static_p_ecef = parse_xyz(a.truth_xyz);
    truth.name = "static point " + a.truth_xyz;
  } else {
    truth.trajectory = read_reporting(a.truth, a.truth_format);
    truth.name = a.truth;
  }
  const GpsTime ref = truth.trajectory ? truth.trajectory->epochs.front().t : est.epochs.front().t;
  if (!a.from.empty()) opt.from = parse_time_arg(a.from, "--from", ref);
  if (!a.to.empty()) opt.to = parse_time_arg(a.to, "--to", ref);
  for (const auto& w : a.outages) opt.outages.push_back(parse_outage(w, ref));
  if (!a.outage_marks.empty()) {
    opt.outage_marks_s.clear();
    for (const auto& m : a.outage_marks) {
      double v = 0.0;
      if (!parse_number(m, v) || !std::isfinite(v) || v < 0.0)
        throw Error("--outage-marks: expected seconds into the outage >= 0, comma-separated (10,20,30), got '" + m + "'");
      opt.outage_marks_s.push_back(v);
    }
  }

  const EvalResult r = evaluate(truth, est, opt);
  if (!a.errors_out.empty()) write_eval_errors_csv(a.errors_out, r);
  if (a.json)
    std::printf("%s\n", format_eval_json(r).c_str());
  else
    std::fputs(format_eval_table(r, truth.name, a.est).c_str(), stdout);
  flush_stdout_checked();  // stdout on a full disk or a closed pipe is an error, not exit 0
  return 0;
}

}  // namespace

Action add_eval_command(CLI::App& app) {
  auto a = std::make_shared<EvalArgs>();
  auto* cmd = app.add_subcommand("eval", "Score an estimated trajectory against a truth (ENU errors, availability, convergence)");
  auto* t = cmd->add_option("--truth", a->truth, "Truth trajectory (gilnav CSV, TUM with origin, RTKLIB .pos, UrbanNav SPAN truth)");
  auto* x = cmd->add_option("--truth-xyz", a->truth_xyz, "Static truth point X,Y,Z (ECEF, m)");
  t->excludes(x);
  cmd->add_option("--est", a->est, "Estimated trajectory")->required();
  cmd->add_option("--truth-format", a->truth_format, "auto|csv|tum|pos|urbannav")->capture_default_str();
  cmd->add_option("--est-format", a->est_format, "auto|csv|tum|pos|urbannav")->capture_default_str();
  cmd->add_flag("--json", a->json, "Print one JSON object instead of the table");
  cmd->add_option("--from", a->from, "Window start, GPST time of week [s] or WEEK:TOW (inclusive)");
  cmd->add_option("--to", a->to, "Window end, GPST time of week [s] or WEEK:TOW (inclusive)");
  cmd->add_option("--skip", a->skip_s, "Seconds after the window start left out of the accuracy figures (convergence still counts from the start)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--tolerance", a->tolerance_s, "Time association tolerance [s] (default eval.time_tolerance_s = 0.005)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--outage", a->outages,
                  "GNSS outage window TOW0:TOW1 (GPST seconds of week, as replay's --outage; repeatable): horizontal error and its "
                  "sigma at TOW0 + each --outage-marks");
  cmd->add_option("--outage-marks", a->outage_marks, "Seconds into each outage at which the error is taken (default 10,20,30)")
      ->delimiter(',');
  cmd->add_option("--errors-out", a->errors_out, "Write the per-epoch ENU errors to this CSV");
  cmd->add_option("--config", a->config, "YAML configuration (eval.* keys)");
  cmd->add_option("--set", a->sets, "Override a configuration key: --set eval.skip_s=1800");
  return [a]() {
    if (a->truth.empty() && a->truth_xyz.empty()) throw Error("give --truth FILE or --truth-xyz X,Y,Z");
    return run_eval(*a);
  };
}

}  // namespace gilnav::cli
