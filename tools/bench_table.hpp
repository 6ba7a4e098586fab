// gilnav bench, the merge: every job's bench_row.json into one table (OUT/bench.md, bench.csv,
// bench.json), one row per (dataset, mode), and per scenario that several datasets share the mean and
// spread over them per mode (OUT/bench_scenarios.csv, and in bench.md / bench.json).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace gilnav::cli {

// The bench_row.json files under out (any depth), parsed. A file that is not a readable row is left
// out with a warning naming it.
std::vector<nlohmann::json> read_bench_rows(const std::string& out, std::vector<std::string>& warnings);

// Sorts the rows (dataset, then mode in bench_modes() order), writes the four files and returns the
// markdown. Throws Error naming a file that cannot be written.
std::string write_bench_table(const std::string& out, std::vector<nlohmann::json> rows, const std::vector<std::string>& warnings);

}  // namespace gilnav::cli
