// Speed of the INS filter at a realistic state size (issue 9): 15 (or 21) INS error states, 4 receiver
// clocks, 1 zenith wet delay and 30 ambiguities.
//  - BM_InsFilterStep: one IMU propagation step (compensate + ins_transition + mechanize +
//    EkfState::propagate_block) on that state, with a dense random SPD covariance; the counters give
//    each part's CPU time per call (ns_*, measured in batches after the timed loop) and its share of
//    their sum (share_*);
//  - BM_InsEstimator*: InsEstimator fed the IMU records of a simulated drive (partly_blocked, LiDAR
//    off), in lc_ins mode on 1 Hz antenna fixes made from the truth and in ppp_ins mode on the drive's
//    observations; one iteration is the whole drive, the counters give the CPU time per IMU record and
//    the real-time factor (data seconds per CPU second). The /1 variants also write the trajectory
//    (CSV + TUM, as `gilnav replay` does) to $TMPDIR;
//  - BM_PppUpdaterEpochInsState: PppUpdater::update (one PPP epoch: model, slips, data snooping) on an
//    EkfState holding an INS block, the antenna through the lever arm and the attitude, on simulated
//    observations (open_sky: about 28 satellites of G + E + C; partly_blocked: about 15, with NLOS);
//  - BM_EkfMultiRowUpdate/6 and /30: EkfState::update of a 6-row measurement (position + velocity of
//    the INS block) and of a 30-row one (30 phase rows: INS position/attitude, clock, wet delay and one
//    ambiguity each), and BM_EkfScalarUpdates/30: the same 30 rows as sequential scalar updates.
//
// Datasets: generated in the setup by `gilnav sim` (the CLI next to this program) into $TMPDIR (removed at exit), or read
// from the folders named by GILNAV_BENCH_DRIVE (the drive of the estimator benchmarks) and
// GILNAV_BENCH_OPEN_SKY / GILNAV_BENCH_PARTLY_BLOCKED (the PPP epoch benchmarks), `gilnav sim --out`
// folders. Run with --benchmark_repetitions=3 and read the CPU column on a shared machine.
#include <benchmark/benchmark.h>

#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "gilnav/core/config.hpp"
#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/core/rotation.hpp"
#include "gilnav/filter/ekf_state.hpp"
#include "gilnav/filter/ins_estimator.hpp"
#include "gilnav/filter/ppp_updater.hpp"
#include "gilnav/filter/spp.hpp"
#include "gilnav/gnss/satellite_source.hpp"
#include "gilnav/ins/earth_model.hpp"
#include "gilnav/ins/ins_error_model.hpp"
#include "gilnav/ins/mechanization.hpp"
#include "gilnav/io/imu_file.hpp"
#include "gilnav/io/rinex_obs.hpp"
#include "gilnav/io/trajectory.hpp"
#include "gilnav/io/trajectory_writer.hpp"
#include "gilnav/pipeline/dataset_input.hpp"
#include "gilnav/pipeline/gnss_products.hpp"
#include "gilnav/pipeline/run_config.hpp"

namespace {

using namespace gilnav;
namespace fs = std::filesystem;

constexpr int kClocks = 4;
constexpr int kAmbiguities = 30;
constexpr int kCapacity = ins_idx::kWithScale + kClocks + 1 + 2 + 60;  // as InsEstimator's (60 ambiguities)
const BlockKey kIns{kBlockIns, 0};

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string temp_base() {
  const char* tmp = std::getenv("TMPDIR");
  return std::string(tmp && *tmp ? tmp : "/tmp") + "/gilnav_ins_filter_bench_" + std::to_string(::getpid());
}

// ---------------------------------------------------------------------------------------------------
// The realistic state: INS (n_ins) + 4 clocks + wet delay + 30 ambiguities, covariance D (A A' / n + I) D
// with A standard normal (dense, well conditioned) and D the sigmas of a running PPP/INS filter.
void fill_realistic_state(EkfState& st, int n_ins, unsigned seed) {
  st.clear();
  st.add_block(kIns, n_ins, Eigen::MatrixXd::Identity(n_ins, n_ins));
  for (int s = 0; s < kClocks; ++s) st.add_block({kBlockClock, s}, 1.0);
  st.add_block({kBlockZwd, 0}, 1.0);
  for (int i = 0; i < kAmbiguities; ++i) st.add_block({kBlockAmbiguity, i}, 1.0);
  const int n = st.dim();
  Eigen::VectorXd d(n);
  const double ins_sigma[7] = {1e-3, 0.05, 0.2, 1e-3, 1e-5, 1e-4, 1e-4};  // att, vel, pos, ba, bg, sa, sg
  for (int i = 0; i < n_ins; ++i) d(i) = ins_sigma[i / 3];
  for (int i = n_ins; i < n; ++i) d(i) = i < n_ins + kClocks ? 3.0 : (i == n_ins + kClocks ? 0.05 : 0.5);
  std::mt19937 rng(seed);
  std::normal_distribution<double> nd;
  Eigen::MatrixXd A(n, n);
  for (int c = 0; c < n; ++c)
    for (int r = 0; r < n; ++r) A(r, c) = nd(rng);
  const Eigen::MatrixXd C = A * A.transpose() / n + Eigen::MatrixXd::Identity(n, n);
  st.P() = d.asDiagonal() * C * d.asDiagonal();
  st.clear_dx();
}

// A nominal state and the increments of a car turning gently at 200 Hz (the ins_bench setup).
struct StepInput {
  NavState s0;
  ImuRecord raw;  // t is set per step
  StepInput() {
    const Geodetic g{30.53 * kDegToRad, 114.36 * kDegToRad, 25.0};
    s0.p_ecef = ecef_from_geodetic(g);
    s0.R_e_b = R_ned_ecef(g.lat, g.lon).transpose() * R_n_b_from_euler({0.02, -0.01, 1.0});
    s0.v_ecef = R_ned_ecef(g.lat, g.lon).transpose() * Eigen::Vector3d(8.0, 5.0, 0.1);
    s0.b_a = {0.01, -0.01, 0.02};
    s0.b_g = {1e-5, -2e-5, 3e-5};
    s0.t = GpsTime::from_week_tow(2200, 349200.0);
    raw.dt = 0.005;
    raw.dtheta_b = Eigen::Vector3d(0.001, -0.002, 0.05) * raw.dt;
    raw.dv_b = Eigen::Vector3d(0.5, 1.2, -9.8) * raw.dt;
  }
};

// One IMU propagation step of the INS filter, as InsEstimator::propagate does it.
void BM_InsFilterStep(benchmark::State& state) {
  const int n_ins = static_cast<int>(state.range(0));
  const StepInput x;
  InsOptions o;
  o.estimate_scale_factors = n_ins == ins_idx::kWithScale;
  EkfState st(kCapacity), st0(kCapacity);
  fill_realistic_state(st, n_ins, 1);
  st0.copy_from(st);
  InsMatrix Phi(n_ins, n_ins), Qd(n_ins, n_ins);
  NavState nav = x.s0;
  ImuRecord prev_c, raw = x.raw;
  bool have_prev = false;
  // Back to the start every 100 s of steps (the synthetic increments are not a consistent drive).
  constexpr long kResetSteps = 20000;
  long k = 0;
  for (auto _ : state) {
    raw.t = nav.t + raw.dt;
    const ImuRecord c = compensate(raw, nav);
    ins_transition(nav, mean_rate(c), mean_specific_force(c), c.dt, o, Phi, Qd);
    mechanize(nav, have_prev ? prev_c : c, c);
    st.propagate_block(kIns, Phi, Qd);
    prev_c = c;
    have_prev = true;
    if (++k % kResetSteps == 0) {
      state.PauseTiming();
      nav = x.s0;
      st.copy_from(st0);
      have_prev = false;
      state.ResumeTiming();
    }
  }
  benchmark::DoNotOptimize(nav);
  benchmark::DoNotOptimize(st.P().data());

  // The parts, each in a batch of calls timed by the thread's CPU clock (not timed by the framework).
  constexpr int kBatch = 20000;
  std::map<std::string, double> ns;
  nav = x.s0;
  raw.t = nav.t + raw.dt;
  const ImuRecord c0 = compensate(raw, nav);
  double t0 = thread_cpu_s();
  for (int i = 0; i < kBatch; ++i) {
    ImuRecord c = compensate(raw, nav);
    benchmark::DoNotOptimize(c);
  }
  ns["compensate"] = (thread_cpu_s() - t0) / kBatch * 1e9;
  t0 = thread_cpu_s();
  for (int i = 0; i < kBatch; ++i) {
    ins_transition(nav, mean_rate(c0), mean_specific_force(c0), c0.dt, o, Phi, Qd);
    benchmark::DoNotOptimize(Phi.data());
    benchmark::DoNotOptimize(Qd.data());
    benchmark::ClobberMemory();
  }
  ns["transition"] = (thread_cpu_s() - t0) / kBatch * 1e9;
  ImuRecord c = c0;
  t0 = thread_cpu_s();
  for (int i = 0; i < kBatch; ++i) {
    c.t = nav.t + c.dt;
    mechanize(nav, c, c);
    benchmark::DoNotOptimize(nav);
  }
  ns["mechanize"] = (thread_cpu_s() - t0) / kBatch * 1e9;
  st.copy_from(st0);
  ins_transition(x.s0, mean_rate(c0), mean_specific_force(c0), c0.dt, o, Phi, Qd);
  t0 = thread_cpu_s();
  for (int i = 0; i < kBatch; ++i) {
    st.propagate_block(kIns, Phi, Qd);
    benchmark::ClobberMemory();
  }
  ns["propagate_block"] = (thread_cpu_s() - t0) / kBatch * 1e9;
  double sum = 0.0;
  for (const auto& kv : ns) sum += kv.second;
  for (const auto& kv : ns) {
    state.counters["ns_" + kv.first] = kv.second;
    state.counters["share_" + kv.first] = kv.second / sum;
  }
  state.counters["states"] = st.dim();
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_InsFilterStep)->Arg(15)->Arg(21);

// ---------------------------------------------------------------------------------------------------
// Multi-row and scalar updates on the realistic state (15 INS states: 50 in all). After each update dx
// is cleared and a little process noise is added to every state (O(n), inside the timing), so that the
// covariance reaches a steady state instead of collapsing over millions of updates.
constexpr double kSteadyNoise = 1e-6;

void BM_EkfMultiRowUpdate(benchmark::State& state) {
  const int rows = static_cast<int>(state.range(0));
  constexpr int n_ins = ins_idx::kCore;
  EkfState st(kCapacity);
  fill_realistic_state(st, n_ins, 2);
  std::mt19937 rng(3);
  std::normal_distribution<double> nd;
  Measurement m;
  if (rows == 6) {
    // Position and velocity of the antenna (the loosely coupled fix with velocity).
    m.resize(6, {{kIns, n_ins}});
    auto H = m.H();
    H.block<3, 3>(0, ins_idx::kPos).setIdentity();
    H.block<3, 3>(3, ins_idx::kVel).setIdentity();
    H.block<3, 3>(0, ins_idx::kAtt) = -skew(Eigen::Vector3d(0.3, -0.2, -1.2));
    m.R().diagonal() << 0.01, 0.01, 0.01, 1e-4, 1e-4, 1e-4;
  } else {
    // Phase rows: line of sight on the position, through the lever arm on the attitude, the system's
    // clock, the wet delay's mapping, the satellite's ambiguity.
    std::vector<std::pair<BlockKey, int>> blocks{{kIns, n_ins}, {{kBlockClock, 0}, 1}, {{kBlockZwd, 0}, 1}};
    for (int i = 0; i < rows; ++i) blocks.push_back({{kBlockAmbiguity, i % kAmbiguities}, 1});
    m.resize(rows, blocks);
    auto H = m.H();
    const Eigen::Matrix3d L = -skew(Eigen::Vector3d(0.0, 0.0, -1.2));
    for (int r = 0; r < rows; ++r) {
      const Eigen::Vector3d e = Eigen::Vector3d(nd(rng), nd(rng), std::abs(nd(rng)) + 0.3).normalized();
      H.block<1, 3>(r, ins_idx::kPos) = -e.transpose();
      H.block<1, 3>(r, ins_idx::kAtt) = -e.transpose() * L;
      H(r, n_ins) = 1.0;
      H(r, n_ins + 1) = 1.0 / std::max(e.z(), 0.2);
      H(r, n_ins + 2 + r) = 1.0;
    }
    m.R().diagonal().setConstant(1e-5);
  }
  for (int r = 0; r < rows; ++r) m.residual()(r) = 0.01 * nd(rng);
  long applied = 0;
  for (auto _ : state) {
    double nis = 0.0;
    applied += st.update(m, nullptr, &nis) == UpdateOutcome::Applied ? 1 : 0;
    st.clear_dx();
    st.add_process_noise(0, st.dim(), kSteadyNoise);
  }
  state.counters["states"] = st.dim();
  state.counters["applied_share"] = static_cast<double>(applied) / static_cast<double>(state.iterations());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EkfMultiRowUpdate)->Arg(6)->Arg(30)->Unit(benchmark::kMicrosecond);

// The 30 phase rows above as 30 sequential scalar updates (what PppUpdater does).
void BM_EkfScalarUpdates(benchmark::State& state) {
  const int rows = static_cast<int>(state.range(0));
  constexpr int n_ins = ins_idx::kCore;
  EkfState st(kCapacity);
  fill_realistic_state(st, n_ins, 2);
  std::mt19937 rng(3);
  std::normal_distribution<double> nd;
  const Eigen::Matrix3d L = -skew(Eigen::Vector3d(0.0, 0.0, -1.2));
  const int cc = st.column({kBlockClock, 0}), cz = st.column({kBlockZwd, 0});
  std::vector<ScalarMeasurement> ms(static_cast<size_t>(rows));
  for (int r = 0; r < rows; ++r) {
    const Eigen::Vector3d e = Eigen::Vector3d(nd(rng), nd(rng), std::abs(nd(rng)) + 0.3).normalized();
    const Eigen::RowVector3d ha = -e.transpose() * L;
    ScalarMeasurement& s = ms[static_cast<size_t>(r)];
    for (int i = 0; i < 3; ++i) s.h.push_back({ins_idx::kPos + i, -e[i]});
    for (int i = 0; i < 3; ++i) s.h.push_back({ins_idx::kAtt + i, ha[i]});
    s.h.push_back({cc, 1.0});
    s.h.push_back({cz, 1.0 / std::max(e.z(), 0.2)});
    s.h.push_back({st.column({kBlockAmbiguity, r % kAmbiguities}), 1.0});
    s.variance = 1e-5;
    s.residual = 0.01 * nd(rng);
  }
  long applied = 0;
  for (auto _ : state) {
    for (const ScalarMeasurement& s : ms) applied += st.update(s, nullptr) == UpdateOutcome::Applied ? 1 : 0;
    st.clear_dx();
    st.add_process_noise(0, st.dim(), kSteadyNoise);
  }
  state.counters["states"] = st.dim();
  state.counters["applied_share"] = static_cast<double>(applied) / static_cast<double>(state.iterations() * rows);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EkfScalarUpdates)->Arg(30)->Unit(benchmark::kMicrosecond);

// ---------------------------------------------------------------------------------------------------
// Simulated datasets: the folder an environment variable names, or one generated here by `gilnav sim`
// (LiDAR off) and removed at exit. The CLI beside this program (build/bin/gilnav) runs the simulator:
// the simulator's headers cannot be included next to run_config.hpp (both define a gilnav::Truth).
std::string cli_path() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("gilnav") : (self.parent_path() / "gilnav").string();
}

struct SimDataset {
  std::string dir, log, error;
  bool generated = false;
  std::error_code ec_;
  SimDataset(const char* env, const std::string& scenario, double duration_s) {
    if (const char* e = std::getenv(env); e && *e) {
      dir = e;
      return;
    }
    const std::string cli = cli_path();
    if (!fs::exists(cli)) {
      error = cli + " not found (build the gilnav_cli target) and " + env + " not set";
      return;
    }
    const std::string seconds = std::to_string(static_cast<int>(duration_s));
    dir = temp_base() + "/" + scenario + "_" + seconds + "s";
    log = dir + ".log";
    generated = true;
    fs::create_directories(temp_base(), ec_);
    const std::string cmd = "'" + cli + "' sim --scenario '" + std::string(GILNAV_SOURCE_DIR) + "/config/scenarios/" + scenario +
                            ".yaml' --seed 1 --set lidar.enabled=false --set scenario.duration_s=" + seconds + " --out '" + dir + "' > '" +
                            log + "' 2>&1";
    if (std::system(cmd.c_str()) != 0) error = "gilnav sim failed (" + log + "): " + cmd;
  }
  ~SimDataset() {
    if (!generated) return;
    fs::remove_all(dir, ec_);
    if (error.empty()) fs::remove(log, ec_);
    fs::remove(temp_base(), ec_);  // only when empty
  }
  SimDataset(const SimDataset&) = delete;
  SimDataset& operator=(const SimDataset&) = delete;
};

// The dataset's inputs as `gilnav replay --dataset DIR --mode MODE` takes them.
struct LoadedDataset {
  std::string error;
  DatasetInput d;
  RunConfig rc;
  GnssProducts products;
  std::unique_ptr<RinexObsHeader> header;
  std::vector<ObsEpoch> epochs;
  Trajectory truth;

  void load(const std::string& dir, const std::string& mode) {
    d = read_dataset_manifest(dir);
    Config cfg;
    apply_dataset(cfg, d);
    cfg.set("run.mode", mode, "ins_filter_bench");
    rc = RunConfig::load(cfg);
    products = GnssProducts::load(rc.input, true, rc.ephemeris);
    if (!products.precise_source) throw Error("no precise orbit in " + dir);
    RinexObsReader reader(rc.input.obs);
    header = std::make_unique<RinexObsHeader>(reader.header());
    ObsEpoch ep;
    while (reader.next(ep))
      if (ep.flag < 2 || ep.flag > 5) epochs.push_back(ep);
    truth = read_trajectory(d.truth);
  }
};

// The truth epoch at t (the truth is at the IMU rate; GNSS epochs fall on its samples).
const TrajectoryEpoch& truth_near(const Trajectory& tr, const GpsTime& t) {
  auto it = std::lower_bound(tr.epochs.begin(), tr.epochs.end(), t, [](const TrajectoryEpoch& e, const GpsTime& x) { return e.t < x; });
  if (it == tr.epochs.end()) return tr.epochs.back();
  if (it != tr.epochs.begin() && (t - (it - 1)->t) < (it->t - t)) --it;
  return *it;
}

NavState nav_from_truth(const TrajectoryEpoch& e) {
  NavState s;
  s.t = e.t;
  s.p_ecef = e.p_ecef;
  s.v_ecef = e.v_ecef.value_or(Eigen::Vector3d::Zero());
  const Geodetic g = geodetic_from_ecef(e.p_ecef);
  s.R_e_b = R_ned_ecef(g.lat, g.lon).transpose() * R_n_b_from_euler(e.attitude.value_or(Euler{}));
  return s;
}


// ---------------------------------------------------------------------------------------------------
// The estimator on a whole simulated drive.
constexpr double kDriveS = 180.0;
constexpr double kFixSigmaM = 0.1;  // 1 Hz antenna fixes: truth + N(0, 0.1 m) per axis

struct Drive {
  std::string error;
  SimDataset ds{"GILNAV_BENCH_DRIVE", "partly_blocked", kDriveS};
  LoadedDataset lc, ppp;  // lc_ins and ppp_ins configurations
  ImuData imu;
  std::vector<PositionFix> fixes;
  double duration_s = 0.0;

  Drive() {
    if (!ds.error.empty()) {
      error = ds.error;
      return;
    }
    try {
      lc.load(ds.dir, "lc_ins");
      ppp.load(ds.dir, "ppp_ins");
      imu = read_imu_file(lc.d.imu);
      if (imu.records.size() < 2) throw Error("no IMU records in " + lc.d.imu);
      duration_s = imu.records.back().t - imu.records.front().t;
      std::mt19937 rng(5);
      std::normal_distribution<double> nd(0.0, kFixSigmaM);
      const Trajectory& tr = lc.truth;
      for (double s = 1.0; tr.epochs.front().t + s < tr.epochs.back().t; s += 1.0) {
        const NavState n = nav_from_truth(truth_near(tr, tr.epochs.front().t + s));
        PositionFix f;
        f.t = n.t;
        f.p_ecef = n.p_ecef + n.R_e_b * lc.d.p_b_antenna_m + Eigen::Vector3d(nd(rng), nd(rng), nd(rng));
        f.cov_ecef = Eigen::Matrix3d::Identity() * kFixSigmaM * kFixSigmaM;
        f.status = SolutionStatus::Ppp;
        f.num_sats = 15;
        fixes.push_back(f);
      }
    } catch (const std::exception& e) {
      error = std::string("drive could not be loaded: ") + e.what();
    }
  }
};

Drive& drive() {
  static Drive d;
  return d;
}

class CountingSink final : public SolutionSink {
 public:
  void publish(const TrajectoryEpoch& e) override {
    ++n;
    benchmark::DoNotOptimize(e.p_ecef.data());
  }
  long n = 0;
};

// The trajectory writers of `gilnav replay` (trajectory.csv with velocity and attitude, and TUM).
class WritingSink final : public SolutionSink {
 public:
  explicit WritingSink(const std::string& dir) {
    fs::create_directories(dir);
    TrajectoryColumns cols;
    cols.velocity = cols.attitude = true;
    cols.sd_velocity = cols.sd_attitude = true;
    csv_ = std::make_unique<TrajectoryStreamWriter>(dir + "/trajectory.csv", TrajectoryStreamWriter::Format::Csv, cols);
    tum_ = std::make_unique<TrajectoryStreamWriter>(dir + "/trajectory.tum", TrajectoryStreamWriter::Format::Tum, cols);
  }
  void publish(const TrajectoryEpoch& e) override {
    csv_->write(e);
    tum_->write(e);
    ++n;
  }
  void close() {
    csv_->close();
    tum_->close();
  }
  long n = 0;

 private:
  std::unique_ptr<TrajectoryStreamWriter> csv_, tum_;
};

void estimator_drive(benchmark::State& state, bool ppp_ins) {
  Drive& dr = drive();
  if (!dr.error.empty()) {
    state.SkipWithError(dr.error.c_str());
    return;
  }
  const bool write = state.range(0) != 0;
  const LoadedDataset& ld = ppp_ins ? dr.ppp : dr.lc;
  const InsGnssInputs gnss = ld.products.ins_inputs(ld.header.get());
  const InsEstimatorOptions opt = ins_estimator_options(ld.rc);
  const std::string out = temp_base() + "/estimator_out";
  long solutions = 0;
  EstimatorStats st;
  try {
    for (auto _ : state) {
      InsEstimator est(opt, gnss);
      CountingSink count;
      std::unique_ptr<WritingSink> writer;
      if (write) writer = std::make_unique<WritingSink>(out);
      est.set_sink(write ? static_cast<SolutionSink*>(writer.get()) : &count);
      size_t j = 0;
      for (const ImuRecord& r : dr.imu.records) {
        // In time order, the IMU first on ties (as the replay merges them).
        if (ppp_ins)
          while (j < ld.epochs.size() && ld.epochs[j].time < r.t) est.feed(ld.epochs[j++]);
        else
          while (j < dr.fixes.size() && dr.fixes[j].t < r.t) est.feed(dr.fixes[j++]);
        est.feed(r);
      }
      est.finish();
      if (writer) writer->close();
      solutions = write ? writer->n : count.n;
      st = est.stats();
    }
  } catch (const std::exception& e) {
    state.SkipWithError((std::string("estimator failed: ") + e.what()).c_str());
  }
  std::error_code ec;
  fs::remove_all(out, ec);
  const double records = static_cast<double>(dr.imu.records.size());
  state.counters["imu_records"] = records;
  state.counters["solutions"] = static_cast<double>(solutions);
  const char* upd = ppp_ins ? "ppp" : "position";
  state.counters["gnss_updates"] = st.updaters.count(upd) ? st.updaters.at(upd).applied : 0;
  // CPU time per IMU record and data seconds per CPU second.
  state.counters["per_imu_record"] = benchmark::Counter(records, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["realtime_factor"] = benchmark::Counter(dr.duration_s, benchmark::Counter::kIsIterationInvariantRate);
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(dr.imu.records.size()));
}

void BM_InsEstimatorLcIns(benchmark::State& state) { estimator_drive(state, false); }
void BM_InsEstimatorPppIns(benchmark::State& state) { estimator_drive(state, true); }
BENCHMARK(BM_InsEstimatorLcIns)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_InsEstimatorPppIns)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// ---------------------------------------------------------------------------------------------------
// One PPP epoch on the INS state. The nominal navigation state is the truth at each epoch (the INS
// part of dx is dropped, the PPP part folded); between epochs the INS block is propagated over 1 s with
// ins_transition at the truth (no IMU: a level car's rates), the updater's time update runs, and the
// single-point solution of the epoch (computed in the setup) gives the clocks.
constexpr int kPppWarmup = 60;  // epochs fed untimed after every restart (ambiguities converge)

struct PppEpochs {
  std::string error;
  SimDataset ds;
  LoadedDataset ld;
  std::vector<std::optional<SppSolution>> spp;
  std::vector<NavState> nav;  // truth at the epochs

  PppEpochs(const char* env, const std::string& scenario) : ds(env, scenario, 300.0) {
    if (!ds.error.empty()) {
      error = ds.error;
      return;
    }
    try {
      ld.load(ds.dir, "ppp_ins");
      const SppSolver solver(ld.rc.spp, ld.rc.signals, *ld.products.broadcast_source, ld.products.klobuchar);
      const Eigen::Vector3d* prior = nullptr;
      for (const ObsEpoch& e : ld.epochs) {
        SppSolution s = solver.solve(e, prior);
        spp.push_back(s.valid ? std::optional<SppSolution>(std::move(s)) : std::nullopt);
        if (spp.back()) prior = &spp.back()->p_ecef;
        nav.push_back(nav_from_truth(truth_near(ld.truth, e.time)));
      }
      if (static_cast<int>(ld.epochs.size()) < kPppWarmup + 10) throw Error("too few epochs in " + ds.dir);
    } catch (const std::exception& e) {
      error = std::string("PPP data could not be loaded: ") + e.what();
    }
  }
};

PppEpochs& ppp_epochs(bool open_sky) {
  if (open_sky) {
    static PppEpochs os("GILNAV_BENCH_OPEN_SKY", "open_sky");
    return os;
  }
  static PppEpochs pb("GILNAV_BENCH_PARTLY_BLOCKED", "partly_blocked");
  return pb;
}

int snooping_exclusions(const PppUpdater& u) {
  int n = 0;
  for (const auto& kv : u.rejections())
    if (kv.first == "code chi-square" || kv.first == "phase chi-square (ambiguity reset)") n += kv.second;
  return n;
}

void ppp_epoch(benchmark::State& state, bool open_sky) {
  PppEpochs& d = ppp_epochs(open_sky);
  if (!d.error.empty()) {
    state.SkipWithError(d.error.c_str());
    return;
  }
  const int n_ins = static_cast<int>(state.range(0));
  InsOptions io = d.ld.rc.ins;
  io.estimate_scale_factors = n_ins == ins_idx::kWithScale;
  const Eigen::Vector3d l_b = d.ld.d.p_b_antenna_m;
  EkfState st(kCapacity);
  std::unique_ptr<PppUpdater> up;
  bool started = false;
  InsMatrix Phi, Qd;
  size_t i = 0;
  double last_t = 0.0;
  // One epoch. timed: the framework's timer is paused on entry and runs only around PppUpdater::update.
  long epochs = 0, rows = 0, sats = 0, excluded = 0;
  double dim_sum = 0.0;
  auto epoch = [&](bool timed) {
    const ObsEpoch& ep = d.ld.epochs[i];
    const NavState& nav = d.nav[i];
    const SppSolution* spp = d.spp[i] ? &*d.spp[i] : nullptr;
    const Eigen::Vector3d l_e = nav.R_e_b * l_b;
    const double t = ep.time.to_double();
    if (!started) {
      if (!spp) return;
      st.clear();
      st.add_block(kIns, n_ins, ins_initial_covariance(nav, io));
      if (!up->start(st, nav.p_ecef + l_e, *spp)) return;
      started = true;
    } else {
      const Eigen::Vector3d f_b = -nav.R_e_b.transpose() * gravity_ecef(nav.p_ecef);
      ins_transition(nav, Eigen::Vector3d::Zero(), f_b, t - last_t, io, Phi, Qd);
      st.propagate_block(kIns, Phi, Qd);
      up->time_update(st, t - last_t, spp);
    }
    last_t = t;
    AntennaPoint ant;
    ant.p_marker_ecef = nav.p_ecef + l_e;
    ant.R_e_b = &nav.R_e_b;
    ant.block = kIns;
    ant.pos_offset = ins_idx::kPos;
    ant.att_offset = ins_idx::kAtt;
    ant.lever_ecef = l_e;
    const int ex0 = timed ? snooping_exclusions(*up) : 0;
    if (timed) state.ResumeTiming();
    const PppEpochResult r = up->update(st, ep, ant, spp);
    if (timed) state.PauseTiming();
    benchmark::DoNotOptimize(r);
    up->fold(st);
    st.clear_dx();
    if (timed) {
      ++epochs;
      rows += r.code_used + r.phase_used;
      sats += r.phase_used;
      dim_sum += st.dim();
      excluded += snooping_exclusions(*up) - ex0;
    }
  };
  auto restart = [&] {
    up = std::make_unique<PppUpdater>(d.ld.rc.ppp, d.ld.rc.signals, *d.ld.products.precise_source, d.ld.products.antennas.get(),
                                      d.ld.products.biases.get(), *d.ld.header);
    started = false;
    for (i = 0; i < static_cast<size_t>(kPppWarmup); ++i) epoch(false);
  };
  restart();
  for (auto _ : state) {
    state.PauseTiming();
    if (i == d.ld.epochs.size()) restart();
    epoch(true);
    ++i;
    state.ResumeTiming();
  }
  state.counters["states"] = epochs ? dim_sum / static_cast<double>(epochs) : 0.0;
  state.counters["phase_used"] = epochs ? static_cast<double>(sats) / static_cast<double>(epochs) : 0.0;
  state.counters["rows_used"] = epochs ? static_cast<double>(rows) / static_cast<double>(epochs) : 0.0;
  state.counters["exclusions"] = epochs ? static_cast<double>(excluded) / static_cast<double>(epochs) : 0.0;
  state.SetItemsProcessed(state.iterations());
}

void BM_PppUpdaterEpochInsState_OpenSky(benchmark::State& state) { ppp_epoch(state, true); }
void BM_PppUpdaterEpochInsState_PartlyBlocked(benchmark::State& state) { ppp_epoch(state, false); }
BENCHMARK(BM_PppUpdaterEpochInsState_OpenSky)->Arg(15)->Arg(21)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PppUpdaterEpochInsState_PartlyBlocked)->Arg(15)->Arg(21)->Unit(benchmark::kMicrosecond);

}  // namespace
