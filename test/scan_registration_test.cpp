// Scan-to-scan registration (lidar/scan_registration.hpp) on the shared real pairs, and the
// `gilnav register` command line (JSON output, --init, bad files).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "gilnav/core/rotation.hpp"
#include "gilnav/io/lidar_sweep.hpp"
#include "gilnav/lidar/scan_registration.hpp"
#include "test_util.hpp"

using namespace gilnav;
namespace fs = std::filesystem;

namespace {

const std::string kKitti = std::string(GILNAV_SHARED_DATA) + "/kitti00-pair-94-95";
const std::string kSmall = std::string(GILNAV_SHARED_DATA) + "/small-gicp-pair";

Eigen::Matrix4d row34(std::istream& in) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) in >> T(r, c);
  return T;
}

// SOURCE.md: T_velo = Tr^-1 (T_94^-1 T_95) Tr = T_94_95 in the Velodyne frame (target 94, source 95).
Eigen::Matrix4d kitti_T_94_95() {
  std::ifstream poses(kKitti + "/poses_00_gt.txt"), calib(kKitti + "/calib_00.txt");
  std::string line;
  Eigen::Matrix4d T94, T95, Tr;
  for (int k = 0; std::getline(poses, line); ++k) {
    std::istringstream ss(line);
    if (k == 94) T94 = row34(ss);
    if (k == 95) T95 = row34(ss);
  }
  while (std::getline(calib, line))
    if (line.rfind("Tr:", 0) == 0) {
      std::istringstream ss(line.substr(3));
      Tr = row34(ss);
    }
  return Tr.inverse() * T94.inverse() * T95 * Tr;
}

void errors(const Eigen::Matrix4d& T, const Eigen::Matrix4d& ref, double* m, double* deg) {
  const Eigen::Matrix4d D = ref.inverse() * T;
  *m = D.topRightCorner<3, 1>().norm();
  *deg = Eigen::AngleAxisd(Eigen::Matrix3d(D.topLeftCorner<3, 3>())).angle() * 180.0 / M_PI;
}

bool have_kitti() { return fs::exists(kKitti + "/velodyne/000094.bin"); }

}  // namespace

TEST(ScanRegistration, KittiPairBothDirectionsAndPerturbedStarts) {
  if (!have_kitti()) GTEST_SKIP() << "shared data absent: " << kKitti;
  const auto a = read_point_cloud(kKitti + "/velodyne/000094.bin").points;
  const auto b = read_point_cloud(kKitti + "/velodyne/000095.bin").points;
  const Eigen::Matrix4d gt = kitti_T_94_95();
  const Eigen::Vector3d t_gt = gt.topRightCorner<3, 1>();
  EXPECT_NEAR(t_gt.norm(), 0.475, 0.001);  // SOURCE.md
  double m, deg;
  // Measured: 8.1 mm / 0.024 deg (94 <- 95), 12.6 mm / 0.020 deg (95 <- 94).
  RegistrationResult r = register_scans(b, a, Eigen::Matrix4d::Identity());
  ASSERT_TRUE(r.converged) << r.message;
  errors(r.T_target_source, gt, &m, &deg);
  EXPECT_LT(m, 0.012);
  EXPECT_LT(deg, 0.035);
  EXPECT_GT(r.inliers, 1000);
  // Covariance: symmetric positive definite, translation sigma in the mm..cm range.
  EXPECT_LT((r.covariance - r.covariance.transpose()).norm(), 1e-12);
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat6>(r.covariance).eigenvalues()(0), 0.0);
  EXPECT_LT(std::sqrt(r.covariance(3, 3)), 0.01);
  r = register_scans(a, b, Eigen::Matrix4d::Identity());
  ASSERT_TRUE(r.converged) << r.message;
  errors(r.T_target_source, gt.inverse(), &m, &deg);
  EXPECT_LT(m, 0.016);
  EXPECT_LT(deg, 0.03);
  // Starts 1-1.8 m and 3-5 deg away converge to the same answer.
  const struct {
    Eigen::Vector3d axis;
    double deg, x, y, z;
  } starts[] = {{{0, 0, 1}, 5, 1.0, 0.5, 0.2}, {{1, 1, 1}, 3, -0.5, 0.8, -0.3}, {{0, 1, 0.3}, -4, 1.5, -1.0, 0.0}};
  for (const auto& s : starts) {
    Eigen::Matrix4d init = Eigen::Matrix4d::Identity();
    init.topLeftCorner<3, 3>() = Eigen::AngleAxisd(s.deg * M_PI / 180, s.axis.normalized()).toRotationMatrix();
    init.topRightCorner<3, 1>() = Eigen::Vector3d(s.x, s.y, s.z);
    r = register_scans(b, a, init);
    EXPECT_TRUE(r.converged) << r.message;
    errors(r.T_target_source, gt, &m, &deg);
    EXPECT_LT(m, 0.012) << s.deg;
    EXPECT_LT(deg, 0.035) << s.deg;
  }
}

TEST(ScanRegistration, SmallGicpPair) {
  if (!fs::exists(kSmall + "/source.ply")) GTEST_SKIP() << "shared data absent: " << kSmall;
  const auto src = read_point_cloud(kSmall + "/source.ply").points;
  const auto tgt = read_point_cloud(kSmall + "/target.ply").points;
  Eigen::Matrix4d ref;
  std::ifstream f(kSmall + "/T_target_source.txt");
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) f >> ref(r, c);
  double m, deg;
  const RegistrationResult r = register_scans(src, tgt, Eigen::Matrix4d::Identity());
  ASSERT_TRUE(r.converged) << r.message;
  errors(r.T_target_source, ref, &m, &deg);
  // Measured 17.5 mm / 0.39 deg against the file; PCL's GICP (0.5 m voxels) lands 16.7 mm / 0.44 deg
  // from it too (bench/lidar_bench.cpp), and small_gicp's own tests allow 0.2 m / 2.5 deg: the file is
  // a coarse reference in rotation.
  EXPECT_LT(m, 0.025);
  EXPECT_LT(deg, 0.45);
  // The reverse registration is the inverse (to 1 cm / 0.05 deg).
  const RegistrationResult back = register_scans(tgt, src, Eigen::Matrix4d::Identity());
  ASSERT_TRUE(back.converged) << back.message;
  errors(back.T_target_source, r.T_target_source.inverse(), &m, &deg);
  EXPECT_LT(m, 0.01);
  EXPECT_LT(deg, 0.05);
}

TEST(ScanRegistration, TooFewPointsIsNotConvergedWithAMessage) {
  std::vector<PointXYZIRT> few(10);
  for (int i = 0; i < 10; ++i) few[i].x = 5.0f + static_cast<float>(i);
  const RegistrationResult r = register_scans(few, few, Eigen::Matrix4d::Identity());
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.message.find("too few"), std::string::npos) << r.message;
  EXPECT_FALSE(register_scans({}, {}, Eigen::Matrix4d::Identity()).converged);
  // A single plane: degenerate (translation along the plane unobservable).
  std::vector<PointXYZIRT> plane;
  for (int i = -40; i <= 40; ++i)
    for (int j = -40; j <= 40; ++j) {
      PointXYZIRT p;
      p.x = 0.5f * i;
      p.y = 0.5f * j;
      p.z = -1.8f;
      plane.push_back(p);
    }
  const RegistrationResult d = register_scans(plane, plane, Eigen::Matrix4d::Identity());
  EXPECT_FALSE(d.converged);
  EXPECT_NE(d.message.find("degenerate"), std::string::npos) << d.message;
}

TEST(RegisterCli, JsonOutputAndErrors) {
  const std::string cli = GILNAV_CLI;
  const auto d = test::temp_dir("register_cli");
  // Bad files: a clear message and a non-zero exit, no crash.
  const std::string bad = test::write_file(d / "bad.bin", "12345");
  auto r = test::run(cli + " register --source " + bad + " --target " + bad);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("bad.bin"), std::string::npos) << r.out;
  r = test::run(cli + " register --source " + (d / "none.pcd").string() + " --target " + bad);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("none.pcd"), std::string::npos) << r.out;
  const std::string init_bad = test::write_file(d / "init.txt", "1 0 0 0\n0 1 0 0\n0 0 1\n");
  r = test::run(cli + " register --source " + bad + " --target " + bad + " --init " + init_bad);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("init.txt"), std::string::npos) << r.out;
  if (!have_kitti()) GTEST_SKIP() << "shared data absent: " << kKitti;
  // --init as 12 numbers (3x4), commas and a comment.
  const std::string init = test::write_file(d / "init12.txt", "# start\n1,0,0,0.3\n0,1,0,0\n0,0,1,0\n");
  r = test::run(cli + " register --target " + kKitti + "/velodyne/000094.bin --source " + kKitti + "/velodyne/000095.bin --init " +
                init + " --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j.at("T_target_source").size(), 4u);
  ASSERT_EQ(j.at("covariance").size(), 6u);
  Eigen::Matrix4d T;
  for (int i = 0; i < 4; ++i) {
    ASSERT_EQ(j["T_target_source"][i].size(), 4u);
    ASSERT_EQ(j["covariance"][i].size(), 6u);
    for (int c = 0; c < 4; ++c) T(i, c) = j["T_target_source"][i][c].get<double>();
  }
  EXPECT_GT(j.at("iterations").get<int>(), 0);
  EXPECT_GT(j.at("inliers").get<int>(), 1000);
  double m, deg;
  errors(T, kitti_T_94_95(), &m, &deg);
  EXPECT_LT(m, 0.012);
  EXPECT_LT(deg, 0.035);
  // Text output names the matrix.
  r = test::run(cli + " register --target " + kKitti + "/velodyne/000094.bin --source " + kKitti + "/velodyne/000095.bin");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("T_target_source"), std::string::npos);
}
