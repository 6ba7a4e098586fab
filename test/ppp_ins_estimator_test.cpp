// InsEstimator in mode ppp_ins, in process, on a short simulated drive: bad GNSS input (an epoch older
// than the filter time, an epoch with a NaN observation) and a state without room for every
// satellite's ambiguity are handled (rejected and counted), no solution is ever non-finite, and the
// covariance stays finite, symmetric and positive semi-definite throughout.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "gilnav/core/config.hpp"
#include "gilnav/filter/ins_estimator.hpp"
#include "gilnav/io/imu_file.hpp"
#include "gilnav/io/rinex_obs.hpp"
#include "gilnav/io/trajectory.hpp"
#include "gilnav/pipeline/dataset_input.hpp"
#include "gilnav/pipeline/gnss_products.hpp"
#include "gilnav/pipeline/run_config.hpp"
#include "test_util.hpp"

namespace gilnav {
namespace {

namespace fs = std::filesystem;

struct Drive {
  RunConfig rc;
  GnssProducts products;
  std::unique_ptr<RinexObsHeader> header;
  std::vector<ObsEpoch> epochs;
  ImuData imu;
};

const Drive& drive() {
  static const std::unique_ptr<Drive> d = [] {
    auto dr = std::make_unique<Drive>();
    const fs::path dir = test::temp_dir("ppp_ins_estimator_drive");
    const auto r = test::run("'" + std::string(GILNAV_CLI) + "' sim --scenario partly_blocked --seed 5 --set lidar.enabled=false " +
                             "--set scenario.duration_s=90 --out '" + dir.string() + "'");
    EXPECT_EQ(r.status, 0) << r.out;
    const DatasetInput in = read_dataset_manifest(dir.string());
    Config cfg;
    apply_dataset(cfg, in);
    cfg.set("run.mode", "ppp_ins", "test");
    dr->rc = RunConfig::load(cfg);
    dr->products = GnssProducts::load(dr->rc.input, true, dr->rc.ephemeris);
    RinexObsReader reader(dr->rc.input.obs);
    dr->header = std::make_unique<RinexObsHeader>(reader.header());
    ObsEpoch ep;
    while (reader.next(ep))
      if (ep.flag < 2 || ep.flag > 5) dr->epochs.push_back(ep);
    dr->imu = read_imu_file(in.imu);
    return dr;
  }();
  return *d;
}


struct Sink : SolutionSink {
  int n = 0, nonfinite = 0, ppp = 0;
  int unhealthy = 0;      // IMU samples after which P was not finite and symmetric with a non-negative diagonal
  int not_psd = 0;        // GNSS epochs before which P had a clearly negative eigenvalue
  int psd_checks = 0;
  void publish(const TrajectoryEpoch& e) override {
    ++n;
    if (!e.p_ecef.allFinite() || (e.sd_enu && !e.sd_enu->allFinite()) || (e.v_ecef && !e.v_ecef->allFinite())) ++nonfinite;
    if (e.status == SolutionStatus::Ppp) ++ppp;
  }
};

// Feeds the drive in time order (IMU first on ties); `extra` is called before each epoch is fed.
template <typename F>
EstimatorStats run(const InsEstimatorOptions& o, Sink& sink, F&& extra) {
  const Drive& dr = drive();
  InsEstimator est(o, dr.products.ins_inputs(dr.header.get()));
  est.set_sink(&sink);
  size_t j = 0;
  for (const ImuRecord& r : dr.imu.records) {
    while (j < dr.epochs.size() && dr.epochs[j].time < r.t) {
      extra(est, j);
      // P positive semi-definite at every GNSS epoch (the smallest eigenvalue not below -1e-9 of the largest).
      const Eigen::MatrixXd P = est.state().P();
      if (P.rows() > 0) {
        const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(P);
        ++sink.psd_checks;
        if (!(es.eigenvalues().minCoeff() >= -1e-9 * es.eigenvalues().maxCoeff())) ++sink.not_psd;
      }
      est.feed(dr.epochs[j++]);
    }
    est.feed(r);
    if (!est.state().healthy()) ++sink.unhealthy;
  }
  est.finish();
  return est.stats();
}

int count(const std::map<std::string, int>& m, const std::string& part) {
  int n = 0;
  for (const auto& kv : m)
    if (kv.first.find(part) != std::string::npos) n += kv.second;
  return n;
}

TEST(PppInsEstimator, OlderAndNonFiniteEpochsAreRejectedAndCounted) {
  const Drive& dr = drive();
  ASSERT_GT(dr.epochs.size(), 60u);
  Sink clean_sink;
  const EstimatorStats clean = run(ins_estimator_options(dr.rc), clean_sink, [](InsEstimator&, size_t) {});
  Sink sink;
  const EstimatorStats st = run(ins_estimator_options(dr.rc), sink, [&](InsEstimator& est, size_t j) {
    if (j == 40) est.feed(dr.epochs[30]);  // ten seconds late
    if (j == 50) {                          // every observation of a copy NaN
      ObsEpoch bad = dr.epochs[j];
      for (auto& v : bad.signals) v.value = std::numeric_limits<double>::quiet_NaN();
      est.feed(bad);
    }
  });
  EXPECT_EQ(count(st.input_rejections, "older than the filter time"), 1);
  EXPECT_EQ(sink.nonfinite, 0);
  EXPECT_EQ(sink.unhealthy, 0);
  EXPECT_GT(sink.psd_checks, 80);
  EXPECT_EQ(sink.not_psd, 0);
  EXPECT_EQ(clean_sink.unhealthy, 0);
  EXPECT_EQ(clean_sink.not_psd, 0);
  EXPECT_EQ(clean_sink.nonfinite, 0);
  ASSERT_TRUE(st.updaters.count("ppp"));
  // The NaN epoch (at the time of a good one, fed before it) uses no observation; the good epochs
  // are all still applied.
  EXPECT_GE(st.updaters.at("ppp").applied, clean.updaters.at("ppp").applied);
  EXPECT_GT(sink.ppp, sink.n / 2);
}

TEST(PppInsEstimator, MoreSatellitesThanTheStateHasRoomFor) {
  const Drive& dr = drive();
  InsEstimatorOptions o = ins_estimator_options(dr.rc);
  o.filter.max_ambiguities = 4;  // the simulated sky has 15-20 G+E satellites
  Sink sink;
  const EstimatorStats st = run(o, sink, [](InsEstimator&, size_t) {});
  int no_room = 0;
  for (const auto& kv : st.rejections)
    if (kv.first.find("room") != std::string::npos) no_room += kv.second;
  EXPECT_GT(no_room, 100) << "rejections by reason are counted";
  EXPECT_EQ(sink.nonfinite, 0);
  EXPECT_EQ(sink.unhealthy, 0);
  EXPECT_EQ(sink.not_psd, 0);
  ASSERT_TRUE(st.updaters.count("ppp"));
  EXPECT_GT(st.updaters.at("ppp").applied, 40);  // the run goes on with the satellites it has room for
  EXPECT_GT(sink.ppp, sink.n / 2);
}

}  // namespace
}  // namespace gilnav
