// gilnav bench, one job: one estimator mode over one dataset, run as a child process
// (`gilnav replay`), measured (wall time; peak RSS and CPU time from wait4), scored against the dataset's
// truth with the library's evaluation (the numbers `gilnav eval` prints) and written as
// OUT/runs/<dataset>/<mode>/bench_row.json.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gilnav/eval/evaluation.hpp"

namespace gilnav::cli {

struct BenchDataset {
  std::string dir;       // absolute
  std::string name;      // the folder's name: OUT/runs/<name>
  std::string scenario;  // manifest.yaml scenario ("" when it names none)
  std::string truth;     // the truth file the manifest names
};

// What every job of one bench invocation shares.
struct BenchSetup {
  std::string out;     // absolute
  std::string config;  // --config FILE (absolute) or ""
  std::vector<std::string> sets;  // --set key=value, passed to replay unchanged
  EvalOptions eval;    // from the same configuration, as `gilnav eval --config FILE --set ...` loads it
};

// The modes bench accepts: those replay knows (run_modes()) and the factor-graph modes the contract
// names before replay has them (fgo_ss, fgo_ds; until then their jobs fail with replay's message).
const std::vector<std::string>& bench_modes();

// OUT/runs/<dataset>/<mode>, and the same relative to OUT (what rows record).
std::string bench_run_dir_rel(const std::string& dataset, const std::string& mode);

// Runs the job, writes its row (atomically: a killed job leaves no half file) and returns it. A failed
// replay (exit status != 0, a signal) or an evaluation that finds nothing to compare is a row with
// status "failed" and the reason; throws Error only when the row cannot be written.
nlohmann::json run_bench_job(const BenchSetup& setup, const BenchDataset& d, const std::string& mode);

// A row for a job whose process died before it wrote one (status "failed", the reason, no figures).
void write_failed_row(const BenchSetup& setup, const BenchDataset& d, const std::string& mode, const std::string& reason);

// The metric keys of a row ("metrics"), units in the names, in table order.
const std::vector<std::string>& bench_metric_keys();

// A child process run to its end: argv[0] is a path; stdin from /dev/null, stdout and stderr into the
// two files (an empty path: this process's; the same path: both into it). wait4 gives its peak resident set (ru_maxrss) and CPU time.
struct ChildResult {
  std::string spawn_error;  // not started (or not waited for): why
  int wait_status = 0;      // as waitpid reports it
  double wall_s = 0.0, cpu_s = 0.0, peak_rss_mb = 0.0;
};
ChildResult run_child(const std::vector<std::string>& argv, const std::string& out_path, const std::string& err_path);
// The last non-blank line of a text file, without leading blanks ("" when none).
std::string last_line(const std::string& path);
// This executable (/proc/self/exe); throws Error.
std::string self_exe();

// Writes text to path through path.tmp.<pid> and a rename (concurrent writers of the same content, a
// job killed while writing). Throws Error naming the path.
void write_file_atomically(const std::string& path, const std::string& text);

}  // namespace gilnav::cli
