// gilnav bench: the same datasets through several estimator modes (the filters and the factor graph),
// one table. One job = one (dataset, mode) = one `gilnav replay` child process, so that a batch engine
// can spread a sweep (--print-jobs, --jobs-only) and --merge joins the rows afterwards.
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <set>

#include "bench_job.hpp"
#include "bench_table.hpp"
#include "commands.hpp"
#include "run_args.hpp"
#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/core/strings.hpp"
#include "gilnav/io/output_file.hpp"
#include "gilnav/pipeline/dataset_input.hpp"
#include "gilnav/pipeline/run_config.hpp"

namespace gilnav::cli {
namespace {

namespace fs = std::filesystem;

struct BenchArgs {
  std::vector<std::string> datasets, modes, sets;
  std::string out = "out/bench", config, merge;
  bool jobs_only = false, print_jobs = false, no_plots = false;
};

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

// A word for a POSIX shell: as it is when it is plain, else in single quotes.
std::string shell_word(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_./=:,+-@%") == std::string::npos)
    return s;
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

std::string absolute(const std::string& p) { return fs::absolute(p).lexically_normal().string(); }

// The folder's name (a trailing slash does not count).
std::string folder_name(const std::string& dir) {
  fs::path p = fs::path(dir).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  return p.filename().string();
}

// Everything a job needs, checked before any job runs: modes, datasets (manifest, truth), names that do
// not collide in OUT/runs, the configuration (--config, --set: unknown keys, bad values).
struct Plan {
  BenchSetup setup;
  std::vector<BenchDataset> datasets;
  std::vector<std::string> modes;
};

Plan plan(const BenchArgs& a) {
  Plan p;
  if (a.modes.empty()) throw Error("give the modes to compare: --modes " + join(bench_modes(), ","));
  for (const auto& m : a.modes) {
    if (std::find(bench_modes().begin(), bench_modes().end(), m) == bench_modes().end())
      throw Error("--modes: unknown mode '" + m + "' (known: " + join(bench_modes(), ", ") + ")");
    if (std::find(p.modes.begin(), p.modes.end(), m) != p.modes.end()) throw Error("--modes: '" + m + "' is given twice");
    p.modes.push_back(m);
  }
  if (a.datasets.empty()) throw Error("give at least one --dataset DIR (a gilnav sim dataset folder)");
  for (const auto& s : a.sets)
    if (s.rfind("run.mode=", 0) == 0) throw Error("--set " + s + ": the modes come from --modes");
  p.setup.out = absolute(a.out);
  p.setup.config = a.config.empty() ? std::string() : absolute(a.config);
  p.setup.sets = a.sets;
  std::set<std::string> names;
  for (const auto& dir : a.datasets) {
    BenchDataset d;
    d.dir = absolute(dir);
    d.name = folder_name(d.dir);
    if (d.name.empty()) throw Error("--dataset " + dir + ": a dataset folder needs a name (its runs go to OUT/runs/<name>)");
    const DatasetInput in = read_dataset_manifest(d.dir);  // throws: no manifest, no truth, a missing file
    d.scenario = in.scenario;
    d.truth = in.truth;
    if (!names.insert(d.name).second)
      throw Error("--dataset: two datasets are named '" + d.name + "' (" + d.dir + "); their runs would share " + p.setup.out +
                  "/runs/" + d.name + ": rename one folder");
    // The configuration as replay will build it (in the default mode: a mode's own inputs are its job's
    // business), and the evaluation options as `gilnav eval --config FILE --set ...` reads them.
    RunArgs ra;
    ra.file = p.setup.config;
    ra.dataset = d.dir;
    ra.sets = a.sets;
    Config cfg = build_run_config(ra);
    p.setup.eval = RunConfig::load(cfg).eval;
    p.datasets.push_back(d);
  }
  return p;
}

// The command line of one job: this bench with one dataset and one mode, --jobs-only.
std::vector<std::string> job_argv(const Plan& p, const BenchDataset& d, const std::string& mode) {
  std::vector<std::string> v{self_exe(), "bench", "--jobs-only", "--dataset", d.dir, "--modes", mode, "--out", p.setup.out};
  if (!p.setup.config.empty()) v.insert(v.end(), {"--config", p.setup.config});
  for (const auto& s : p.setup.sets) v.insert(v.end(), {"--set", s});
  return v;
}

void print_jobs(const Plan& p) {
  for (const auto& d : p.datasets)
    for (const auto& m : p.modes) {
      std::string cmd;
      for (const auto& w : job_argv(p, d, m)) cmd += (cmd.empty() ? "" : " ") + shell_word(w);
      std::printf("%s\n", cmd.c_str());
    }
  std::fprintf(stderr, "gilnav bench: %zu jobs; when all have run: %s bench --merge %s\n", p.datasets.size() * p.modes.size(),
               shell_word(self_exe()).c_str(), shell_word(p.setup.out).c_str());
}

void report_row(const nlohmann::json& row) {
  const auto& mt = row["metrics"];
  const std::string what = row["dataset"].get<std::string>() + " / " + row["mode"].get<std::string>();
  if (row["status"] == "ok")
    std::fprintf(stderr, "gilnav bench: %s: ok, 2D mean %.3f m, %.1f s wall, peak RSS %.1f MB\n", what.c_str(), mt["mean_2d_m"].get<double>(),
                 mt["wall_s"].get<double>(), mt["peak_rss_mb"].get<double>());
  else
    std::fprintf(stderr, "gilnav bench: %s: FAILED: %s\n", what.c_str(), row["reason"].get<std::string>().c_str());
}

// Every job of the plan. One job runs here; several run each in a child `gilnav bench --jobs-only` (the
// command --print-jobs prints), so that every replay starts from a small parent: a child's ru_maxrss
// includes the memory of the process it was spawned from, and scoring a job grows this one.
void run_jobs(const Plan& p) {
  const size_t n = p.datasets.size() * p.modes.size();
  if (n == 1) {
    report_row(run_bench_job(p.setup, p.datasets[0], p.modes[0]));
    return;
  }
  size_t k = 0;
  for (const auto& d : p.datasets)
    for (const auto& m : p.modes) {
      std::fprintf(stderr, "gilnav bench: [%zu/%zu] %s / %s\n", ++k, n, d.name.c_str(), m.c_str());
      const ChildResult c = run_child(job_argv(p, d, m), "", "");
      const fs::path row = fs::path(p.setup.out) / bench_run_dir_rel(d.name, m) / "bench_row.json";
      std::error_code ec;
      if (!c.spawn_error.empty() || !WIFEXITED(c.wait_status) || WEXITSTATUS(c.wait_status) != 0 || !fs::exists(row, ec)) {
        const std::string why = !c.spawn_error.empty()       ? c.spawn_error
                                : WIFSIGNALED(c.wait_status) ? strprintf("the job process was killed by signal %d", WTERMSIG(c.wait_status))
                                                             : strprintf("the job process ended with status %d", WEXITSTATUS(c.wait_status));
        std::fprintf(stderr, "gilnav bench: %s / %s: %s\n", d.name.c_str(), m.c_str(), why.c_str());
        if (!fs::exists(row, ec)) write_failed_row(p.setup, d, m, why + " before writing its row");
      }
    }
}

// The plots (scripts/plot_bench.py with Debian's matplotlib); where they cannot be made, a warning.
void plot(const std::string& out) {
  const std::string python = "/usr/bin/python3", script = std::string(GILNAV_SCRIPT_DIR) + "/plot_bench.py";
  std::error_code ec;
  if (!fs::exists(python, ec) || !fs::exists(script, ec)) {
    std::fprintf(stderr, "gilnav bench: warning: no plots (%s or %s missing); the table is written\n", python.c_str(), script.c_str());
    return;
  }
  const std::string log = out + "/plot_bench.log";
  const ChildResult c = run_child({python, script, out}, log, log);
  if (!c.spawn_error.empty() || !WIFEXITED(c.wait_status) || WEXITSTATUS(c.wait_status) != 0) {
    const std::string why = !c.spawn_error.empty() ? c.spawn_error : last_line(log) + " (more in " + log + ")";
    std::fprintf(stderr, "gilnav bench: warning: no plots (%s: %s); the table is written\n", script.c_str(), why.c_str());
    return;
  }
  std::fprintf(stderr, "gilnav bench: %s", last_line(log).empty() ? "plots written\n" : (last_line(log) + "\n").c_str());
}

int merge_and_print(const std::string& out, std::vector<nlohmann::json> rows, std::vector<std::string> warnings, bool plots) {
  for (const auto& w : warnings) std::fprintf(stderr, "gilnav bench: warning: %s\n", w.c_str());
  if (rows.empty()) throw Error("no bench_row.json under " + out + " (run the jobs first: gilnav bench --jobs-only ...)");
  const std::string md = write_bench_table(out, std::move(rows), warnings);
  std::fputs(md.c_str(), stdout);
  flush_stdout_checked();
  std::fprintf(stderr, "gilnav bench: wrote %s/bench.md, bench.csv, bench_scenarios.csv, bench.json\n", out.c_str());
  if (plots) plot(out);
  return 0;
}

int run_bench(const BenchArgs& a) {
  if (!a.merge.empty()) {
    std::vector<std::string> warnings;
    std::vector<nlohmann::json> rows = read_bench_rows(absolute(a.merge), warnings);
    return merge_and_print(absolute(a.merge), std::move(rows), warnings, !a.no_plots);
  }
  const Plan p = plan(a);
  if (a.print_jobs) {
    print_jobs(p);
    return 0;
  }
  run_jobs(p);
  std::set<std::string> mine;  // run dirs of this invocation
  for (const auto& d : p.datasets)
    for (const auto& m : p.modes) mine.insert(bench_run_dir_rel(d.name, m));
  const size_t n = mine.size();
  if (a.jobs_only) {
    if (n > 1)
      std::fprintf(stderr, "gilnav bench: %zu rows under %s/runs; merge with: gilnav bench --merge %s\n", n, p.setup.out.c_str(),
                 shell_word(p.setup.out).c_str());
    return 0;
  }
  // The table of this invocation's jobs, read back as --merge reads them; rows of other runs under OUT
  // stay out (--merge takes them all).
  std::vector<std::string> warnings;
  std::vector<nlohmann::json> all = read_bench_rows(p.setup.out, warnings), rows;
  for (auto& r : all)
    if (mine.count(r.value("run_dir", ""))) rows.push_back(std::move(r));
  if (all.size() > rows.size())
    std::fprintf(stderr, "gilnav bench: %zu rows of other runs under %s left out of this table (gilnav bench --merge takes them all)\n",
                 all.size() - rows.size(), p.setup.out.c_str());
  return merge_and_print(p.setup.out, std::move(rows), warnings, !a.no_plots);
}

}  // namespace

Action add_bench_command(CLI::App& app) {
  auto a = std::make_shared<BenchArgs>();
  auto* cmd = app.add_subcommand("bench", "Run several modes over the same datasets (filter vs graph) and tabulate accuracy, speed and memory");
  auto* ds = cmd->add_option("--dataset", a->datasets, "Simulated dataset folder (gilnav sim --out; repeatable)");
  auto* md = cmd->add_option("--modes", a->modes, "Modes to compare, comma-separated: " + join(bench_modes(), ","))->delimiter(',');
  cmd->add_option("--out", a->out, "Output folder: runs/<dataset>/<mode>/, bench.md, bench.csv, bench.json, plots")->capture_default_str();
  auto* cf = cmd->add_option("--config", a->config, "YAML configuration for every replay (and the eval.* keys of the scoring)");
  auto* st = cmd->add_option("--set", a->sets, "Override a key in every replay: --set ppp.elevation_mask_deg=10 (repeatable)");
  auto* jo = cmd->add_flag("--jobs-only,--no-merge", a->jobs_only, "Run the jobs and write only their rows (a batch engine's task)");
  auto* pj = cmd->add_flag("--print-jobs", a->print_jobs, "Print one command line per job (for GNU parallel or a Slurm array) and exit");
  auto* mg = cmd->add_option("--merge", a->merge, "Merge every bench_row.json under this folder into its table");
  cmd->add_flag("--no-plots", a->no_plots, "Do not draw the PNGs");
  for (auto* o : {ds, md, cf, st, jo, pj}) mg->excludes(o);
  pj->excludes(jo);
  return [a]() { return run_bench(*a); };
}

}  // namespace gilnav::cli
