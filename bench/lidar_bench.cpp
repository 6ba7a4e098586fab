// Speed of the LiDAR front end (issue 10):
// - scan-to-scan registration (`gilnav register`, lidar/scan_registration.hpp) against PCL's
//   GeneralizedIterativeClosestPoint with a 0.5 m VoxelGrid on both clouds (the baseline, PCL only in
//   this file), on the KITTI 00 pair 94/95 and the small_gicp pair; each reports its error against the
//   reference as counters (err_m, err_deg), GICP also its difference from gilnav's answer (vs_gilnav_*). Timed: downsampling + search structures + alignment (files
//   read once outside the loop).
// - per-frame cost for the EKF: extract_features, FeatureFrame::build and matching every feature of the
//   next sweep (line and plane) on simulated VLP-16 and HDL-32E sweeps, and on KITTI 94/95 (HDL-64E).
// - the kd-tree (KdTree3) against PCL's KdTreeFLANN: build + 5-nearest queries.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <map>
#include <pcl/filters/voxel_grid.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <sstream>

#include "gilnav/io/lidar_sweep.hpp"
#include "gilnav/lidar/feature_frame.hpp"
#include "gilnav/lidar/kd_tree.hpp"
#include "gilnav/lidar/scan_registration.hpp"
#include "gilnav/lidar/sweep_preparation.hpp"
#include "gilnav/sim/lidar_sim.hpp"

using namespace gilnav;

namespace {

const std::string kData = GILNAV_SHARED_DATA;

Eigen::Matrix4d row34(const std::vector<double>& v) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) T(r, c) = v[4 * r + c];
  return T;
}

struct Pair {
  bool ok = false;
  LidarSweep source, target;
  Eigen::Matrix4d T_ref = Eigen::Matrix4d::Identity();  // T_target_source
};

const Pair& kitti() {
  static const Pair p = [] {
    Pair q;
    const std::string d = kData + "/kitti00-pair-94-95/";
    std::ifstream poses(d + "poses_00_gt.txt"), calib(d + "calib_00.txt");
    if (!poses || !calib) return q;
    std::vector<std::vector<double>> rows;
    std::string line;
    while (std::getline(poses, line)) {
      std::istringstream ss(line);
      std::vector<double> v(12);
      for (auto& x : v) ss >> x;
      rows.push_back(v);
    }
    Eigen::Matrix4d Tr = Eigen::Matrix4d::Identity();
    while (std::getline(calib, line))
      if (line.rfind("Tr:", 0) == 0) {
        std::istringstream ss(line.substr(3));
        std::vector<double> v(12);
        for (auto& x : v) ss >> x;
        Tr = row34(v);
      }
    q.T_ref = Tr.inverse() * row34(rows[94]).inverse() * row34(rows[95]) * Tr;
    q.target = read_point_cloud(d + "velodyne/000094.bin");
    q.source = read_point_cloud(d + "velodyne/000095.bin");
    q.ok = true;
    return q;
  }();
  return p;
}

const Pair& small_gicp() {
  static const Pair p = [] {
    Pair q;
    const std::string d = kData + "/small-gicp-pair/";
    std::ifstream f(d + "T_target_source.txt");
    if (!f) return q;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) f >> q.T_ref(r, c);
    q.target = read_point_cloud(d + "target.ply");
    q.source = read_point_cloud(d + "source.ply");
    q.ok = true;
    return q;
  }();
  return p;
}

void errors(const Eigen::Matrix4d& T, const Eigen::Matrix4d& ref, benchmark::State& state) {
  const Eigen::Matrix4d D = ref.inverse() * T;
  state.counters["err_m"] = D.topRightCorner<3, 1>().norm();
  state.counters["err_deg"] = Eigen::AngleAxisd(Eigen::Matrix3d(D.topLeftCorner<3, 3>())).angle() * 180.0 / M_PI;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr to_pcl(const LidarSweep& s) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr c(new pcl::PointCloud<pcl::PointXYZ>);
  c->reserve(s.points.size());
  for (const auto& p : s.points) c->push_back(pcl::PointXYZ(p.x, p.y, p.z));
  return c;
}

void run_gilnav(const Pair& p, benchmark::State& state) {
  if (!p.ok) {
    state.SkipWithError("shared data absent");
    return;
  }
  RegistrationResult r;
  for (auto _ : state) {
    r = register_scans(p.source.points, p.target.points, Eigen::Matrix4d::Identity());
    benchmark::DoNotOptimize(r.T_target_source.data());
  }
  errors(r.T_target_source, p.T_ref, state);
  state.counters["iterations"] = r.iterations;
}

void run_pcl_gicp(const Pair& p, benchmark::State& state) {
  if (!p.ok) {
    state.SkipWithError("shared data absent");
    return;
  }
  const auto src = to_pcl(p.source), tgt = to_pcl(p.target);
  Eigen::Matrix4f T = Eigen::Matrix4f::Identity();
  for (auto _ : state) {
    pcl::PointCloud<pcl::PointXYZ>::Ptr s(new pcl::PointCloud<pcl::PointXYZ>), t(new pcl::PointCloud<pcl::PointXYZ>);
    pcl::VoxelGrid<pcl::PointXYZ> vg;
    vg.setLeafSize(0.5f, 0.5f, 0.5f);
    vg.setInputCloud(src);
    vg.filter(*s);
    vg.setInputCloud(tgt);
    vg.filter(*t);
    pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> gicp;
    gicp.setInputSource(s);
    gicp.setInputTarget(t);
    pcl::PointCloud<pcl::PointXYZ> aligned;
    gicp.align(aligned);
    T = gicp.getFinalTransformation();
    benchmark::DoNotOptimize(T.data());
  }
  errors(T.cast<double>(), p.T_ref, state);
  // Against gilnav's own answer (is the reference or one of the two methods off?).
  const Eigen::Matrix4d ours = register_scans(p.source.points, p.target.points, Eigen::Matrix4d::Identity()).T_target_source;
  const Eigen::Matrix4d D = ours.inverse() * T.cast<double>();
  state.counters["vs_gilnav_m"] = D.topRightCorner<3, 1>().norm();
  state.counters["vs_gilnav_deg"] = Eigen::AngleAxisd(Eigen::Matrix3d(D.topLeftCorner<3, 3>())).angle() * 180.0 / M_PI;
}

void BM_RegisterKitti94_95(benchmark::State& state) { run_gilnav(kitti(), state); }
void BM_PclGicpVoxel05Kitti94_95(benchmark::State& state) { run_pcl_gicp(kitti(), state); }
void BM_RegisterSmallGicpPair(benchmark::State& state) { run_gilnav(small_gicp(), state); }
void BM_PclGicpVoxel05SmallGicpPair(benchmark::State& state) { run_pcl_gicp(small_gicp(), state); }
BENCHMARK(BM_RegisterKitti94_95)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PclGicpVoxel05Kitti94_95)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RegisterSmallGicpPair)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PclGicpVoxel05SmallGicpPair)->Unit(benchmark::kMillisecond);

// Two consecutive simulated sweeps (de-skewed with the true motion) of the default city.
struct SimSweeps {
  std::vector<PointXYZIRT> a, b;
  int rings = 0;
  Eigen::Matrix4d T_a_b = Eigen::Matrix4d::Identity();  // LiDAR at b's reference time in a's
};

const SimSweeps& sim_sweeps(bool hdl32) {
  static std::map<bool, SimSweeps> cache;
  auto it = cache.find(hdl32);
  if (it != cache.end()) return it->second;
  TrajectoryGenerator traj{demo_trajectory_options()};
  SceneOptions so;
  so.seed = 11;
  const Scene scene = generate_scene(demo_trajectory_options().waypoints_en_m, so, traj.road_centre_line());
  LidarOptions lo;
  lo.model = hdl32 ? hdl32e_model() : vlp16_model();
  const LidarSimulator sim(scene, traj, lo);
  SimSweeps s;
  s.rings = static_cast<int>(lo.model.elevation_deg.size());
  int k0 = 0;
  while (traj.sample(k0 * 0.1).speed_m_s < 9.99) ++k0;
  auto to_sweep = [&](int k) {
    const LidarScan sc = sim.scan(k);
    std::vector<PointXYZIRT> pts = sc.to_pcd_points();
    // Reference: the sweep end; motion from the simulator's poses.
    const double t_ref = sc.t_start_s + 1.0 / lo.model.rotation_hz;
    const SensorPose ref = sim.pose(t_ref);
    SweepMotion m;
    for (int j = 0; j <= 10; ++j) {
      const double t = j * 0.01;
      const SensorPose pz = sim.pose(sc.t_start_s + t);
      m.t_s.push_back(t);
      m.R_ref_l.push_back(ref.R_enu0_l.transpose() * pz.R_enu0_l);
      m.p_ref_l.push_back(ref.R_enu0_l.transpose() * (pz.p_enu0_l - ref.p_enu0_l));
    }
    deskew(pts, m);
    return pts;
  };
  s.a = to_sweep(k0);
  s.b = to_sweep(k0 + 1);
  const SensorPose pa = sim.pose((k0 + 1) * 0.1), pb = sim.pose((k0 + 2) * 0.1);
  s.T_a_b.topLeftCorner<3, 3>() = pa.R_enu0_l.transpose() * pb.R_enu0_l;
  s.T_a_b.topRightCorner<3, 1>() = pa.R_enu0_l.transpose() * (pb.p_enu0_l - pa.p_enu0_l);
  return cache.emplace(hdl32, std::move(s)).first->second;
}

void bench_extract(const std::vector<PointXYZIRT>& pts, int rings, benchmark::State& state) {
  FeatureCloud fc;
  const FeatureOptions opt;
  for (auto _ : state) {
    extract_features(pts, rings, opt, &fc);
    benchmark::DoNotOptimize(fc.planes.data());
  }
  state.counters["points"] = static_cast<double>(pts.size());
  state.counters["edges"] = static_cast<double>(fc.edges.size());
  state.counters["planes"] = static_cast<double>(fc.planes.size());
  state.counters["edges_dense"] = static_cast<double>(fc.edges_dense.size());
  state.counters["planes_dense"] = static_cast<double>(fc.planes_dense.size());
}

// FeatureFrame::build of sweep a, then every feature of sweep b, carried into a with the true relative
// pose T_a_b (as the EKF carries them with its prediction), matched in it.
void bench_build_match(const std::vector<PointXYZIRT>& a, const std::vector<PointXYZIRT>& b, int rings,
                       const Eigen::Matrix4d& T_a_b, benchmark::State& state) {
  FeatureCloud fa, fb;
  const FeatureOptions fo;
  extract_features(a, rings, fo, &fa);
  extract_features(b, rings, fo, &fb);
  for (auto& x : fb.edges) x = T_a_b.topLeftCorner<3, 3>() * x + T_a_b.topRightCorner<3, 1>();
  for (auto& x : fb.planes) x = T_a_b.topLeftCorner<3, 3>() * x + T_a_b.topRightCorner<3, 1>();
  FeatureFrame frame;
  const MatchOptions mo;
  int lines = 0, planes = 0;
  for (auto _ : state) {
    frame.build(fa);
    lines = planes = 0;
    LineFeature l;
    PlaneFeature p;
    for (const auto& x : fb.edges) lines += frame.match_line(x, mo, &l);
    for (const auto& x : fb.planes) planes += frame.match_plane(x, mo, &p);
    benchmark::DoNotOptimize(lines + planes);
  }
  state.counters["edges"] = static_cast<double>(fb.edges.size());
  state.counters["features"] = static_cast<double>(fb.edges.size() + fb.planes.size());
  state.counters["lines"] = lines;
  state.counters["planes"] = planes;
}

void BM_FeatureFrameBuildVlp16(benchmark::State& state) {
  const auto& s = sim_sweeps(false);
  FeatureCloud fa;
  extract_features(s.a, s.rings, FeatureOptions(), &fa);
  FeatureFrame frame;
  for (auto _ : state) frame.build(fa);
  state.counters["tree_points"] = static_cast<double>(fa.edges_dense.size() + fa.planes_dense.size());
}
BENCHMARK(BM_FeatureFrameBuildVlp16)->Unit(benchmark::kMillisecond);

void BM_ExtractFeaturesVlp16(benchmark::State& state) {
  const auto& s = sim_sweeps(false);
  bench_extract(s.a, s.rings, state);
}
void BM_ExtractFeaturesHdl32e(benchmark::State& state) {
  const auto& s = sim_sweeps(true);
  bench_extract(s.a, s.rings, state);
}
void BM_FeatureFrameBuildMatchVlp16(benchmark::State& state) {
  const auto& s = sim_sweeps(false);
  bench_build_match(s.a, s.b, s.rings, s.T_a_b, state);
}
void BM_FeatureFrameBuildMatchHdl32e(benchmark::State& state) {
  const auto& s = sim_sweeps(true);
  bench_build_match(s.a, s.b, s.rings, s.T_a_b, state);
}
BENCHMARK(BM_ExtractFeaturesVlp16)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ExtractFeaturesHdl32e)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FeatureFrameBuildMatchVlp16)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FeatureFrameBuildMatchHdl32e)->Unit(benchmark::kMillisecond);

struct KittiRings {
  std::vector<PointXYZIRT> a, b;
  int rings = 0;
};
const KittiRings& kitti_rings() {
  static const KittiRings k = [] {
    KittiRings r;
    if (!kitti().ok) return r;
    LidarSweep a = kitti().target, b = kitti().source;
    r.rings = complete_ring_and_time(a, LidarGeometry{});
    complete_ring_and_time(b, LidarGeometry{});
    r.a = a.points;
    r.b = b.points;
    return r;
  }();
  return k;
}
void BM_ExtractFeaturesKittiHdl64(benchmark::State& state) {
  if (!kitti().ok) return state.SkipWithError("shared data absent");
  bench_extract(kitti_rings().a, kitti_rings().rings, state);
  state.counters["rings"] = kitti_rings().rings;
}
void BM_FeatureFrameBuildMatchKittiHdl64(benchmark::State& state) {
  if (!kitti().ok) return state.SkipWithError("shared data absent");
  bench_build_match(kitti_rings().a, kitti_rings().b, kitti_rings().rings, kitti().T_ref, state);
}
BENCHMARK(BM_ExtractFeaturesKittiHdl64)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FeatureFrameBuildMatchKittiHdl64)->Unit(benchmark::kMillisecond);

// kd-trees on the KITTI 94 target voxel grid (0.5 m): build + 5-NN of every source voxel point.
void BM_KdTree3BuildKnn5(benchmark::State& state) {
  if (!kitti().ok) return state.SkipWithError("shared data absent");
  const auto t = voxel_downsample(kitti().target.points, 0.5, 2.0, 150.0);
  const auto s = voxel_downsample(kitti().source.points, 0.5, 2.0, 150.0);
  KdTree3 tree;
  int idx[5];
  float d2[5];
  for (auto _ : state) {
    tree.build(t);
    long n = 0;
    for (const auto& q : s) n += tree.knn(q.cast<float>(), 5, 1.0f, idx, d2);
    benchmark::DoNotOptimize(n);
  }
  state.counters["points"] = static_cast<double>(t.size());
  state.counters["queries"] = static_cast<double>(s.size());
}
void BM_PclKdTreeFlannBuildKnn5(benchmark::State& state) {
  if (!kitti().ok) return state.SkipWithError("shared data absent");
  const auto t = voxel_downsample(kitti().target.points, 0.5, 2.0, 150.0);
  const auto s = voxel_downsample(kitti().source.points, 0.5, 2.0, 150.0);
  pcl::PointCloud<pcl::PointXYZ>::Ptr c(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& p : t) c->push_back(pcl::PointXYZ(float(p.x()), float(p.y()), float(p.z())));
  std::vector<int> idx(5);
  std::vector<float> d2(5);
  for (auto _ : state) {
    pcl::KdTreeFLANN<pcl::PointXYZ> tree;
    tree.setInputCloud(c);
    long n = 0;
    for (const auto& q : s) {
      const int k = tree.nearestKSearch(pcl::PointXYZ(float(q.x()), float(q.y()), float(q.z())), 5, idx, d2);
      for (int i = 0; i < k; ++i) n += d2[i] < 1.0f;
    }
    benchmark::DoNotOptimize(n);
  }
  state.counters["points"] = static_cast<double>(t.size());
}
BENCHMARK(BM_KdTree3BuildKnn5)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PclKdTreeFlannBuildKnn5)->Unit(benchmark::kMillisecond);

}  // namespace
