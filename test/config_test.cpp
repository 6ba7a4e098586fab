#include <gtest/gtest.h>

#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/pipeline/run_config.hpp"

using namespace gilnav;

namespace {
std::string error_of(Config& cfg) {
  try {
    RunConfig::load(cfg);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Config, ReadsValuesIntoOptionStructs) {
  Config cfg = Config::from_string("eval:\n  time_tolerance_s: 0.02\n  skip_s: 1800\n  convergence_thresholds_m: [0.5, 0.05]\n", "a.yaml");
  const RunConfig rc = RunConfig::load(cfg);
  EXPECT_DOUBLE_EQ(rc.eval.time_tolerance_s, 0.02);
  EXPECT_DOUBLE_EQ(rc.eval.skip_s, 1800.0);
  ASSERT_EQ(rc.eval.convergence_thresholds_m.size(), 2u);
  EXPECT_DOUBLE_EQ(rc.eval.convergence_thresholds_m[1], 0.05);
}

TEST(Config, UnknownKeyNamesKeyFileAndLine) {
  Config cfg = Config::from_string("eval:\n  skip_s: 10\n  tolerance: 0.1\n", "my.yaml");
  const std::string msg = error_of(cfg);
  EXPECT_NE(msg.find("my.yaml:3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("eval.tolerance"), std::string::npos) << msg;
  EXPECT_NE(msg.find("unknown key"), std::string::npos) << msg;
  Config cfg2 = Config::from_string("evaluation:\n  skip_s: 10\n", "b.yaml");
  EXPECT_NE(error_of(cfg2).find("evaluation.skip_s"), std::string::npos);
}

TEST(Config, WrongTypeAndOutOfRange) {
  Config a = Config::from_string("eval:\n  skip_s: ten\n", "t.yaml");
  std::string msg = error_of(a);
  EXPECT_NE(msg.find("eval.skip_s"), std::string::npos) << msg;
  EXPECT_NE(msg.find("t.yaml:2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("expected a number"), std::string::npos) << msg;
  Config b = Config::from_string("eval:\n  time_tolerance_s: -1\n", "t.yaml");
  msg = error_of(b);
  EXPECT_NE(msg.find("eval.time_tolerance_s"), std::string::npos) << msg;
  Config c = Config::from_string("eval:\n  time_tolerance_s: 0\n", "t.yaml");
  EXPECT_NE(error_of(c).find("must be > 0"), std::string::npos);
  Config d = Config::from_string("output:\n  trajectory_formats: [tum, gpx]\n", "t.yaml");
  EXPECT_NE(error_of(d).find("gpx"), std::string::npos);
  Config e = Config::from_string("eval:\n  skip_s: [1, 2]\n", "t.yaml");
  EXPECT_NE(error_of(e).find("eval.skip_s"), std::string::npos);
  Config f = Config::from_string("eval:\n  skip_s: .nan\n", "t.yaml");
  EXPECT_NE(error_of(f).find("eval.skip_s"), std::string::npos);
}

TEST(Config, SyntaxErrorNamesLine) {
  try {
    Config::from_string("eval:\n  skip_s: 1\n  bad: [1, 2\n", "s.yaml");
    FAIL() << "no error";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.file(), "s.yaml");
    EXPECT_GT(e.line(), 0);
  }
  EXPECT_THROW(Config::from_string("eval:\n  skip_s: 1\n  skip_s: 2\n", "d.yaml"), ParseError);  // duplicate
  EXPECT_THROW(Config::from_file("/nonexistent/x.yaml"), Error);
}

TEST(Config, CommandLineOverrideWins) {
  Config cfg = Config::from_string("eval:\n  skip_s: 10\n", "a.yaml");
  cfg.set_override("eval.skip_s=1800");
  cfg.set_override("eval.convergence_thresholds_m=[0.3]");
  const RunConfig rc = RunConfig::load(cfg);
  EXPECT_DOUBLE_EQ(rc.eval.skip_s, 1800.0);
  ASSERT_EQ(rc.eval.convergence_thresholds_m.size(), 1u);
  EXPECT_DOUBLE_EQ(rc.eval.convergence_thresholds_m[0], 0.3);
  // An override of a key nobody reads is an unknown key too, named as coming from --set.
  Config cfg2;
  cfg2.set_override("eval.skp_s=3");
  const std::string msg = error_of(cfg2);
  EXPECT_NE(msg.find("--set"), std::string::npos) << msg;
  EXPECT_NE(msg.find("eval.skp_s"), std::string::npos) << msg;
  EXPECT_THROW(cfg2.set_override("noequals"), ConfigError);
  EXPECT_THROW(cfg2.set_override("=3"), ConfigError);
}

TEST(Config, EffectiveConfigurationListsDefaults) {
  Config cfg = Config::from_string("eval:\n  skip_s: 60\n", "a.yaml");
  RunConfig::load(cfg);
  const std::string y = cfg.effective_yaml();
  EXPECT_NE(y.find("skip_s: 60"), std::string::npos) << y;
  EXPECT_NE(y.find("time_tolerance_s: 0.005"), std::string::npos) << y;
  EXPECT_NE(y.find("trajectory_formats: [tum]"), std::string::npos) << y;
  // The printed configuration loads back to the same options.
  Config again = Config::from_string(y, "effective");
  const RunConfig rc = RunConfig::load(again);
  EXPECT_DOUBLE_EQ(rc.eval.skip_s, 60.0);
}

TEST(Config, ShippedDefaultFileDocumentsEveryKeyWithItsDefault) {
  Config defaults;
  RunConfig::load(defaults);
  Config file = Config::from_file(std::string(GILNAV_SOURCE_DIR) + "/config/default.yaml");
  for (const auto& k : defaults.effective_keys()) EXPECT_TRUE(file.has(k)) << "config/default.yaml lacks " << k;
  RunConfig::load(file);
  EXPECT_EQ(file.effective_yaml(), defaults.effective_yaml());
}
