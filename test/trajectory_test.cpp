#include <gtest/gtest.h>

#include <cerrno>
#include <cstring>
#include <functional>
#include <sstream>

#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/io/trajectory.hpp"
#include "test_util.hpp"

using namespace gilnav;
using namespace gilnav::test;

namespace {

Trajectory circle(int n) {
  Trajectory t;
  const Geodetic g0{22.3 * kDegToRad, 114.17 * kDegToRad, 5.0};
  const Eigen::Vector3d o = ecef_from_geodetic(g0);
  const Eigen::Matrix3d R_ecef_enu = R_enu_ecef(g0.lat, g0.lon).transpose();
  for (int i = 0; i < n; ++i) {
    const double a = 0.01 * i, r = 200.0;
    TrajectoryEpoch e;
    e.t = GpsTime::from_week_tow(2158, 95593.0 + i * 0.5);
    e.p_ecef = o + R_ecef_enu * Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0.1 * i);
    e.v_ecef = R_ecef_enu * Eigen::Vector3d(-r * std::sin(a) * 0.02, r * std::cos(a) * 0.02, 0.2);
    e.attitude = Euler{0.01, -0.02, std::fmod(1.0 + a, 2 * kPi)};
    e.sd_enu = Eigen::Vector3d(0.1, 0.2, 0.3);
    e.status = SolutionStatus::Ppp;
    e.num_sats = 12;
    t.epochs.push_back(e);
  }
  return t;
}

std::string error_reading(const std::string& path) {
  try {
    read_trajectory(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(TrajectoryIo, CsvRoundTrip) {
  const auto d = temp_dir("csv");
  const Trajectory t = circle(50);
  const std::string p = (d / "trajectory.csv").string();
  write_trajectory_csv(p, t);
  const std::string text = read_file(p);
  EXPECT_EQ(text.rfind("week,tow,x_ecef,y_ecef,z_ecef,lat_deg,lon_deg,h_m,vx_ecef,vy_ecef,vz_ecef,roll_deg,pitch_deg,heading_deg,sd_e,sd_n,sd_u,status,num_sats\n", 0), 0u);
  const Trajectory b = read_trajectory(p);
  ASSERT_EQ(b.epochs.size(), t.epochs.size());
  for (size_t i = 0; i < t.epochs.size(); ++i) {
    EXPECT_NEAR(b.epochs[i].t - t.epochs[i].t, 0.0, 1e-6);
    EXPECT_LT((b.epochs[i].p_ecef - t.epochs[i].p_ecef).norm(), 1e-4);
    EXPECT_LT((*b.epochs[i].v_ecef - *t.epochs[i].v_ecef).norm(), 1e-4);
    EXPECT_NEAR(b.epochs[i].attitude->heading, t.epochs[i].attitude->heading, 1e-6);
    EXPECT_NEAR(b.epochs[i].sd_enu->z(), 0.3, 1e-9);
    EXPECT_EQ(b.epochs[i].status, SolutionStatus::Ppp);
    EXPECT_EQ(b.epochs[i].num_sats, 12);
  }
}

TEST(TrajectoryIo, TumRoundTripKeepsPoseAndWritesOrigin) {
  const auto d = temp_dir("tum");
  const Trajectory t = circle(30);
  const std::string p = (d / "trajectory.tum").string();
  write_trajectory_tum(p, t);
  EXPECT_NE(read_file(p).find("# origin_ecef"), std::string::npos);
  const Trajectory b = read_trajectory(p);
  ASSERT_EQ(b.epochs.size(), t.epochs.size());
  for (size_t i = 0; i < t.epochs.size(); ++i) {
    EXPECT_LT((b.epochs[i].p_ecef - t.epochs[i].p_ecef).norm(), 2e-4);
    EXPECT_NEAR(b.epochs[i].attitude->roll, t.epochs[i].attitude->roll, 1e-7);
    EXPECT_NEAR(b.epochs[i].attitude->pitch, t.epochs[i].attitude->pitch, 1e-7);
    EXPECT_NEAR(b.epochs[i].attitude->heading, t.epochs[i].attitude->heading, 1e-7);
  }
  // Absolute GPST seconds: week 2158 * 604800 + tow.
  EXPECT_NEAR(b.epochs[0].t.to_double(), 2158.0 * 604800 + 95593.0, 1e-6);
  // First pose at the origin with identity-like position.
  const std::string kitti = (d / "kitti.txt").string(), times = (d / "times.txt").string();
  write_trajectory_kitti(kitti, times, t);
  const std::string k = read_file(kitti);
  EXPECT_EQ(std::count(k.begin(), k.end(), '\n'), 30);
  // Heading 1 rad in NED -> body x in ENU = (sin h, cos h, 0): first row/col of R.
  std::istringstream ks(k);
  double m[12];
  for (double& v : m) ks >> v;
  EXPECT_NEAR(m[0], std::sin(1.0) * std::cos(-0.02), 1e-3);
  EXPECT_NEAR(m[4], std::cos(1.0) * std::cos(-0.02), 1e-3);
  EXPECT_NEAR(m[3], 0.0, 1e-4);
}

TEST(TrajectoryIo, TumWithoutOriginIsRejected) {
  const auto d = temp_dir("tum_noorigin");
  const std::string p = write_file(d / "x.tum", "# TUM\n1.0 0 0 0 0 0 0 1\n");
  EXPECT_NE(error_reading(p).find("origin_ecef"), std::string::npos);
}

TEST(TrajectoryIo, RtklibPosXyzAndLlh) {
  const auto d = temp_dir("pos");
  const std::string xyz = write_file(d / "a.pos",
                                     "% program   : RTKLIB ver.2.4.3\n"
                                     "%  GPST              x-ecef(m)      y-ecef(m)      z-ecef(m)   Q  ns   sdx(m)   sdy(m)   sdz(m)  sdxy(m)  sdyz(m)  sdzx(m) age(s)  ratio\n"
                                     "2111 345600.000   3582105.1420    532590.2571   5232754.6545   6  16   1.4902   0.9221   2.1591  -0.2416   0.4744   1.1063   0.00    0.0\n"
                                     "2111 345630.000   3582105.1052    532590.2380   5232754.7387   6  16   1.0658   0.6499   1.4572  -0.1514   0.3179   0.8046   0.00    0.0\n");
  const Trajectory a = read_trajectory(xyz);
  ASSERT_EQ(a.epochs.size(), 2u);
  EXPECT_EQ(a.epochs[1].t, GpsTime::from_week_tow(2111, 345630.0));
  EXPECT_DOUBLE_EQ(a.epochs[0].p_ecef.x(), 3582105.1420);
  EXPECT_EQ(a.epochs[0].status, SolutionStatus::Ppp);
  EXPECT_EQ(a.epochs[0].num_sats, 16);
  ASSERT_TRUE(a.epochs[0].sd_enu.has_value());
  // Total variance is invariant under rotation.
  EXPECT_NEAR(a.epochs[0].sd_enu->squaredNorm(), 1.4902 * 1.4902 + 0.9221 * 0.9221 + 2.1591 * 2.1591, 1e-6);

  const std::string llh = write_file(d / "b.pos",
                                     "%  GPST                  latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   sde(m)   sdu(m)  sdne(m)  sdeu(m)  sdun(m) age(s)  ratio\n"
                                     "2020/06/25 00:00:30.000   55.485300000    8.457700000    60.0000   5   9   0.5000   0.4000   1.2000   0.0000   0.0000   0.0000   0.00    0.0\n");
  const Trajectory b = read_trajectory(llh);
  ASSERT_EQ(b.epochs.size(), 1u);
  EXPECT_EQ(b.epochs[0].t, GpsTime::from_week_tow(2111, 345630.0));
  const Geodetic g = geodetic_from_ecef(b.epochs[0].p_ecef);
  EXPECT_NEAR(g.lat * kRadToDeg, 55.4853, 1e-9);
  EXPECT_NEAR(g.h, 60.0, 1e-6);
  EXPECT_NEAR(b.epochs[0].sd_enu->x(), 0.4, 1e-12);  // sde
  EXPECT_NEAR(b.epochs[0].sd_enu->y(), 0.5, 1e-12);  // sdn
  // UTC time system: 18 s are added.
  const std::string utc = write_file(d / "c.pos",
                                     "%  UTC                   latitude(deg) longitude(deg)  height(m)   Q  ns\n"
                                     "2020/06/25 00:00:12.000   55.485300000    8.457700000    60.0000   5   9\n");
  EXPECT_EQ(read_trajectory(utc).epochs[0].t, GpsTime::from_week_tow(2111, 345630.0));
}

TEST(TrajectoryIo, BadInputNamesFileAndLine) {
  const auto d = temp_dir("bad");
  const std::string hdr = "week,tow,x_ecef,y_ecef,z_ecef,status,num_sats\n";
  const std::string malformed = write_file(d / "m.csv", hdr + "2111,1.0,1,2,3,6,9\n2111,2.0,1,abc,3,6,9\n");
  std::string msg = error_reading(malformed);
  EXPECT_NE(msg.find("m.csv:3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("y_ecef"), std::string::npos) << msg;
  const std::string short_line = write_file(d / "s.csv", hdr + "2111,1.0,1,2\n");
  EXPECT_NE(error_reading(short_line).find("s.csv:2"), std::string::npos);
  const std::string empty = write_file(d / "e.csv", "");
  EXPECT_NE(error_reading(empty).find("empty file"), std::string::npos);
  const std::string header_only = write_file(d / "h.csv", hdr);
  EXPECT_NE(error_reading(header_only).find("no epochs"), std::string::npos);
  const std::string back = write_file(d / "b.csv", hdr + "2111,10.0,1,2,3,6,9\n2111,11.0,1,2,3,6,9\n2111,9.5,1,2,3,6,9\n");
  msg = error_reading(back);
  EXPECT_NE(msg.find("b.csv:4"), std::string::npos) << msg;
  EXPECT_NE(msg.find("backwards"), std::string::npos) << msg;
  const std::string dup = write_file(d / "d.csv", hdr + "2111,10.0,1,2,3,6,9\n2111,10.0,1,2,3,6,9\n");
  EXPECT_NE(error_reading(dup).find("duplicate"), std::string::npos);
  const std::string nan = write_file(d / "n.csv", hdr + "2111,10.0,nan,2,3,6,9\n");
  EXPECT_NE(error_reading(nan).find("n.csv:2"), std::string::npos);
  const std::string garbage = write_file(d / "g.txt", "hello world\n");
  EXPECT_NE(error_reading(garbage).find("g.txt:1"), std::string::npos);
  EXPECT_NE(error_reading((d / "missing.csv").string()).find("cannot open"), std::string::npos);
  const std::string bad_pos = write_file(d / "p.pos", "%  GPST x-ecef(m)\n2111 345600.000 1 2 3 6 16\n2111 xx 1 2 3 6 16\n");
  EXPECT_NE(error_reading(bad_pos).find("p.pos:3"), std::string::npos);
}

TEST(TrajectoryIo, UrbanNavTruthVelocityAndHeadingAgreeWithMotion) {
  const std::string p = shared_data("urbannav-tst-2021-05-17/ground_truth/UrbanNav_TST_GT_raw.txt");
  if (!std::filesystem::exists(p)) GTEST_SKIP() << "shared data absent: " << p;
  const Trajectory t = read_trajectory(p);
  ASSERT_EQ(t.epochs.size(), 787u);
  EXPECT_EQ(t.epochs.front().t, GpsTime::from_week_tow(2158, 95593.0));
  const Geodetic g = geodetic_from_ecef(t.epochs.front().p_ecef);
  EXPECT_NEAR(g.lat * kRadToDeg, 22.0 + 18.0 / 60 + 4.31949 / 3600, 1e-9);
  EXPECT_NEAR(g.lon * kRadToDeg, 114.0 + 10.0 / 60 + 44.60559 / 3600, 1e-9);
  // Where the car moves: central-difference velocity vs the converted body velocity, and the heading
  // vs the direction of travel.
  int moving = 0;
  double sq = 0.0, hsq = 0.0;
  for (size_t i = 1; i + 1 < t.epochs.size(); ++i) {
    const Eigen::Vector3d v_fd = (t.epochs[i + 1].p_ecef - t.epochs[i - 1].p_ecef) / (t.epochs[i + 1].t - t.epochs[i - 1].t);
    if (v_fd.norm() < 5.0) continue;
    ++moving;
    sq += (*t.epochs[i].v_ecef - v_fd).squaredNorm();
    const Geodetic gi = geodetic_from_ecef(t.epochs[i].p_ecef);
    const Eigen::Vector3d v_enu = R_enu_ecef(gi.lat, gi.lon) * v_fd;
    const double course = std::atan2(v_enu.x(), v_enu.y());
    hsq += std::pow(wrap_pi(course - t.epochs[i].attitude->heading), 2);
  }
  ASSERT_GT(moving, 100);
  EXPECT_LT(std::sqrt(sq / moving), 0.5);                  // m/s
  EXPECT_LT(std::sqrt(hsq / moving) * kRadToDeg, 5.0);     // deg
}

// The contract's required columns only (what evo and other tools write): no status column means
// "unknown, use the epoch"; an empty status cell too; only an explicit 0 is "no solution".
TEST(TrajectoryIo, MissingStatusIsUnknownAndOnlyZeroIsNoSolution) {
  const auto d = temp_dir("status");
  const std::string five = write_file(d / "five.csv", "week,tow,x_ecef,y_ecef,z_ecef\n2111,1.0,3582104.7,532590.1,5232755.1\n");
  const Trajectory a = read_trajectory(five);
  ASSERT_EQ(a.epochs.size(), 1u);
  EXPECT_EQ(a.epochs[0].status, SolutionStatus::Unknown);
  EXPECT_EQ(a.epochs[0].num_sats, -1);
  EXPECT_TRUE(a.warnings.empty());
  const std::string cells = write_file(d / "cells.csv", "week,tow,x_ecef,y_ecef,z_ecef,status,num_sats\n"
                                                        "2111,1.0,3582104.7,532590.1,5232755.1,,\n"
                                                        "2111,2.0,3582104.7,532590.1,5232755.1,0,7\n");
  const Trajectory b = read_trajectory(cells);
  EXPECT_EQ(b.epochs[0].status, SolutionStatus::Unknown);
  EXPECT_EQ(b.epochs[1].status, SolutionStatus::None);
  EXPECT_EQ(b.epochs[1].num_sats, 7);
  // Written back: the unknown status stays an empty cell, 0 stays 0.
  const std::string back = (d / "back.csv").string();
  write_trajectory_csv(back, b);
  const Trajectory c = read_trajectory(back);
  EXPECT_EQ(c.epochs[0].status, SolutionStatus::Unknown);
  EXPECT_EQ(c.epochs[1].status, SolutionStatus::None);
  // TUM has no status: unknown (the project's own trajectory.tum included).
  const std::string tum = (d / "t.tum").string();
  Trajectory t = circle(3);
  write_trajectory_tum(tum, t);
  for (const auto& e : read_trajectory(tum).epochs) EXPECT_EQ(e.status, SolutionStatus::Unknown);
}

TEST(TrajectoryIo, CsvRoundTripKeepsVelocityAndAttitudeSigmas) {
  const auto d = temp_dir("csv_sigmas");
  Trajectory t = circle(3);
  for (auto& e : t.epochs) {
    e.sd_v_enu = Eigen::Vector3d(0.01, 0.02, 0.03);
    e.sd_att = Eigen::Vector3d(0.1, 0.2, 0.5) * kDegToRad;
  }
  const std::string p = (d / "t.csv").string();
  write_trajectory_csv(p, t);
  const Trajectory b = read_trajectory(p);
  ASSERT_TRUE(b.epochs[2].sd_v_enu && b.epochs[2].sd_att);
  EXPECT_NEAR(b.epochs[2].sd_v_enu->z(), 0.03, 1e-9);
  EXPECT_NEAR(b.epochs[2].sd_att->z() * kRadToDeg, 0.5, 1e-9);
}

// Each bad value, minimized to one line, is a ParseError naming file:line (never an int64 overflow,
// an infinity or a NaN further on).
TEST(TrajectoryIo, NonFiniteAndOutOfRangeValuesNameFileAndLine) {
  const auto d = temp_dir("range");
  const std::string hdr = "week,tow,x_ecef,y_ecef,z_ecef\n";
  const std::string ok = "2111,1.0,3582104.7,532590.1,5232755.1\n";
  const std::string origin = "# origin_ecef -2418160.69 5385905.14 2405599.24\n";
  struct Case {
    std::string name, text, expect;
  };
  const Case cases[] = {
      {"inf.csv", hdr + ok + "2111,2.0,inf,532590.1,5232755.1\n", "inf.csv:3"},
      {"minf.csv", hdr + ok + "2111,2.0,3582104.7,-inf,5232755.1\n", "minf.csv:3"},
      {"overflow.csv", hdr + ok + "2111,2.0,3582104.7,1e400,5232755.1\n", "overflow.csv:3"},
      {"huge.csv", hdr + ok + "2111,2.0,1e308,532590.1,5232755.1\n", "huge.csv:3: x_ecef = 1e+308 is beyond the plausible bound (|x_ecef| <= 1e+08 m)"},
      {"week.csv", hdr + "1e20,1.0,3582104.7,532590.1,5232755.1\n", "week.csv:2: time week 1e+20"},
      {"vel.csv", "week,tow,x_ecef,y_ecef,z_ecef,vx_ecef,vy_ecef,vz_ecef\n2111,1.0,3582104.7,532590.1,5232755.1,1,1e300,1\n", "vel.csv:2: velocity y"},
      {"att.csv", "week,tow,x_ecef,y_ecef,z_ecef,roll_deg,pitch_deg,heading_deg\n2111,1.0,3582104.7,532590.1,5232755.1,0,0,1e308\n", "att.csv:2: roll/pitch/heading_deg"},
      {"sd.csv", "week,tow,x_ecef,y_ecef,z_ecef,sd_e,sd_n,sd_u\n2111,1.0,3582104.7,532590.1,5232755.1,1,1e200,1\n", "sd.csv:2: sd_e/n/u"},
      {"stamp.tum", origin + "1e20 0 0 0 0 0 0 1\n", "stamp.tum:2: time stamp 1e+20 s is out of the time range"},
      {"nan.tum", origin + "1300000000 nan 0 0 0 0 0 1\n", "nan.tum:2"},
      {"pos.tum", origin + "1300000000 0 1e308 0 0 0 0 1\n", "pos.tum:2: ty = 1e+308"},
      {"quat.tum", origin + "1300000000 0 0 0 1e300 0 0 1\n", "quat.tum:2: quaternion"},
      {"origin.tum", "# origin_ecef 1e308 0 0\n1300000000 0 0 0 0 0 0 1\n", "origin.tum:1: origin_ecef X = 1e+308"},
      {"week.pos", "%  GPST x-ecef(m)\n1e20 345600.000 3582105.1 532590.2 5232754.6 6 16\n", "week.pos:2: time week 1e+20"},
      {"xyz.pos", "%  GPST x-ecef(m)\n2111 345600.000 1e308 532590.2 5232754.6 6 16\n", "xyz.pos:2: x-ecef = 1e+308"},
      {"h.pos", "%  GPST latitude(deg) longitude(deg) height(m) Q ns\n2111 345600.000 55.4 8.4 1e308 6 16\n", "h.pos:2: height"},
      {"lat.pos", "%  GPST latitude(deg) longitude(deg) height(m) Q ns\n2111 345600.000 1e3 8.4 60 6 16\n", "lat.pos:2: latitude"},
      {"year.pos", "%  GPST latitude(deg) longitude(deg) height(m) Q ns\n99999999999/06/25 00:00:30.000 55.4 8.4 60 5 9\n", "year.pos:2: malformed date/time"},
      {"sd.pos", "%  GPST x-ecef(m)\n2111 345600.000 3582105.1 532590.2 5232754.6 6 16 1e300 1 1 0 0 0 0.0 0.0\n", "sd.pos:2: standard deviation"},
  };
  for (const auto& c : cases) {
    const std::string msg = error_reading(write_file(d / c.name, c.text));
    EXPECT_NE(msg.find(c.expect), std::string::npos) << c.name << ": " << msg;
  }
}

// A .pos line cut off in the middle of a field (fewer fields than the column header names) is skipped
// and reported with file:line; a last line with all its fields but no line end is kept with a warning.
TEST(TrajectoryIo, RtklibPosCutOffLineIsSkippedWithAWarning) {
  const auto d = temp_dir("pos_cut");
  const std::string hdr =
      "%  GPST              x-ecef(m)      y-ecef(m)      z-ecef(m)   Q  ns   sdx(m)   sdy(m)   sdz(m)  sdxy(m)  sdyz(m)  sdzx(m) age(s)  ratio\n";
  const std::string l1 = "2111 345600.000   3582105.1420    532590.2571   5232754.6545   6  16   1.4902   0.9221   2.1591  -0.2416   0.4744   1.1063   0.00    0.0\n";
  const std::string l2 = "2111 345630.000   3582105.1052    532590.2380   5232754.7387   6  16   1.0658   0.64";
  const Trajectory a = read_trajectory(write_file(d / "a.pos", hdr + l1 + l2));
  ASSERT_EQ(a.epochs.size(), 1u);
  ASSERT_EQ(a.warnings.size(), 1u);
  EXPECT_NE(a.warnings[0].find("a.pos:3: 1 solution line with fewer than the header's 15 fields"), std::string::npos) << a.warnings[0];
  // Cut inside the last field (ratio "0.0" -> "0."): all 15 fields there, but no line end.
  const std::string l3 = "2111 345630.000   3582105.1052    532590.2380   5232754.7387   6  16   1.0658   0.6499   1.4572  -0.1514   0.3179   0.8046   0.00    0.";
  const Trajectory b = read_trajectory(write_file(d / "b.pos", hdr + l1 + l3));
  EXPECT_EQ(b.epochs.size(), 2u);
  ASSERT_EQ(b.warnings.size(), 1u);
  EXPECT_NE(b.warnings[0].find("b.pos:3: the file ends without a line end"), std::string::npos) << b.warnings[0];
  // The same lines, complete: no warning.
  EXPECT_TRUE(read_trajectory(write_file(d / "c.pos", hdr + l1 + l3 + "0\n")).warnings.empty());
  // A line cut off mid-file is reported the same way (it is not the last one).
  const Trajectory m = read_trajectory(write_file(d / "m.pos", hdr + l2 + "\n" + l1));
  ASSERT_EQ(m.epochs.size(), 1u);
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_NE(m.warnings[0].find("m.pos:2:"), std::string::npos) << m.warnings[0];
}

// The Inertial Explorer exports of the other UrbanNav drives (Whampoa, ...) are the same 20 columns
// without the two header lines: read by that layout, with --format urbannav and by auto-detection.
TEST(TrajectoryIo, UrbanNavTruthWithoutHeaderLines) {
  const auto d = temp_dir("urbannav_nohdr");
  // Two synthetic rows in the export's layout (values made up, near the TST drive).
  const std::string rows =
      "1621218775.00 2158.00000  95593.00   22 18 04.31949  114 10 44.60559        3.472  -0.000   0.002  -0.010   0.381  -0.040   0.019  -1.73   0.44 -132.53 2\r\n"
      "1621218776.00 2158.00000  95594.00   22 18 04.31960  114 10 44.60500        3.480   0.100   5.000  -0.010   0.100   0.100   0.010  -1.70   0.40 -132.50 1\r\n";
  const std::string hdr =
      "      UTCTime       Week   GPSTime         Latitude        Longitude        H-Ell VelBdyX VelBdyY VelBdyZ AccBdyX AccBdyY AccBdyZ           Roll          Pitch        Heading Q\r\n"
      "        (sec)    (weeks)     (sec)       (+/-D M S)       (+/-D M S)          (m)   (m/s)   (m/s)   (m/s) (m/s^2) (m/s^2) (m/s^2)          (deg)          (deg)          (deg)  \r\n";
  const std::string bare = write_file(d / "whampoa_gt.txt", rows);
  const std::string with = write_file(d / "tst_gt.txt", hdr + rows);
  const Trajectory a = read_trajectory(bare, TrajectoryFormat::UrbanNavTruth);
  const Trajectory b = read_trajectory(with, TrajectoryFormat::UrbanNavTruth);
  ASSERT_EQ(a.epochs.size(), 2u);
  ASSERT_EQ(b.epochs.size(), 2u);
  EXPECT_EQ(read_trajectory(bare).epochs.size(), 2u);  // auto-detected by the layout
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(a.epochs[i].t, b.epochs[i].t);
    EXPECT_EQ(a.epochs[i].p_ecef, b.epochs[i].p_ecef);
    EXPECT_EQ(*a.epochs[i].v_ecef, *b.epochs[i].v_ecef);
  }
  EXPECT_EQ(a.epochs[1].t, GpsTime::from_week_tow(2158, 95594.0));
  EXPECT_EQ(a.epochs[1].status, SolutionStatus::Fix);
  // Neither a header nor the layout: the message says what was expected.
  const std::string other = write_file(d / "other.txt", "1 2 3\n");
  try {
    read_trajectory(other, TrajectoryFormat::UrbanNavTruth);
    ADD_FAILURE() << "no error";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("other.txt:1: not an UrbanNav"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("20 numeric columns"), std::string::npos) << e.what();
  }
  // Out-of-range time and values in a row: file:line.
  auto row_with = [&](int field, const std::string& value) {
    std::vector<std::string> f;
    std::istringstream is(rows.substr(0, rows.find('\r')));
    for (std::string x; is >> x;) f.push_back(x);
    f[static_cast<size_t>(field)] = value;
    std::string s;
    for (const auto& x : f) s += x + " ";
    return s + "\n";
  };
  const struct {
    int field;
    std::string value, expect;
  } bad[] = {{2, "1e20", "bad.txt:1: Week/GPSTime"},      {1, "1e20", "bad.txt:1: time week 1e+20"},
             {9, "1e308", "bad.txt:1: H-Ell = 1e+308"},   {3, "1e308", "bad.txt:1: latitude"},
             {18, "1e308", "bad.txt:1: Heading"},         {11, "inf", "bad.txt:1: field 12 is not a (finite) number"},
             {10, "-1e300", "bad.txt:1: velocity x"}};
  for (const auto& c : bad) {
    const std::string msg = error_reading(write_file(d / "bad.txt", row_with(c.field, c.value)));
    EXPECT_NE(msg.find(c.expect), std::string::npos) << c.field << "=" << c.value << ": " << msg;
  }
}

TEST(TrajectoryIo, HeaderlessUrbanNavRealFileReadsLikeTheOriginal) {
  const std::string p = shared_data("urbannav-tst-2021-05-17/ground_truth/UrbanNav_TST_GT_raw.txt");
  if (!std::filesystem::exists(p)) GTEST_SKIP() << "shared data absent: " << p;
  const auto d = temp_dir("urbannav_real_nohdr");
  std::string text = read_file(p);
  for (int i = 0; i < 2; ++i) text.erase(0, text.find('\n') + 1);  // drop the two header lines
  const std::string bare = write_file(d / "gt_no_header.txt", text);
  const Trajectory a = read_trajectory(bare, TrajectoryFormat::UrbanNavTruth);
  const Trajectory b = read_trajectory(p);
  ASSERT_EQ(a.epochs.size(), 787u);
  ASSERT_EQ(a.epochs.size(), b.epochs.size());
  for (size_t i = 0; i < a.epochs.size(); ++i) {
    ASSERT_EQ(a.epochs[i].t, b.epochs[i].t);
    ASSERT_EQ(a.epochs[i].p_ecef, b.epochs[i].p_ecef);
  }
  EXPECT_EQ(read_trajectory(bare).epochs.size(), 787u);  // auto-detected
}

// Every writer checks its writes: a full disk is an Error naming the file and the system's reason.
TEST(TrajectoryIo, WritersReportAFullDisk) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const Trajectory t = circle(100);
  const std::string reason = std::strerror(ENOSPC);
  auto error_of = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const auto d = temp_dir("full");
  const std::string ok = (d / "times.txt").string();
  for (const std::string& msg : {error_of([&] { write_trajectory_csv("/dev/full", t); }),
                                 error_of([&] { write_trajectory_tum("/dev/full", t); }),
                                 error_of([&] { write_trajectory_kitti("/dev/full", ok, t); }),
                                 error_of([&] { write_trajectory_kitti((d / "k.txt").string(), "/dev/full", t); })}) {
    EXPECT_NE(msg.find("'/dev/full'"), std::string::npos) << msg;
    EXPECT_NE(msg.find(reason), std::string::npos) << msg;
  }
  EXPECT_NE(error_of([&] { write_trajectory_csv((d / "no" / "dir.csv").string(), t); }).find("cannot open"), std::string::npos);
}

// RTKLIB's "output velocity" columns (llh form, the layout of rtklibexplorer's drive_0708): vn/ve/vu in
// the local frame go to ECEF, the sigmas to sd_v_enu in E/N/U order; the correlation columns are not kept.
TEST(TrajectoryIo, RtklibPosVelocityColumnsLlh) {
  const auto d = temp_dir("pos_vel");
  const std::string hdr =
      "%  GPST            latitude(deg) longitude(deg) height(m) Q         ns        sdn(m)    sde(m)    sdu(m)    sdne(m)   "
      "sdeu(m)   sdun(m)  age(s)     ratio     vn(m/s)   ve(m/s)    vu(m/s)    sdvn      sdve     sdvu       sdvne    sdveu      "
      "sdvun\n";
  const std::string p = write_file(
      d / "v.pos", hdr +
                       "2025/07/08 19:34:18.499 40.0 -105.0 1600.0 1.0000000 21.0000000 0.01 0.02 0.03 0.001 0.0 0.0 0.0 0.0 "
                       "3.0 4.0 -0.5 0.05 0.06 0.07 0.01 0.0 0.0\n"
                       "2025/07/08 19:34:18.749 40.0 -105.0 1600.0 1.0000000 21.0000000 0.01 0.02 0.03 0.001 0.0 0.0 0.0 0.0 "
                       "0.0 0.0 0.0 0.0 0.0 0.0 0.0 0.0 0.0\n");
  const Trajectory t = read_trajectory(p);
  ASSERT_EQ(t.epochs.size(), 2u);
  EXPECT_EQ(t.epochs[0].status, SolutionStatus::Fix);
  EXPECT_EQ(t.epochs[0].num_sats, 21);
  ASSERT_TRUE(t.epochs[0].v_ecef.has_value());
  const Eigen::Vector3d v_enu = R_enu_ecef(40.0 * kDegToRad, -105.0 * kDegToRad) * *t.epochs[0].v_ecef;
  EXPECT_NEAR(v_enu.x(), 4.0, 1e-6);   // ve
  EXPECT_NEAR(v_enu.y(), 3.0, 1e-6);   // vn
  EXPECT_NEAR(v_enu.z(), -0.5, 1e-6);  // vu
  ASSERT_TRUE(t.epochs[0].sd_v_enu.has_value());
  EXPECT_DOUBLE_EQ(t.epochs[0].sd_v_enu->x(), 0.06);  // sdve
  EXPECT_DOUBLE_EQ(t.epochs[0].sd_v_enu->y(), 0.05);  // sdvn
  EXPECT_DOUBLE_EQ(t.epochs[0].sd_v_enu->z(), 0.07);
  EXPECT_DOUBLE_EQ(t.epochs[0].sd_enu->x(), 0.02);  // the position sigmas are where they were
  // All-zero velocity sigmas: RTKLIB's "no covariance", not a zero standard deviation.
  ASSERT_TRUE(t.epochs[1].v_ecef.has_value());
  EXPECT_NEAR(t.epochs[1].v_ecef->norm(), 0.0, 1e-12);
  EXPECT_FALSE(t.epochs[1].sd_v_enu.has_value());
  // Without the velocity columns in the header nothing is guessed from extra fields.
  const std::string plain = write_file(d / "p.pos",
                                       "%  GPST            latitude(deg) longitude(deg) height(m) Q ns sdn(m) sde(m) sdu(m) sdne(m) sdeu(m) "
                                       "sdun(m) age(s) ratio\n"
                                       "2025/07/08 19:34:18.499 40.0 -105.0 1600.0 1 21 0.01 0.02 0.03 0 0 0 0 0 3.0 4.0 -0.5\n");
  EXPECT_FALSE(read_trajectory(plain).epochs[0].v_ecef.has_value());
  // A velocity that is not a number, or a negative sigma: file:line and the column.
  const std::string bad = write_file(d / "b.pos", hdr +
                                                      "2025/07/08 19:34:18.499 40.0 -105.0 1600.0 1 21 0.01 0.02 0.03 0 0 0 0 0 "
                                                      "3.0 x 0 0.05 0.06 0.07 0 0 0\n");
  std::string msg = error_reading(bad);
  EXPECT_NE(msg.find("b.pos:2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("vn/ve/vu"), std::string::npos) << msg;
  const std::string neg = write_file(d / "n.pos", hdr +
                                                      "2025/07/08 19:34:18.499 40.0 -105.0 1600.0 1 21 0.01 0.02 0.03 0 0 0 0 0 "
                                                      "3.0 4.0 0 0.05 -0.06 0.07 0 0 0\n");
  msg = error_reading(neg);
  EXPECT_NE(msg.find("n.pos:2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("sdvn/sdve/sdvu"), std::string::npos) << msg;
}

// The xyz form: vx/vy/vz are ECEF already; the velocity covariance with its cross terms is rotated to ENU.
TEST(TrajectoryIo, RtklibPosVelocityColumnsXyz) {
  const auto d = temp_dir("pos_velxyz");
  const std::string p = write_file(
      d / "x.pos",
      "%  GPST              x-ecef(m)      y-ecef(m)      z-ecef(m)   Q  ns   sdx(m)   sdy(m)   sdz(m)  sdxy(m)  sdyz(m)  sdzx(m) "
      "age(s)  ratio  vx(m/s) vy(m/s) vz(m/s) sdvx sdvy sdvz sdvxy sdvyz sdvzx\n"
      "2111 345600.000   3582105.1420    532590.2571   5232754.6545   6  16   1.4902   0.9221   2.1591  -0.2416   0.4744   1.1063   "
      "0.00    0.0  1.5 -2.5 0.25 0.3 0.2 0.4 -0.1 0.15 0.2\n");
  const Trajectory t = read_trajectory(p);
  ASSERT_TRUE(t.epochs[0].v_ecef.has_value());
  EXPECT_DOUBLE_EQ(t.epochs[0].v_ecef->x(), 1.5);
  EXPECT_DOUBLE_EQ(t.epochs[0].v_ecef->y(), -2.5);
  EXPECT_DOUBLE_EQ(t.epochs[0].v_ecef->z(), 0.25);
  ASSERT_TRUE(t.epochs[0].sd_v_enu.has_value());
  // The trace is invariant under the rotation; the diagonal is not the file's (the cross terms count).
  EXPECT_NEAR(t.epochs[0].sd_v_enu->squaredNorm(), 0.09 + 0.04 + 0.16, 1e-9);
  const Geodetic g = geodetic_from_ecef(t.epochs[0].p_ecef);
  Eigen::Matrix3d P;
  P << 0.09, -0.01, 0.04, -0.01, 0.04, 0.0225, 0.04, 0.0225, 0.16;
  const Eigen::Matrix3d R = R_enu_ecef(g.lat, g.lon);
  EXPECT_NEAR(t.epochs[0].sd_v_enu->z(), std::sqrt((R * P * R.transpose())(2, 2)), 1e-9);
}

// The real file: 2,197 epochs all with a velocity and its sigmas; the velocity agrees with the
// central difference of the positions where the car moves.
TEST(TrajectoryIo, RtklibPosVelocityOnTheRealDrive) {
  const std::string p = shared_data("rtklibexplorer-gnss-imu/drive_0708/gnss_1934_sf.pos");
  if (!std::filesystem::exists(p)) GTEST_SKIP() << "shared data absent: " << p;
  const Trajectory t = read_trajectory(p);
  ASSERT_EQ(t.epochs.size(), 2197u);
  int moving = 0;
  double sq = 0.0, sd_max = 0.0, sd_min = 1e9;
  for (size_t i = 0; i < t.epochs.size(); ++i) {
    ASSERT_TRUE(t.epochs[i].v_ecef && t.epochs[i].sd_v_enu) << i;
    sd_max = std::max(sd_max, t.epochs[i].sd_v_enu->maxCoeff());
    sd_min = std::min(sd_min, t.epochs[i].sd_v_enu->minCoeff());
    if (i == 0 || i + 1 == t.epochs.size()) continue;
    const Eigen::Vector3d v_fd = (t.epochs[i + 1].p_ecef - t.epochs[i - 1].p_ecef) / (t.epochs[i + 1].t - t.epochs[i - 1].t);
    if (v_fd.norm() < 3.0) continue;
    ++moving;
    sq += (*t.epochs[i].v_ecef - v_fd).squaredNorm();
  }
  ASSERT_GT(moving, 1000);
  const double rms = std::sqrt(sq / moving);
  RecordProperty("velocity_vs_position_difference_rms_mps", std::to_string(rms));
  std::printf("drive_0708: %d moving epochs, |v - dp/dt| RMS %.4f m/s, velocity sigmas %.4f .. %.4f m/s\n", moving, rms, sd_min, sd_max);
  EXPECT_LT(rms, 0.2);  // measured 0.160 m/s (RTKLIB Doppler velocity vs 4 Hz positions)
  EXPECT_GT(sd_min, 0.0);
  EXPECT_LT(sd_max, 1.0);
}
