#include "bench_table.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "bench_job.hpp"
#include "gilnav/core/strings.hpp"

namespace gilnav::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Column {
  const char* key;
  const char* title;  // with the unit, as the markdown header shows it
  int decimals;
};

// The markdown columns (bench.csv and bench.json carry every metric key, wall_s and cpu_s too).
const std::vector<Column>& md_columns() {
  static const std::vector<Column> c{
      {"rmse_e_m", "RMSE E [m]", 3},         {"rmse_n_m", "RMSE N [m]", 3},       {"rmse_u_m", "RMSE U [m]", 3},
      {"mean_2d_m", "2D mean [m]", 3},       {"max_2d_m", "2D max [m]", 3},       {"std_2d_m", "2D std [m]", 3},
      {"mean_3d_m", "3D mean [m]", 3},       {"vel_rmse_mps", "vel RMSE [m/s]", 3}, {"att_rmse_deg", "att RMSE [deg]", 3},
      {"availability_pct", "availability [%]", 1}, {"frame_mean_ms", "frame mean [ms]", 2}, {"frame_p99_ms", "frame p99 [ms]", 2},
      {"rtf", "RTF", 1},                     {"peak_rss_mb", "peak RSS [MB]", 1}};
  return c;
}

int mode_rank(const std::string& m) {
  const auto& k = bench_modes();
  const auto it = std::find(k.begin(), k.end(), m);
  return it == k.end() ? static_cast<int>(k.size()) : static_cast<int>(it - k.begin());
}

std::string str(const json& j, const char* key) { return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : ""; }

std::string cell(const json& v, int decimals) { return v.is_number() ? strprintf("%.*f", decimals, v.get<double>()) : ""; }

std::string md_escape(std::string s) {
  for (size_t i = 0; (i = s.find('|', i)) != std::string::npos; i += 2) s.insert(i, "\\");
  return s;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) o += c == '"' ? std::string("\"\"") : std::string(1, c);
  return o + "\"";
}

std::string csv_number(const json& v) { return v.is_number() ? v.dump() : ""; }

struct Spread {
  int n = 0;
  double mean = 0.0, std = 0.0;  // sample standard deviation (n - 1); 0 for one value
};

Spread spread(const std::vector<double>& v) {
  Spread s;
  s.n = static_cast<int>(v.size());
  if (v.empty()) return s;
  for (double x : v) s.mean += x;
  s.mean /= s.n;
  if (s.n > 1) {
    double sq = 0.0;
    for (double x : v) sq += (x - s.mean) * (x - s.mean);
    s.std = std::sqrt(sq / (s.n - 1));
  }
  return s;
}

// One (scenario, mode) over the datasets of a scenario that several datasets share.
struct Aggregate {
  std::string scenario, mode;
  std::vector<std::string> datasets;
  int ok = 0;
  std::map<std::string, Spread> metrics;
};

std::vector<Aggregate> aggregate(const std::vector<json>& rows) {
  std::map<std::string, std::set<std::string>> datasets_of;  // scenario -> datasets
  for (const auto& r : rows)
    if (!str(r, "scenario").empty()) datasets_of[str(r, "scenario")].insert(str(r, "dataset"));
  std::vector<Aggregate> out;
  for (const auto& [scenario, names] : datasets_of) {
    if (names.size() < 2) continue;
    std::vector<std::string> modes;
    for (const auto& r : rows)
      if (str(r, "scenario") == scenario && std::find(modes.begin(), modes.end(), str(r, "mode")) == modes.end())
        modes.push_back(str(r, "mode"));
    for (const auto& mode : modes) {
      Aggregate a;
      a.scenario = scenario;
      a.mode = mode;
      std::map<std::string, std::vector<double>> values;
      for (const auto& r : rows) {
        if (str(r, "scenario") != scenario || str(r, "mode") != mode) continue;
        a.datasets.push_back(str(r, "dataset"));
        if (str(r, "status") != "ok") continue;
        ++a.ok;
        for (const auto& k : bench_metric_keys())
          if (r["metrics"].contains(k) && r["metrics"][k].is_number()) values[k].push_back(r["metrics"][k].get<double>());
      }
      for (const auto& k : bench_metric_keys()) a.metrics[k] = spread(values[k]);
      out.push_back(a);
    }
  }
  return out;
}

std::string markdown(const std::vector<json>& rows, const std::vector<Aggregate>& aggs, const std::vector<std::string>& warnings) {
  std::string o = "# gilnav bench: filter vs graph\n\n";
  o += "One row per (dataset, mode). Errors of the trajectory against the dataset's truth, scored by the library's evaluation\n"
       "(`gilnav eval`: ENU errors in the truth's local frame, all scored epochs; 2D = horizontal). vel RMSE: 3D velocity;\n"
       "att RMSE: the rotation angle between estimated and true attitude. frame mean/p99: the estimator's own step timing\n"
       "(summary.json timing_ms, the step named under \"frame of\"), empty where the mode reports none. RTF = data duration /\n"
       "wall time of the replay process; peak RSS = its ru_maxrss (wait4), MB = 1024 kB.\n\n";
  std::string head = "| dataset | mode | status |", rule = "|---|---|---|";
  for (const auto& c : md_columns()) {
    head += std::string(" ") + c.title + " |";
    rule += "---:|";
    if (std::string(c.key) == "frame_p99_ms") {
      head += " frame of |";
      rule += "---|";
    }
  }
  o += head + "\n" + rule + "\n";
  std::vector<const json*> failed;
  for (const auto& r : rows) {
    if (str(r, "status") != "ok") failed.push_back(&r);
    std::string line = "| " + str(r, "dataset") + " | " + str(r, "mode") + " | " + str(r, "status") + " |";
    for (const auto& c : md_columns()) {
      line += " " + cell(r["metrics"].value(c.key, json()), c.decimals) + " |";
      if (std::string(c.key) == "frame_p99_ms") line += " " + str(r, "frame_timing") + " |";
    }
    o += line + "\n";
  }
  if (!failed.empty()) {
    o += "\nFailed jobs (no accuracy figures; wall time and memory as measured):\n\n";
    for (const json* r : failed) o += "- " + str(*r, "dataset") + " / " + str(*r, "mode") + ": " + md_escape(str(*r, "reason")) + "\n";
  }
  if (!aggs.empty()) {
    o += "\n## Over the datasets of a scenario\n\n"
         "Per scenario that several datasets share (manifest.yaml `scenario`: other seeds of the same streets and noise model),\n"
         "per mode: mean ± sample standard deviation (n - 1) over the datasets whose job succeeded; \"ok\" counts them of all.\n\n";
    std::string h = "| scenario | mode | ok |", ru = "|---|---|---:|";
    for (const auto& c : md_columns()) {
      h += std::string(" ") + c.title + " |";
      ru += "---:|";
    }
    o += h + "\n" + ru + "\n";
    for (const auto& a : aggs) {
      std::string line = "| " + a.scenario + " | " + a.mode + " | " + strprintf("%d/%zu", a.ok, a.datasets.size()) + " |";
      for (const auto& c : md_columns()) {
        const Spread& s = a.metrics.at(c.key);
        line += s.n == 0 ? std::string(" |") : strprintf(" %.*f ± %.*f |", c.decimals, s.mean, c.decimals, s.std);
      }
      o += line + "\n";
    }
  }
  if (!warnings.empty()) {
    o += "\nWarnings:\n\n";
    for (const auto& w : warnings) o += "- " + md_escape(w) + "\n";
  }
  return o;
}

std::string csv_rows(const std::vector<json>& rows) {
  std::string o = "dataset,scenario,mode,status";
  for (const auto& k : bench_metric_keys()) o += "," + k;
  o += ",frame_timing,reason\n";
  for (const auto& r : rows) {
    o += csv_field(str(r, "dataset")) + "," + csv_field(str(r, "scenario")) + "," + csv_field(str(r, "mode")) + "," + str(r, "status");
    for (const auto& k : bench_metric_keys()) o += "," + csv_number(r["metrics"].value(k, json()));
    o += "," + csv_field(str(r, "frame_timing")) + "," + csv_field(str(r, "reason")) + "\n";
  }
  return o;
}

std::string csv_aggregates(const std::vector<Aggregate>& aggs) {
  std::string o = "scenario,mode,datasets,ok";
  for (const auto& k : bench_metric_keys()) o += "," + k + "_mean," + k + "_std";
  o += "\n";
  for (const auto& a : aggs) {
    o += csv_field(a.scenario) + "," + csv_field(a.mode) + "," + std::to_string(a.datasets.size()) + "," + std::to_string(a.ok);
    for (const auto& k : bench_metric_keys()) {
      const Spread& s = a.metrics.at(k);
      o += s.n == 0 ? std::string(",,") : "," + json(s.mean).dump() + "," + json(s.std).dump();
    }
    o += "\n";
  }
  return o;
}

json json_table(const std::vector<json>& rows, const std::vector<Aggregate>& aggs, const std::vector<std::string>& warnings) {
  json j;
  j["format"] = "gilnav-bench";
  j["format_version"] = 1;
  j["columns"] = json::array();
  for (const auto& c : md_columns()) j["columns"].push_back({{"key", c.key}, {"title", c.title}});
  j["rows"] = rows;
  j["scenarios"] = json::array();
  for (const auto& a : aggs) {
    json m;
    for (const auto& [k, s] : a.metrics)
      m[k] = s.n == 0 ? json() : json{{"mean", s.mean}, {"std", s.std}, {"n", s.n}};
    j["scenarios"].push_back({{"scenario", a.scenario}, {"mode", a.mode}, {"datasets", a.datasets}, {"ok", a.ok}, {"metrics", m}});
  }
  j["warnings"] = warnings;
  return j;
}

}  // namespace

std::vector<json> read_bench_rows(const std::string& out, std::vector<std::string>& warnings) {
  std::vector<json> rows;
  std::error_code ec;
  std::vector<fs::path> files;
  for (fs::recursive_directory_iterator it(out, ec), end; !ec && it != end; it.increment(ec))
    if (it->path().filename() == "bench_row.json") files.push_back(it->path());
  if (ec) warnings.push_back(out + ": not fully listed (" + ec.message() + ")");
  std::sort(files.begin(), files.end());
  for (const auto& p : files) {
    try {
      std::ifstream f(p);
      json r = json::parse(f);
      if (!r.is_object() || r.value("format", "") != "gilnav-bench-row" || !r.contains("metrics") || !r["metrics"].is_object())
        throw std::runtime_error("not a gilnav-bench-row");
      rows.push_back(std::move(r));
    } catch (const std::exception& e) {
      warnings.push_back(p.string() + ": left out, not a readable bench row (" + e.what() + ")");
    }
  }
  return rows;
}

std::string write_bench_table(const std::string& out, std::vector<json> rows, const std::vector<std::string>& warnings) {
  std::stable_sort(rows.begin(), rows.end(), [](const json& a, const json& b) {
    if (str(a, "dataset") != str(b, "dataset")) return str(a, "dataset") < str(b, "dataset");
    if (mode_rank(str(a, "mode")) != mode_rank(str(b, "mode"))) return mode_rank(str(a, "mode")) < mode_rank(str(b, "mode"));
    return str(a, "mode") < str(b, "mode");
  });
  const std::vector<Aggregate> aggs = aggregate(rows);
  const std::string md = markdown(rows, aggs, warnings);
  const fs::path o(out);
  write_file_atomically((o / "bench.md").string(), md);
  write_file_atomically((o / "bench.csv").string(), csv_rows(rows));
  write_file_atomically((o / "bench_scenarios.csv").string(), csv_aggregates(aggs));
  write_file_atomically((o / "bench.json").string(), json_table(rows, aggs, warnings).dump(2) + "\n");
  return md;
}

}  // namespace gilnav::cli
