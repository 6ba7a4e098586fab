// Simulated GNSS observations (see gnss_obs_sim.hpp).
#include "gilnav/sim/gnss_obs_sim.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <unordered_map>

#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/gnss/geometry.hpp"
#include "gilnav/gnss/klobuchar.hpp"
#include "gilnav/gnss/signals.hpp"
#include "gilnav/gnss/troposphere.hpp"

namespace gilnav {
namespace {

// Observations are quantised as RINEX F14.3 holds them, so a written file reads back identically.
double q3(double x) { return std::round(x * 1000.0) / 1000.0; }

struct Arc {
  bool tracked = false;
  double n_cycles[2] = {0.0, 0.0};
};

}  // namespace

std::vector<GnssSystem> sim_default_systems() {
  return {GnssSystem::GPS, GnssSystem::Galileo, GnssSystem::BeiDou};
}

std::pair<int, int> sim_bands(GnssSystem sys, bool gps_l5) {
  switch (sys) {
    case GnssSystem::GPS: return {1, gps_l5 ? 5 : 2};
    case GnssSystem::Galileo: return {1, 5};
    case GnssSystem::BeiDou: return {2, 6};
    default: throw Error(std::string("sim_bands: system not simulated: ") + system_name(sys));
  }
}

std::vector<ObsCode> sim_obs_codes(GnssSystem sys, bool gps_l5) {
  const auto [b1, b2] = sim_bands(sys, gps_l5);
  char a1 = 'C', a2 = 'W';
  if (sys == GnssSystem::GPS && gps_l5) a2 = 'Q';
  if (sys == GnssSystem::Galileo) a2 = 'Q';
  if (sys == GnssSystem::BeiDou) a1 = a2 = 'I';
  std::vector<ObsCode> v;
  for (char t : {'C', 'L', 'D', 'S'}) v.emplace_back(t, static_cast<char>('0' + b1), a1);
  for (char t : {'C', 'L', 'D', 'S'}) v.emplace_back(t, static_cast<char>('0' + b2), a2);
  return v;
}

RinexObsHeader sim_rinex_obs_header(const GnssObsSimOptions& opt, const Eigen::Vector3d& approx_ecef_m,
                                    const std::string& marker_name) {
  RinexObsHeader h;
  h.version = 3.04;
  h.file_type = 'O';
  h.system_char = opt.systems.size() == 1 ? system_letter(opt.systems.front()) : 'M';
  h.program = "gilnav sim";
  h.run_by = "gilnav";
  h.marker_name = marker_name;
  h.marker_type = "GEODETIC";
  h.observer = "simulator";
  h.agency = "gilnav";
  h.receiver_type = "GILNAV SIM";
  h.receiver_version = "1";
  h.approx_position_ecef_m = approx_ecef_m;
  for (GnssSystem s : opt.systems) {
    h.obs_types[static_cast<int>(s)] = sim_obs_codes(s, opt.gps_l5);
    h.scale_factors[static_cast<int>(s)].assign(8, 1.0);
  }
  h.signal_strength_unit = "DBHZ";
  h.time_system = RinexTimeSystem::GPS;
  h.interval_s = opt.interval_s;
  h.comments.push_back("Simulated observations (gilnav sim, issue 4)");
  return h;
}

std::vector<SimEpoch> simulate_gnss_obs(const SimConstellation& constellation, const GnssObsSimOptions& opt,
                                        const TrajectoryFn& trajectory, const VisibilityFn& visibility) {
  if (!trajectory) throw Error("simulate_gnss_obs: no trajectory");
  if (!(opt.interval_s > 0) || !(opt.duration_s >= 0)) throw Error("simulate_gnss_obs: invalid interval");
  // Separate streams, so that a blockage (fewer draws) changes neither the receiver clock nor the
  // noise of the other satellites' history before it.
  std::mt19937_64 rng(opt.seed), rng_clock(opt.seed ^ 0x9e3779b97f4a7c15ULL), rng_amb(opt.seed + 12345);
  std::normal_distribution<double> gauss(0.0, 1.0), gauss_clock(0.0, 1.0);
  std::uniform_int_distribution<int> amb(-200000, 200000);
  const KlobucharCoefficients klob = constellation.klobuchar();
  const double c = kSpeedOfLightMps;
  const double mask = opt.elevation_mask_deg * kDegToRad;

  std::vector<SatId> sats;
  for (const SatId& s : constellation.satellites())
    if (std::find(opt.systems.begin(), opt.systems.end(), s.system) != opt.systems.end()) sats.push_back(s);
  std::unordered_map<SatId, Arc> arcs;

  const int64_t n_epochs = static_cast<int64_t>(std::floor(opt.duration_s / opt.interval_s + 1e-9)) + 1;
  std::vector<SimEpoch> out;
  out.reserve(static_cast<size_t>(n_epochs));
  double rx_rw = 0.0;
  for (int64_t k = 0; k < n_epochs; ++k) {
    const GpsTime tag = opt.start + static_cast<double>(k) * opt.interval_s;
    if (k > 0) rx_rw += opt.rx_clock_random_walk_s_sqrt_s * std::sqrt(opt.interval_s) * gauss_clock(rng_clock);
    SimEpoch ep;
    ep.rx_clock_s = opt.rx_clock_offset_s + opt.rx_clock_drift_s_s * (tag - opt.start) + rx_rw;
    ep.t_rx = tag - ep.rx_clock_s;
    ep.p_rcv_ecef = trajectory(ep.t_rx);
    const Eigen::Vector3d v_rcv = (trajectory(ep.t_rx + 0.05) - trajectory(ep.t_rx - 0.05)) / 0.1;
    const Geodetic g = geodetic_from_ecef(ep.p_rcv_ecef);
    const ZenithDelays zen = a_priori_zenith_delays(g.lat, g.h, opt.rel_humidity);
    const double mjd = mjd_from_calendar(calendar_from_gpst(tag));
    ep.obs.time = tag;
    ep.obs.flag = 0;

    for (const SatId& sat : sats) {
      // Transmission time from the flight time (converges to < 1e-12 s in 4 iterations).
      double tau = 0.075, rho = 0.0;
      BroadcastState st;
      Eigen::Vector3d p_rot;
      for (int it = 0; it < 5; ++it) {
        st = constellation.true_state(sat, ep.t_rx - tau);
        p_rot = rotate_to_reception_frame(st.p_ecef_m, tau);
        rho = (p_rot - ep.p_rcv_ecef).norm();
        tau = rho / c;
      }
      const AzEl ae = azimuth_elevation(ep.p_rcv_ecef, p_rot);
      Arc& arc = arcs[sat];
      Visibility vis;
      if (ae.el_rad >= mask && visibility) vis = visibility(sat, ep.p_rcv_ecef, p_rot);
      if (ae.el_rad < mask || vis.path == SignalPath::Blocked) {
        arc.tracked = false;
        continue;
      }
      bool slip = false;
      if (!arc.tracked) {
        arc.tracked = true;
        arc.n_cycles[0] = amb(rng_amb);
        arc.n_cycles[1] = amb(rng_amb);
        slip = k > 0;
      }
      SimSatTruth tr;
      tr.sat = sat;
      tr.el_rad = ae.el_rad;
      tr.az_rad = ae.az_rad;
      tr.range_m = rho;
      tr.sat_clock_s = st.dt_sat_s;
      tr.path = vis.path;
      tr.p_sat_ecef = st.p_ecef_m;
      tr.t_tx = ep.t_rx - tau;
      if (opt.troposphere) {
        const MappingFunctions mf = niell(mjd, g.lat, g.h, ae.el_rad);
        tr.tropo_m = zen.zhd_m * mf.hydrostatic + zen.zwd_m * mf.wet;
      }
      if (opt.ionosphere)
        tr.iono_l1_m = klobuchar_delay_l1_m(klob.alpha, klob.beta, g.lat, g.lon, ae.az_rad, ae.el_rad, tag);
      double cn0 = opt.cn0_zenith_dbhz - (opt.cn0_zenith_dbhz - opt.cn0_horizon_dbhz) * (1.0 - std::sin(ae.el_rad));
      if (vis.path == SignalPath::Nlos) {
        tr.nlos_delay_m = vis.extra_delay_m;
        cn0 -= vis.cn0_loss_db > 0 ? vis.cn0_loss_db : 8.0;
      }
      const double sin_el = std::max(std::sin(ae.el_rad), 0.05);
      tr.code_sigma_m = opt.code_sigma_m / sin_el;
      const double phase_sigma = opt.phase_sigma_m / sin_el;
      const Eigen::Vector3d los = (p_rot - ep.p_rcv_ecef) / rho;
      const double rho_dot = los.dot(rotate_to_reception_frame(st.v_ecef_m_s, tau) - v_rcv);
      const double clk_m = c * (ep.rx_clock_s - st.dt_sat_s);
      const double clk_rate = c * (opt.rx_clock_drift_s_s - st.ddt_sat_s_s);
      const double common = rho + clk_m + tr.tropo_m + tr.nlos_delay_m;
      const uint8_t ssi = static_cast<uint8_t>(std::clamp(static_cast<int>(cn0 / 6.0), 1, 9));

      const auto [b1, b2] = sim_bands(sat.system, opt.gps_l5);
      const std::vector<ObsCode> codes = sim_obs_codes(sat.system, opt.gps_l5);
      SatObs so;
      so.sat = sat;
      so.first = static_cast<uint32_t>(ep.obs.signals.size());
      for (int b = 0; b < 2; ++b) {
        const double f = carrier_frequency_hz_or_throw(sat.system, b == 0 ? b1 : b2);
        const double lambda = c / f;
        const double iono = tr.iono_l1_m * (freq::kGpsL1Hz / f) * (freq::kGpsL1Hz / f);
        tr.code_noise_m[b] = tr.code_sigma_m * gauss(rng);
        const double e_l = phase_sigma * gauss(rng);
        const double e_d = opt.doppler_sigma_hz * gauss(rng);
        const double values[4] = {common + iono + vis.multipath_code_m + tr.code_noise_m[b],
                                  (common - iono + vis.multipath_phase_m + e_l) / lambda + arc.n_cycles[b],
                                  -(rho_dot + clk_rate) / lambda + e_d, cn0};
        for (int i = 0; i < 4; ++i) {
          ObsSignal s;
          s.code = codes[static_cast<size_t>(4 * b + i)];
          s.value = q3(values[i]);
          s.ssi = i == 3 ? 0 : ssi;
          s.lli = (i == 1 && slip) ? 1 : 0;
          ep.obs.signals.push_back(s);
        }
      }
      so.count = static_cast<uint16_t>(ep.obs.signals.size() - so.first);
      ep.obs.sats.push_back(so);
      ep.truth.push_back(tr);
    }
    out.push_back(std::move(ep));
  }
  return out;
}

std::vector<ObsEpoch> observation_epochs(const std::vector<SimEpoch>& sim) {
  std::vector<ObsEpoch> v;
  v.reserve(sim.size());
  for (const SimEpoch& e : sim) v.push_back(e.obs);
  return v;
}

}  // namespace gilnav
