// Configuration: a YAML file flattened into dotted keys ("eval.time_tolerance_s"), read into plain option
// structs (one per module) through typed getters that check type and range and name the key and the
// file:line on error. Every key the file sets must be read by some module; one that is not is an
// unknown key and an error. Command-line overrides (`--set a.b.c=value`) win over the file.
//
// The option structs never see YAML: a module writes `void load(Config&)` against this class, and a
// test can build a Config from a string.
#pragma once

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace gilnav {

class Config {
 public:
  Config() = default;
  // Throws ParseError (file:line) for YAML syntax errors and Error when the file cannot be read.
  static Config from_file(const std::string& path);
  static Config from_string(const std::string& yaml_text, const std::string& origin = "<string>");

  // "a.b.c=value" (value in YAML flow syntax: 3.5, true, text, [G, E]). Throws ConfigError when malformed.
  void set_override(const std::string& assignment);

  // Sets a key from code (e.g. the files a dataset manifest names), as a scalar or a list of plain
  // values; `where` is reported in errors (e.g. "DIR/manifest.yaml"). Wins over the file like --set.
  void set(const std::string& key, const std::string& value, const std::string& where);
  void set(const std::string& key, const std::vector<std::string>& values, const std::string& where);

  bool has(const std::string& key) const { return values_.count(key) > 0; }
  const std::string& origin() const { return origin_; }

  // Typed getters: when the key is set, parse and check it (throwing ConfigError naming the key and
  // where it was set); when it is not, keep `out` as the default. Either way the effective value is
  // recorded for effective_yaml().
  void get(const std::string& key, double& out, std::optional<double> min = std::nullopt,
           std::optional<double> max = std::nullopt);
  void get(const std::string& key, int& out, std::optional<int> min = std::nullopt, std::optional<int> max = std::nullopt);
  void get(const std::string& key, bool& out);
  void get(const std::string& key, std::string& out, const std::vector<std::string>& allowed = {});
  void get(const std::string& key, std::vector<std::string>& out);
  void get(const std::string& key, std::vector<double>& out);
  // A 3-vector given as [x, y, z] (lever arms, offsets); any other length is an error naming the key.
  void get(const std::string& key, Eigen::Vector3d& out);
  // A value that must be strictly positive (standard deviations, rates, intervals).
  void get_positive(const std::string& key, double& out);

  // Keys set in the file or on the command line that no getter asked for.
  std::vector<std::string> unused_keys() const;
  // Throws ConfigError for the first unknown key (message lists them all).
  void require_all_used() const;

  // Everything the modules read, defaults included, as YAML (for the run folder and `gilnav config`).
  std::string effective_yaml() const;
  std::vector<std::string> effective_keys() const;

 private:
  struct Value {
    std::vector<std::string> items;  // one item for a scalar
    bool is_list = false;
    std::string where;  // "file:line" or "--set"
  };
  const Value* find(const std::string& key);
  [[noreturn]] void fail(const std::string& key, const Value* v, const std::string& what) const;
  void record(const std::string& key, const std::string& yaml_value);
  void insert(const std::string& key, Value v);

  std::string origin_ = "<none>";
  std::map<std::string, Value> values_;
  std::map<std::string, bool> used_;
  std::map<std::string, std::string> effective_;
};

}  // namespace gilnav
