#include "gilnav/pipeline/dataset_input.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>

#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/core/strings.hpp"

namespace gilnav {
namespace {

namespace fs = std::filesystem;

int line_of(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

std::string file_entry(const YAML::Node& files, const char* key, const std::string& dir, const std::string& manifest,
                       bool required) {
  const YAML::Node n = files[key];
  if (!n) {
    if (required) throw ParseError(manifest, line_of(files), std::string("files.") + key + ": missing");
    return {};
  }
  const fs::path p = fs::path(dir) / n.as<std::string>();
  if (!fs::exists(p)) throw Error(manifest + ":" + std::to_string(line_of(n)) + ": files." + key + ": " + p.string() + " does not exist");
  return p.string();
}

Eigen::VectorXd numbers(const YAML::Node& n, int count, const std::string& manifest, const std::string& key) {
  if (!n || !n.IsSequence() || static_cast<int>(n.size()) != count)
    throw ParseError(manifest, n ? line_of(n) : 0, key + ": expected " + std::to_string(count) + " numbers");
  Eigen::VectorXd v(count);
  for (int i = 0; i < count; ++i) v[i] = n[static_cast<size_t>(i)].as<double>();
  return v;
}

}  // namespace

DatasetInput read_dataset_manifest(const std::string& dir) {
  const std::string manifest = (fs::path(dir) / "manifest.yaml").string();
  if (!fs::is_regular_file(manifest)) throw Error(manifest + ": no such file (not a gilnav sim dataset folder?)");
  YAML::Node root;
  try {
    root = YAML::LoadFile(manifest);
  } catch (const YAML::Exception& e) {
    throw ParseError(manifest, e.mark.line >= 0 ? e.mark.line + 1 : 0, e.msg);
  }
  try {
    if (!root.IsMap() || !root["format"] || root["format"].as<std::string>() != "gilnav-sim-dataset")
      throw ParseError(manifest, 1, "format: not a gilnav-sim-dataset manifest");
    DatasetInput d;
    d.dir = dir;
    if (root["scenario"]) d.scenario = root["scenario"].as<std::string>();
    const YAML::Node files = root["files"];
    if (!files || !files.IsMap()) throw ParseError(manifest, 0, "files: missing");
    d.truth = file_entry(files, "truth", dir, manifest, true);
    d.imu = file_entry(files, "imu", dir, manifest, false);
    d.rover_obs = file_entry(files, "rover_obs", dir, manifest, true);
    d.base_obs = file_entry(files, "base_obs", dir, manifest, false);
    d.nav = file_entry(files, "nav", dir, manifest, true);
    d.sp3 = file_entry(files, "sp3", dir, manifest, false);
    d.clk = file_entry(files, "clk", dir, manifest, false);
    d.antex = file_entry(files, "antex", dir, manifest, false);
    d.lidar_index = file_entry(files, "lidar_index", dir, manifest, false);
    const YAML::Node ex = root["extrinsics"];
    if (!ex) throw ParseError(manifest, 0, "extrinsics: missing");
    d.p_b_antenna_m = numbers(ex["p_b_antenna_m"], 3, manifest, "extrinsics.p_b_antenna_m");
    if (const YAML::Node t = ex["T_imu_lidar"]) {
      const Eigen::VectorXd r = numbers(t["R_b_l_row_major"], 9, manifest, "extrinsics.T_imu_lidar.R_b_l_row_major");
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) d.R_b_l(i, j) = r[3 * i + j];
      d.p_b_l_m = numbers(t["p_b_l_m"], 3, manifest, "extrinsics.T_imu_lidar.p_b_l_m");
    }
    const YAML::Node g = root["gnss"];
    if (!g || !g["systems"] || !g["systems"].IsSequence()) throw ParseError(manifest, 0, "gnss.systems: missing");
    for (const auto& s : g["systems"]) d.systems.push_back(s.as<std::string>());
    if (const YAML::Node fx = g["simulated_effects"])
      for (const auto& kv : fx) d.simulated_effects[kv.first.as<std::string>()] = kv.second.as<bool>();
    return d;
  } catch (const YAML::Exception& e) {
    throw ParseError(manifest, e.mark.line >= 0 ? e.mark.line + 1 : 0, e.msg);
  }
}

void apply_dataset(Config& cfg, const DatasetInput& d) {
  const std::string where = (fs::path(d.dir) / "manifest.yaml").string();
  cfg.set("input.obs", d.rover_obs, where);
  cfg.set("input.nav", std::vector<std::string>{d.nav}, where);
  cfg.set("input.sp3", d.sp3.empty() ? std::vector<std::string>{} : std::vector<std::string>{d.sp3}, where);
  cfg.set("input.clk", d.clk.empty() ? std::vector<std::string>{} : std::vector<std::string>{d.clk}, where);
  if (!d.antex.empty()) cfg.set("input.satellite_antex", d.antex, where);
  if (!d.imu.empty()) cfg.set("imu.file", d.imu, where);
  cfg.set("spp.systems", d.systems, where);
  cfg.set("ppp.systems", d.systems, where);
  const auto effect = [&](const char* name) {
    const auto it = d.simulated_effects.find(name);
    return it == d.simulated_effects.end() || it->second;  // an effect the manifest does not list: assumed present
  };
  cfg.set("ppp.solid_tide", effect("solid_tide") ? "true" : "false", where);
  cfg.set("ppp.shapiro", effect("shapiro") ? "true" : "false", where);
  cfg.set("ppp.wind_up", effect("phase_wind_up") ? "true" : "false", where);
  if (!effect("receiver_antenna_offsets")) cfg.set("ppp.receiver_antenna", "false", where);
  if (!effect("satellite_antenna_offsets"))
    cfg.set("ppp.galileo_fallback_pco_m", std::vector<std::string>{"0", "0", "0"}, where);
  cfg.set("extrinsics.p_b_antenna_m",
          std::vector<std::string>{strprintf("%.6f", d.p_b_antenna_m.x()), strprintf("%.6f", d.p_b_antenna_m.y()),
                                   strprintf("%.6f", d.p_b_antenna_m.z())},
          where);
  if (!d.lidar_index.empty()) cfg.set("input.lidar_index", d.lidar_index, where);
  if (!d.base_obs.empty()) cfg.set("input.base_obs", d.base_obs, where);
  std::vector<std::string> r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.push_back(strprintf("%.17g", d.R_b_l(i, j)));
  cfg.set("extrinsics.R_b_l_row_major", r, where);
  cfg.set("extrinsics.p_b_l_m",
          std::vector<std::string>{strprintf("%.6f", d.p_b_l_m.x()), strprintf("%.6f", d.p_b_l_m.y()), strprintf("%.6f", d.p_b_l_m.z())},
          where);
}

}  // namespace gilnav
