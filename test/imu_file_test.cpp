#include "gilnav/io/imu_file.hpp"

#include <gtest/gtest.h>

#include <string>

#include "gilnav/core/error.hpp"
#include "gilnav/sim/imu_synth.hpp"
#include "gilnav/sim/trajectory_generator.hpp"
#include "test_util.hpp"

namespace gilnav {
namespace {

const char* kHead = "week,tow,dtheta_x_rad,dtheta_y_rad,dtheta_z_rad,dv_x_m_s,dv_y_m_s,dv_z_m_s\n";

TEST(ImuFile, RoundTripOfSimulatedImu) {
  const TrajectoryGenerator g(demo_trajectory_options());
  ImuSynthesizer synth(ImuErrorOptions::preset(ImuGrade::Mems), 200.0);
  const auto m = synth.generate(g, 20.0, 30.0);
  const auto rec = imu_records(m);
  const auto dir = test::temp_dir("imu_file");
  const std::string path = (dir / "imu.txt").string();
  write_imu_file(path, rec);
  const ImuData back = read_imu_file(path);
  EXPECT_EQ(back.source, path);
  ASSERT_EQ(back.records.size(), rec.size());
  for (size_t k = 0; k < rec.size(); ++k) {
    EXPECT_EQ(back.records[k].t.week(), rec[k].t.week());
    EXPECT_NEAR(back.records[k].t - rec[k].t, 0.0, 1e-9);
    EXPECT_EQ(back.records[k].dtheta_b, rec[k].dtheta_b);
    EXPECT_EQ(back.records[k].dv_b, rec[k].dv_b);
    EXPECT_NEAR(back.records[k].dt, 0.005, 1e-8);
  }
}

TEST(ImuFile, AcceptsCommentsAndBlankLines) {
  const auto dir = test::temp_dir("imu_file_ok");
  const std::string path = test::write_file(dir / "a.txt", std::string("# comment\n\n") + kHead +
                                                                "2200,10.0,1e-5,0,0,0,0,-0.049\n# mid\n\n2200,10.01,2e-5,0,0,0,0,-0.049\n");
  const ImuData d = read_imu_file(path);
  ASSERT_EQ(d.records.size(), 2u);
  EXPECT_NEAR(d.records[0].dt, 0.01, 1e-9);
  EXPECT_EQ(d.records[1].dtheta_b.x(), 2e-5);
}

void expect_parse_error(const std::string& name, const std::string& body, int line, const std::string& what) {
  const auto dir = test::temp_dir("imu_file_bad");
  const std::string path = test::write_file(dir / (name + ".txt"), body);
  try {
    read_imu_file(path);
    ADD_FAILURE() << name << ": no error";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), line) << name << ": " << e.what();
    EXPECT_NE(std::string(e.what()).find(path + (line > 0 ? ":" + std::to_string(line) : std::string())), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << name << ": " << e.what();
  }
}

TEST(ImuFile, BadInputGivesParseErrorWithFileAndLine) {
  const std::string ok = "2200,10.000,0,0,0,0,0,0\n";
  expect_parse_error("malformed", std::string(kHead) + ok + "2200,10.005,0,0,0,0,0\n", 3, "expected 8");
  expect_parse_error("garbage", std::string(kHead) + ok + "2200,10.005,0,x,0,0,0,0\n", 3, "dtheta_y_rad");
  expect_parse_error("nan", std::string(kHead) + ok + "2200,10.005,0,0,0,nan,0,0\n", 3, "not a finite number");
  expect_parse_error("inf", std::string(kHead) + ok + "2200,10.005,0,0,0,0,inf,0\n", 3, "not a finite number");
  expect_parse_error("backwards", std::string(kHead) + ok + "2200,10.005,0,0,0,0,0,0\n2200,10.001,0,0,0,0,0,0\n", 4, "backwards");
  expect_parse_error("duplicate", std::string("# c\n") + kHead + ok + ok, 4, "duplicate");
  expect_parse_error("week", std::string(kHead) + "22.5,10,0,0,0,0,0,0\n", 2, "week");
  expect_parse_error("tow", std::string(kHead) + "2200,604800,0,0,0,0,0,0\n", 2, "tow");
  expect_parse_error("header", "week,tow,wx,wy,wz,ax,ay,az\n" + ok, 1, "header column 3");
  expect_parse_error("noheader", ok, 1, "header");
  expect_parse_error("empty", "# nothing\n", 0, "empty");
  expect_parse_error("norecords", kHead, 1, "no records");
  EXPECT_THROW(read_imu_file("/nonexistent/imu.txt"), Error);
}

}  // namespace
}  // namespace gilnav
