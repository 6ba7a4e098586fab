// gilnav lidarstats: LiDAR realism figures (ground share, range p50/p90, points per scan; definitions in
// include/gilnav/sim/lidar_realism.hpp) of PCD scans, or of scans simulated in memory from a scenario
// (sampled every --every-s seconds, nothing written to disk), the same code for both.
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/io/point_cloud.hpp"
#include "gilnav/sim/dataset.hpp"
#include "gilnav/sim/lidar_realism.hpp"
#include "gilnav/sim/scenario.hpp"

namespace gilnav::cli {
namespace {

struct LidarStatsArgs {
  std::vector<std::string> pcds, sets;
  std::string scenario, write_dir;
  long long seed = -1;
  double from_s = 6.0, every_s = 6.0, band_m = 0.3, radius_m = 15.0;
  bool json = false, per_scan = false;
};

struct Labelled {
  std::string label;
  LidarScanFigures f;
};

int run_lidarstats(const LidarStatsArgs& a) {
  if (a.pcds.empty() == a.scenario.empty()) throw Error("give either --pcd FILE... or --scenario NAME");
  if (!(a.every_s > 0.0)) throw Error("--every-s must be > 0");
  if (!(a.from_s >= 0.0)) throw Error("--from-s must be >= 0");
  LidarFigureOptions fo;
  fo.ground_band_m = a.band_m;
  fo.ground_radius_m = a.radius_m;
  std::vector<Labelled> scans;
  std::string source;
  std::map<std::string, double> kinds;  // simulated: share of the points per surface kind (truth labels)
  double kind_points = 0.0;
  std::string source_note;
  for (const std::string& path : a.pcds) {
    std::vector<Eigen::Vector3d> p;
    for (const PointXYZIRT& q : read_pcd(path)) p.emplace_back(q.x, q.y, q.z);
    scans.push_back({path, lidar_scan_figures(p, fo)});
    source += (source.empty() ? "" : ", ") + path;
  }
  if (!a.scenario.empty()) {
    const std::string path = resolve_scenario(a.scenario);
    Config cfg = Config::from_file(path);
    for (const auto& s : a.sets) cfg.set_override(s);
    const Scenario sc = Scenario::load(cfg, a.seed);
    if (!sc.lidar_enabled) throw Error("lidar.enabled is false in " + path);
    const TrajectoryGenerator traj(sc.trajectory);
    const Scene city = generate_scene(sc.trajectory.waypoints_en_m, sc.scene, traj.road_centre_line());
    const Scene seen = lidar_scene(sc, traj, city);
    const LidarSimulator sim(seen, traj, sc.lidar);
    size_t keyed = 0;
    for (const auto& m : seen.moving_boxes()) keyed += !m.track_t_s.empty();
    source_note = std::to_string(seen.boxes().size() - city.boxes().size()) + " boxes, " +
                  std::to_string(seen.cylinders().size() - city.cylinders().size()) + " cylinders, " +
                  std::to_string(seen.moving_boxes().size() - keyed) + " moving along lanes/sidewalks, " +
                  std::to_string(keyed) + " in the ego lane (street life)";
    const double period = 1.0 / sc.lidar.model.rotation_hz;
    for (double t = a.from_s; t + period <= sc.duration_s + 1e-9; t += a.every_s) {
      const int k = static_cast<int>(std::floor(t / period + 1e-9));
      if (k >= sim.scan_count()) break;
      const LidarScan s = sim.scan(k);
      std::vector<Eigen::Vector3d> p;
      p.reserve(s.points.size());
      for (const auto& q : s.points) {
        p.push_back(q.p_l);
        kinds[to_string(q.kind) + (q.object_id >= Scene::kMovingIdBase ? " (moving)" : "")] += 1.0;
      }
      kind_points += static_cast<double>(s.points.size());
      if (!a.write_dir.empty()) {
        char name[40];
        std::snprintf(name, sizeof name, "/scan_%06d.pcd", k);
        write_pcd_binary(a.write_dir + name, s.to_pcd_points());
      }
      char label[64];
      std::snprintf(label, sizeof label, "scan %d (t %.1f s)", k, s.t_start_s);
      scans.push_back({label, lidar_scan_figures(p, fo)});
    }
    source = sc.name + " seed " + std::to_string(sc.seed) + " " + sc.lidar.model.name;
  }
  std::vector<LidarScanFigures> all;
  for (const auto& s : scans) all.push_back(s.f);
  const LidarFigureSummary m = summarize(all);
  if (a.json) {
    std::printf("{\"source\": \"%s\", \"scans\": %d, \"points_mean\": %.1f, \"ground_share_mean\": %.4f, "
                "\"ground_share_min\": %.4f, \"ground_share_max\": %.4f, \"range_p50_mean_m\": %.3f, "
                "\"range_p90_mean_m\": %.3f, \"range_p90_min_m\": %.3f, \"range_p90_max_m\": %.3f, \"per_scan\": [",
                source.c_str(), m.scans, m.points_mean, m.ground_share_mean, m.ground_share_min, m.ground_share_max,
                m.range_p50_mean_m, m.range_p90_mean_m, m.range_p90_min_m, m.range_p90_max_m);
    for (size_t i = 0; i < scans.size(); ++i)
      std::printf("%s{\"scan\": \"%s\", \"points\": %d, \"ground_share\": %.4f, \"ground_band_z_m\": %.3f, "
                  "\"range_p50_m\": %.3f, \"range_p90_m\": %.3f}",
                  i ? ", " : "", scans[i].label.c_str(), scans[i].f.points, scans[i].f.ground_share,
                  scans[i].f.ground_band_z_m, scans[i].f.range_p50_m, scans[i].f.range_p90_m);
    std::printf("]}\n");
    return 0;
  }
  std::printf("%s: %d scans (ground: densest %.2f m height band within %.0f m)\n", source.c_str(), m.scans,
              fo.ground_band_m, fo.ground_radius_m);
  if (a.per_scan)
    for (const auto& s : scans)
      std::printf("  %-28s %7d points, ground %5.1f %% (band at z %.2f m), range p50 %.1f m, p90 %.1f m\n",
                  s.label.c_str(), s.f.points, 100.0 * s.f.ground_share, s.f.ground_band_z_m, s.f.range_p50_m,
                  s.f.range_p90_m);
  std::printf("  mean: %.0f points/scan, ground %.1f %% (%.1f-%.1f), range p50 %.1f m, p90 %.1f m (%.1f-%.1f)\n",
              m.points_mean, 100.0 * m.ground_share_mean, 100.0 * m.ground_share_min, 100.0 * m.ground_share_max,
              m.range_p50_mean_m, m.range_p90_mean_m, m.range_p90_min_m, m.range_p90_max_m);
  if (!source_note.empty()) std::printf("  scene: + %s\n", source_note.c_str());
  if (kind_points > 0.0) {
    std::printf("  points by surface (truth):");
    for (const auto& [k, n] : kinds) std::printf(" %s %.1f %%,", k.c_str(), 100.0 * n / kind_points);
    std::printf("\n");
  }
  return 0;
}

}  // namespace

Action add_lidarstats_command(CLI::App& app) {
  auto a = std::make_shared<LidarStatsArgs>();
  auto* cmd = app.add_subcommand(
      "lidarstats", "LiDAR realism figures (ground share, range p50/p90, points per scan) of PCD scans or a simulated scenario");
  cmd->add_option("--pcd", a->pcds, "PCD scan(s) (ASCII or binary), sensor frame z up (repeatable)");
  cmd->add_option("--scenario", a->scenario, "Simulate scans of this scenario in memory instead (file or shipped name)");
  cmd->add_option("--seed", a->seed, "Master seed of the scenario")->check(CLI::NonNegativeNumber);
  cmd->add_option("--set", a->sets, "Override a scenario key: --set lidar.model=hdl32e (repeatable)");
  cmd->add_option("--from-s", a->from_s, "First sampled scan [s since the drive start] (default 6)");
  cmd->add_option("--every-s", a->every_s, "Sampling interval of the scans [s] (default 6)");
  cmd->add_option("--band-m", a->band_m, "Ground band width [m] (default 0.3)");
  cmd->add_option("--radius-m", a->radius_m, "Horizontal radius of the ground search [m] (default 15)");
  cmd->add_option("--write-pcd", a->write_dir, "Also write the sampled simulated scans as DIR/scan_NNNNNN.pcd (DIR must exist)");
  cmd->add_flag("--per-scan", a->per_scan, "Print every scan's figures");
  cmd->add_flag("--json", a->json, "Print one JSON object");
  return [a]() { return run_lidarstats(*a); };
}

}  // namespace gilnav::cli
