#include "gilnav/core/config.hpp"

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cmath>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "gilnav/core/error.hpp"

namespace gilnav {
namespace {

std::string where_of(const std::string& origin, const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  return m.line >= 0 ? origin + ":" + std::to_string(m.line + 1) : origin;
}

bool parse_double(const std::string& s, double& out) {
  if (s.empty()) return false;
  const char* b = s.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(b, &end);
  if (end == b || *end != '\0' || errno == ERANGE) return false;
  out = v;
  return true;
}

bool parse_bool(const std::string& s, bool& out) {
  if (s == "true" || s == "True" || s == "TRUE" || s == "on" || s == "yes") return out = true, true;
  if (s == "false" || s == "False" || s == "FALSE" || s == "off" || s == "no") return out = false, true;
  return false;
}

std::string fmt_double(double v) {
  std::ostringstream o;
  o.precision(15);
  o << v;
  return o.str();
}

std::string yaml_quote(const std::string& s) {
  if (s.empty()) return "\"\"";
  bool plain = true;
  for (char c : s)
    if (c == ':' || c == '#' || c == '[' || c == ']' || c == '{' || c == '}' || c == ',' || c == '"' || c == '\'')
      plain = false;
  if (s.front() == ' ' || s.back() == ' ') plain = false;
  if (plain) return s;
  std::string q = "\"";
  for (char c : s) q += (c == '"' ? std::string("\\\"") : std::string(1, c));
  return q + "\"";
}

}  // namespace

void Config::insert(const std::string& key, Value v) {
  // Setting a key replaces it and everything below it (a scalar can replace a section and vice versa).
  for (auto it = values_.lower_bound(key + "."); it != values_.end() && it->first.rfind(key + ".", 0) == 0;)
    it = values_.erase(it);
  for (auto& kv : values_)
    if (key.rfind(kv.first + ".", 0) == 0) {
      values_.erase(kv.first);
      break;
    }
  values_[key] = std::move(v);
}

static void flatten(const YAML::Node& node, const std::string& prefix, const std::string& origin,
                    std::map<std::string, std::vector<std::string>>* items, std::map<std::string, std::string>* where,
                    std::map<std::string, bool>* is_list) {
  if (node.IsMap()) {
    if (node.size() == 0 && !prefix.empty()) throw ParseError(origin, node.Mark().line + 1, "empty section '" + prefix + "'");
    for (const auto& kv : node) {
      const std::string k = kv.first.as<std::string>();
      if (k.empty() || k.find('.') != std::string::npos)
        throw ParseError(origin, kv.first.Mark().line + 1, "invalid key '" + k + "' (keys are names without dots)");
      const std::string full = prefix.empty() ? k : prefix + "." + k;
      if (items->count(full)) throw ParseError(origin, kv.first.Mark().line + 1, "duplicate key '" + full + "'");
      flatten(kv.second, full, origin, items, where, is_list);
    }
    return;
  }
  if (prefix.empty()) throw ParseError(origin, node.Mark().line + 1, "the top level must be a mapping of sections");
  std::vector<std::string> v;
  if (node.IsSequence()) {
    for (const auto& e : node) {
      if (!e.IsScalar())
        throw ParseError(origin, e.Mark().line + 1, "key '" + prefix + "': list items must be plain values");
      v.push_back(e.Scalar());
    }
    (*is_list)[prefix] = true;
  } else if (node.IsScalar()) {
    v.push_back(node.Scalar());
    (*is_list)[prefix] = false;
  } else {  // null: "key:" with nothing after it
    throw ParseError(origin, node.Mark().line + 1, "key '" + prefix + "' has no value");
  }
  (*items)[prefix] = v;
  (*where)[prefix] = where_of(origin, node);
}

Config Config::from_string(const std::string& yaml_text, const std::string& origin) {
  Config c;
  c.origin_ = origin;
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw ParseError(origin, e.mark.line + 1, "YAML syntax error: " + e.msg);
  }
  if (!root || root.IsNull()) return c;  // empty file: all defaults
  std::map<std::string, std::vector<std::string>> items;
  std::map<std::string, std::string> where;
  std::map<std::string, bool> is_list;
  try {
    flatten(root, "", origin, &items, &where, &is_list);
  } catch (const YAML::Exception& e) {
    throw ParseError(origin, e.mark.line + 1, e.msg);
  }
  for (auto& kv : items) c.values_[kv.first] = Value{kv.second, is_list[kv.first], where[kv.first]};
  return c;
}

Config Config::from_file(const std::string& path) {
  std::string text;
  {
    FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) throw Error(path + ": cannot open configuration file");
    char buf[4096];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
    std::fclose(f);
  }
  return from_string(text, path);
}

void Config::set(const std::string& key, const std::string& value, const std::string& where) {
  Value v;
  v.where = where;
  v.items.push_back(value);
  insert(key, v);
}

void Config::set(const std::string& key, const std::vector<std::string>& values, const std::string& where) {
  Value v;
  v.where = where;
  v.is_list = true;
  v.items = values;
  insert(key, v);
}

void Config::set_override(const std::string& assignment) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("--set", assignment, "expected key=value (e.g. --set eval.time_tolerance_s=0.01)");
  const std::string key = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  for (size_t i = 0; i < key.size(); ++i) {
    const char ch = key[i];
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '.') || (ch == '.' && (i == 0 || i + 1 == key.size())))
      throw ConfigError("--set", key, "malformed key");
  }
  YAML::Node n;
  try {
    n = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError("--set", key, "cannot parse value '" + text + "': " + e.msg);
  }
  Value v;
  v.where = "--set";
  if (n.IsSequence()) {
    v.is_list = true;
    for (const auto& e : n) {
      if (!e.IsScalar()) throw ConfigError("--set", key, "list items must be plain values");
      v.items.push_back(e.Scalar());
    }
  } else if (n.IsScalar()) {
    v.items.push_back(n.Scalar());
  } else {
    throw ConfigError("--set", key, "needs a value");
  }
  insert(key, std::move(v));
}

const Config::Value* Config::find(const std::string& key) {
  used_[key] = true;
  auto it = values_.find(key);
  return it == values_.end() ? nullptr : &it->second;
}

void Config::fail(const std::string& key, const Value* v, const std::string& what) const {
  throw ConfigError(v ? v->where : origin_, key, what);
}

void Config::record(const std::string& key, const std::string& yaml_value) { effective_[key] = yaml_value; }

void Config::get(const std::string& key, double& out, std::optional<double> min, std::optional<double> max) {
  if (const Value* v = find(key)) {
    double d = 0.0;
    if (v->is_list || !parse_double(v->items[0], d)) fail(key, v, "expected a number, got '" + (v->is_list ? "[...]" : v->items[0]) + "'");
    if (!std::isfinite(d)) fail(key, v, "must be finite");
    if (min && d < *min) fail(key, v, "must be >= " + fmt_double(*min) + ", got " + fmt_double(d));
    if (max && d > *max) fail(key, v, "must be <= " + fmt_double(*max) + ", got " + fmt_double(d));
    out = d;
  }
  record(key, fmt_double(out));
}

void Config::get_positive(const std::string& key, double& out) {
  get(key, out, 0.0);
  if (!(out > 0.0)) fail(key, find(key), "must be > 0, got " + fmt_double(out));
}

void Config::get(const std::string& key, int& out, std::optional<int> min, std::optional<int> max) {
  if (const Value* v = find(key)) {
    double d = 0.0;
    if (v->is_list || !parse_double(v->items[0], d) || d != std::floor(d) || std::abs(d) > 2e9)
      fail(key, v, "expected an integer, got '" + (v->is_list ? "[...]" : v->items[0]) + "'");
    const int i = static_cast<int>(d);
    if (min && i < *min) fail(key, v, "must be >= " + std::to_string(*min) + ", got " + std::to_string(i));
    if (max && i > *max) fail(key, v, "must be <= " + std::to_string(*max) + ", got " + std::to_string(i));
    out = i;
  }
  record(key, std::to_string(out));
}

void Config::get(const std::string& key, bool& out) {
  if (const Value* v = find(key)) {
    bool b = false;
    if (v->is_list || !parse_bool(v->items[0], b)) fail(key, v, "expected true or false, got '" + (v->is_list ? "[...]" : v->items[0]) + "'");
    out = b;
  }
  record(key, out ? "true" : "false");
}

void Config::get(const std::string& key, std::string& out, const std::vector<std::string>& allowed) {
  if (const Value* v = find(key)) {
    if (v->is_list) fail(key, v, "expected a single value, got a list");
    if (!allowed.empty()) {
      bool ok = false;
      std::string list;
      for (const auto& a : allowed) {
        ok = ok || a == v->items[0];
        list += (list.empty() ? "" : ", ") + a;
      }
      if (!ok) fail(key, v, "'" + v->items[0] + "' is not one of: " + list);
    }
    out = v->items[0];
  }
  record(key, yaml_quote(out));
}

void Config::get(const std::string& key, std::vector<std::string>& out) {
  if (const Value* v = find(key)) out = v->items;
  std::string s = "[";
  for (size_t i = 0; i < out.size(); ++i) s += (i ? ", " : "") + yaml_quote(out[i]);
  record(key, s + "]");
}

void Config::get(const std::string& key, std::vector<double>& out) {
  if (const Value* v = find(key)) {
    std::vector<double> r;
    for (const auto& item : v->items) {
      double d = 0.0;
      if (!parse_double(item, d) || !std::isfinite(d)) fail(key, v, "expected a list of numbers, got item '" + item + "'");
      r.push_back(d);
    }
    out = r;
  }
  std::string s = "[";
  for (size_t i = 0; i < out.size(); ++i) s += (i ? ", " : "") + fmt_double(out[i]);
  record(key, s + "]");
}

void Config::get(const std::string& key, Eigen::Vector3d& out) {
  std::vector<double> v{out.x(), out.y(), out.z()};
  get(key, v);
  if (v.size() != 3) fail(key, find(key), "expected [x, y, z], got " + std::to_string(v.size()) + " numbers");
  out = Eigen::Vector3d(v[0], v[1], v[2]);
}

std::vector<std::string> Config::unused_keys() const {
  std::vector<std::string> r;
  for (const auto& kv : values_)
    if (!used_.count(kv.first)) r.push_back(kv.first);
  return r;
}

void Config::require_all_used() const {
  const auto unused = unused_keys();
  if (unused.empty()) return;
  std::string all;
  for (const auto& k : unused) all += (all.empty() ? "" : ", ") + k;
  const Value& v = values_.at(unused.front());
  throw ConfigError(v.where, unused.front(), "unknown key (unknown: " + all + ")");
}

std::vector<std::string> Config::effective_keys() const {
  std::vector<std::string> r;
  for (const auto& kv : effective_) r.push_back(kv.first);
  return r;
}

std::string Config::effective_yaml() const {
  // Nested YAML from the sorted dotted keys.
  std::ostringstream o;
  std::vector<std::string> open;
  for (const auto& kv : effective_) {
    std::vector<std::string> parts;
    std::stringstream ss(kv.first);
    for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
    size_t common = 0;
    while (common < open.size() && common + 1 < parts.size() && open[common] == parts[common]) ++common;
    open.resize(common);
    for (size_t i = common; i + 1 < parts.size(); ++i) {
      o << std::string(2 * i, ' ') << parts[i] << ":\n";
      open.push_back(parts[i]);
    }
    o << std::string(2 * (parts.size() - 1), ' ') << parts.back() << ": " << kv.second << "\n";
  }
  return o.str();
}

}  // namespace gilnav
