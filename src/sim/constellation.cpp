// Synthetic constellations: nominal orbits, clocks and products (see constellation.hpp).
#include "gilnav/sim/constellation.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/core/strings.hpp"

namespace gilnav {
namespace {

constexpr double kTwoPi = 2.0 * kPi;

double wrap_pi(double a) {
  a = std::fmod(a + kPi, kTwoPi);
  if (a < 0) a += kTwoPi;
  return a - kPi;
}

// Deterministic fractional sequence for the per-satellite eccentricity / perigee.
double golden_frac(int k, double mult) {
  const double x = mult * (k + 1) * 0.6180339887498949;
  return x - std::floor(x);
}

// Walker t/p/f: plane j gets node j*360/p, slot k mean anomaly k*360/s + j*f*360/t.
void add_walker(std::vector<SimOrbit>& out, GnssSystem sys, const std::vector<int>& prns, int planes,
                int phasing, double a_m, double i_rad, double node0_rad) {
  const int total = static_cast<int>(prns.size());
  const int per_plane = total / planes;
  for (int n = 0; n < total; ++n) {
    const int j = n / per_plane, k = n % per_plane;
    SimOrbit o;
    o.sat = SatId{sys, prns[static_cast<size_t>(n)]};
    o.a_m = a_m;
    o.i_rad = i_rad;
    o.node_lon_rad = wrap_pi(node0_rad + kTwoPi * j / planes);
    o.m0_rad = wrap_pi(kTwoPi * k / per_plane + kTwoPi * phasing * j / total);
    const int id = static_cast<int>(sys) * 100 + o.sat.prn;
    o.e = 0.001 + 0.009 * golden_frac(id, 1.0);
    o.arg_perigee_rad = wrap_pi(kTwoPi * golden_frac(id, 7.0));
    // Mean anomaly at t0 is the slot's argument of latitude minus the perigee (circular slot phasing).
    o.m0_rad = wrap_pi(o.m0_rad - o.arg_perigee_rad);
    out.push_back(o);
  }
}

std::vector<int> prn_range(int first, int last) {
  std::vector<int> v;
  for (int p = first; p <= last; ++p) v.push_back(p);
  return v;
}

double record_interval_s(const ConstellationOptions& opt, GnssSystem s) {
  return s == GnssSystem::GPS ? opt.nav_interval_s : 0.5 * opt.nav_interval_s;
}

}  // namespace

SimConstellation::SimConstellation(const ConstellationOptions& opt) : opt_(opt) {
  if (!(opt.nav_interval_s > 0) || !(opt.clock_step_s > 0) || !(opt.duration_s >= 0))
    throw Error("SimConstellation: invalid intervals");
  t0_ = opt.start;
  const double margin = opt.nav_interval_s + 3600.0;
  t_begin_ = opt.start - margin;
  t_end_ = opt.start + opt.duration_s + margin;

  if (opt.gps) {
    const int per_plane = std::max(1, opt.gps_sats_per_plane);
    add_walker(orbits_, GnssSystem::GPS, prn_range(1, 6 * per_plane), 6, per_plane == 4 ? 2 : 1, 26559.7e3,
               55.0 * kDegToRad, 17.0 * kDegToRad);
  }
  if (opt.galileo)
    add_walker(orbits_, GnssSystem::Galileo, prn_range(1, 24), 3, 1, 29600.0e3, 56.0 * kDegToRad, 40.0 * kDegToRad);
  if (opt.beidou) {
    std::vector<int> meo = prn_range(19, 37);
    for (int p = 41; p <= 45; ++p) meo.push_back(p);
    add_walker(orbits_, GnssSystem::BeiDou, meo, 3, 1, 27906.0e3, 55.0 * kDegToRad, 75.0 * kDegToRad);
    const double gm = kepler_gm(GnssSystem::BeiDou), we = kepler_omega_e(GnssSystem::BeiDou);
    const double a_geosync = std::cbrt(gm / (we * we));
    if (opt.beidou_igso) {
      // Same ground track (figure eight centred on 118 E): node longitude at the equator crossing 118 E.
      for (int k = 0; k < 3; ++k) {
        SimOrbit o;
        o.sat = SatId{GnssSystem::BeiDou, 38 + k};
        o.a_m = a_geosync;
        o.e = 0.002;
        o.i_rad = 55.0 * kDegToRad;
        const double u0 = kTwoPi * k / 3.0;
        o.node_lon_rad = wrap_pi(118.0 * kDegToRad - u0);
        o.arg_perigee_rad = 0.0;
        o.m0_rad = u0;
        orbits_.push_back(o);
      }
    }
    if (opt.beidou_geo) {
      const double lons[3] = {140.0, 80.0, 110.5};
      for (int k = 0; k < 3; ++k) {
        SimOrbit o;
        o.sat = SatId{GnssSystem::BeiDou, 1 + k};
        o.a_m = a_geosync;
        o.geo = true;
        o.geo_lon_rad = lons[k] * kDegToRad;
        orbits_.push_back(o);
      }
    }
  }

  // Clocks.
  std::mt19937_64 rng(opt.seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const size_t n_clk = static_cast<size_t>(std::ceil((t_end_ - t_begin_) / opt.clock_step_s)) + 2;
  const double step_sigma = opt.clock_random_walk_s_sqrt_s * std::sqrt(opt.clock_step_s);
  for (SimOrbit& o : orbits_) {
    o.clock_offset_s = opt.clock_offset_max_s * uni(rng);
    o.clock_drift_s_s = opt.clock_drift_max_s_s * uni(rng);
    std::vector<double> rw(n_clk, 0.0);
    for (size_t k = 1; k < n_clk; ++k) rw[k] = rw[k - 1] + step_sigma * gauss(rng);
    clock_rw_s_.push_back(std::move(rw));
  }

  // Broadcast records on each system's grid (BeiDou: whole BDT epochs, GPST = BDT + 14 s).
  for (const SimOrbit& o : orbits_) {
    const double iv = record_interval_s(opt, o.sat.system);
    const double shift = o.sat.system == GnssSystem::BeiDou ? -kBdtMinusGpst : 0.0;
    const int64_t k0 = static_cast<int64_t>(std::floor((t_begin_.to_double() - shift) / iv));
    const int64_t k1 = static_cast<int64_t>(std::ceil((t_end_.to_double() - shift) / iv));
    const size_t first = records_.size();
    for (int64_t k = k0; k <= k1; ++k) {
      const double toe_s = static_cast<double>(k) * iv + shift;
      records_.push_back(make_record(o, GpsTime::from_seconds(static_cast<int64_t>(std::llround(toe_s)))));
    }
    rec_range_.emplace_back(first, records_.size());
  }

  // Broadcast records: the true ones, or with per-record errors (own random stream: the clocks above
  // are the same with or without them).
  broadcast_ = records_;
  if (opt.broadcast_errors()) {
    if (opt.broadcast_radial_sigma_m < 0 || opt.broadcast_along_sigma_m < 0 || opt.broadcast_cross_sigma_m < 0 ||
        opt.broadcast_clock_sigma_s < 0)
      throw Error("SimConstellation: broadcast error sigmas must be >= 0");
    std::mt19937_64 brng(opt.seed ^ 0xb5ad4eceda1ce2a9ULL);
    std::normal_distribution<double> bg(0.0, 1.0);
    for (KeplerEphemeris& r : broadcast_) {
      const double gm = kepler_gm(r.sat.system);
      const double a = r.sqrt_a_sqrtm * r.sqrt_a_sqrtm;
      const double dr = opt.broadcast_radial_sigma_m * bg(brng), ds = opt.broadcast_along_sigma_m * bg(brng);
      const double dc1 = opt.broadcast_cross_sigma_m * bg(brng), dc2 = opt.broadcast_cross_sigma_m * bg(brng);
      const double dt = opt.broadcast_clock_sigma_s * bg(brng);
      const double a2 = a + dr;
      r.sqrt_a_sqrtm = std::sqrt(a2);
      r.delta_n_rad_s += std::sqrt(gm / (a * a * a)) - std::sqrt(gm / (a2 * a2 * a2));
      r.m0_rad = wrap_pi(r.m0_rad + ds / a);
      r.i0_rad += dc1 / a;
      r.omega0_rad = wrap_pi(r.omega0_rad + dc2 / (a * std::max(std::sin(r.i0_rad), 0.1)));
      r.af0_s += dt;
    }
  }
}

KeplerEphemeris SimConstellation::make_record(const SimOrbit& o, const GpsTime& toe) const {
  const GnssSystem sys = o.sat.system;
  const double gm = kepler_gm(sys), we = kepler_omega_e(sys);
  KeplerEphemeris r;
  r.sat = o.sat;
  r.toe = toe;
  r.toc = toe;
  if (sys == GnssSystem::BeiDou) {
    bdt_from_gpst(toe, &r.week, &r.toe_sow);
    r.message = o.geo ? NavMessage::D2 : NavMessage::D1;
  } else {
    r.week = toe.week();
    r.toe_sow = toe.tow();
    r.message = sys == GnssSystem::Galileo ? NavMessage::INAV : NavMessage::LNAV;
  }
  if (sys == GnssSystem::Galileo)
    r.data_sources = galileo_source::kInavE1B | galileo_source::kInavE5b | galileo_source::kClockE5bE1;
  r.sqrt_a_sqrtm = std::sqrt(o.a_m);
  const double n0 = std::sqrt(gm / (o.a_m * o.a_m * o.a_m));
  const double dt = toe - t0_;
  if (o.geo) {
    // BeiDou ICD GEO algorithm: elements in a frame inclined by +5 deg about x, frozen at toe. An
    // equatorial circular orbit at longitude L is there the plane i = 5 deg, node pi, with argument of
    // latitude L + pi at toe; the mean motion is exactly the Earth rotation rate.
    r.e = 0.0;
    r.i0_rad = 5.0 * kDegToRad;
    r.omega0_rad = wrap_pi(kPi + we * r.toe_sow);
    r.omega_rad = 0.0;
    r.m0_rad = wrap_pi(o.geo_lon_rad + kPi);
    r.delta_n_rad_s = we - n0;
  } else {
    r.e = o.e;
    r.i0_rad = o.i_rad;
    r.omega_rad = o.arg_perigee_rad;
    // Node: Earth-fixed longitude node_lon - we (t - t0); kepler_state gives omega0 - we toe_sow at toe.
    r.omega0_rad = wrap_pi(o.node_lon_rad - we * dt + we * r.toe_sow);
    r.m0_rad = wrap_pi(o.m0_rad + n0 * dt);
  }
  r.af0_s = true_clock_s(o.sat, r.toc);
  r.af1_s_s = o.clock_drift_s_s;
  const double iv = record_interval_s(opt_, sys);
  r.iode = static_cast<int>(static_cast<int64_t>(std::llround(toe.to_double() / iv)) % 256);
  r.iodc = r.iode;
  r.accuracy_m = 2.0;
  r.transmission_sow = r.toe_sow;
  r.fit_interval_h = sys == GnssSystem::GPS ? 4.0 : 0.0;
  return r;
}

int SimConstellation::index_of(const SatId& sat) const {
  for (size_t k = 0; k < orbits_.size(); ++k)
    if (orbits_[k].sat == sat) return static_cast<int>(k);
  return -1;
}

std::vector<SatId> SimConstellation::satellites() const {
  std::vector<SatId> v;
  for (const SimOrbit& o : orbits_) v.push_back(o.sat);
  std::sort(v.begin(), v.end());
  return v;
}

const KeplerEphemeris* SimConstellation::record(const SatId& sat, const GpsTime& t) const {
  const int k = index_of(sat);
  if (k < 0) return nullptr;
  const auto& rg = rec_range_[static_cast<size_t>(k)];
  const KeplerEphemeris* best = nullptr;
  double best_dt = 1e300;
  for (size_t i = rg.first; i < rg.second; ++i) {
    const double d = std::fabs(t - records_[i].toe);
    if (d < best_dt) {
      best_dt = d;
      best = &records_[i];
    }
  }
  return best;
}

double SimConstellation::true_clock_s(const SatId& sat, const GpsTime& t) const {
  const int k = index_of(sat);
  if (k < 0) throw Error("SimConstellation: unknown satellite " + sat.str());
  const SimOrbit& o = orbits_[static_cast<size_t>(k)];
  const std::vector<double>& rw = clock_rw_s_[static_cast<size_t>(k)];
  double x = (t - t_begin_) / opt_.clock_step_s;
  x = std::clamp(x, 0.0, static_cast<double>(rw.size() - 1));
  const size_t i = std::min(static_cast<size_t>(x), rw.size() - 2);
  const double f = x - static_cast<double>(i);
  return o.clock_offset_s + o.clock_drift_s_s * (t - t0_) + (1.0 - f) * rw[i] + f * rw[i + 1];
}

BroadcastState SimConstellation::true_state(const SatId& sat, const GpsTime& t) const {
  const KeplerEphemeris* r = record(sat, t);
  if (!r) throw Error("SimConstellation: unknown satellite " + sat.str());
  BroadcastState s = kepler_state(*r, t);
  s.dt_sat_s = true_clock_s(sat, t) + s.dt_rel_s;
  return s;
}

KlobucharCoefficients SimConstellation::klobuchar() const {
  // A typical broadcast set (moderate solar activity).
  KlobucharCoefficients k;
  k.valid = true;
  k.alpha = {1.1176e-8, 7.4506e-9, -5.9605e-8, -5.9605e-8};
  k.beta = {90112.0, 0.0, -196608.0, -65536.0};
  return k;
}

RinexNavData SimConstellation::nav_data() const {
  RinexNavData d;
  d.header.version = 3.04;
  d.header.file_system = 'M';
  d.header.gps_klobuchar = klobuchar();
  d.header.leap_seconds = gps_minus_utc(opt_.start);
  d.kepler = broadcast_;
  return d;
}

Sp3Data SimConstellation::sp3(double interval_s) const {
  Sp3Data d;
  const int64_t k0 = static_cast<int64_t>(std::ceil(t_begin_.to_double() / interval_s));
  const int64_t k1 = static_cast<int64_t>(std::floor(t_end_.to_double() / interval_s));
  d.header.version = 'c';
  d.header.first_epoch = GpsTime::from_seconds(static_cast<int64_t>(std::llround(k0 * interval_s)));
  d.header.num_epochs = static_cast<int>(k1 - k0 + 1);
  d.header.interval_s = interval_s;
  d.header.coord_system = "IGS20";
  d.header.orbit_type = "FIT";
  d.header.agency = "GILN";
  d.header.time_system = "GPS";
  d.header.satellites = satellites();
  for (const SatId& sat : d.header.satellites) {
    std::vector<Sp3Sample>& v = d.samples[sat];
    for (int64_t k = k0; k <= k1; ++k) {
      Sp3Sample s;
      s.t = GpsTime::from_seconds(static_cast<int64_t>(std::llround(k * interval_s)));
      s.p_ecef_m = true_state(sat, s.t).p_ecef_m;
      s.clock_s = true_clock_s(sat, s.t);
      v.push_back(s);
    }
  }
  return d;
}

RinexClockData SimConstellation::clock_data(double interval_s) const {
  RinexClockData d;
  d.header.version = 3.0;
  d.header.time_system = "GPS";
  d.header.analysis_center = "GILN";
  d.header.data_types = {"AS"};
  const int64_t k0 = static_cast<int64_t>(std::ceil(t_begin_.to_double() / interval_s));
  const int64_t k1 = static_cast<int64_t>(std::floor(t_end_.to_double() / interval_s));
  for (const SatId& sat : satellites()) {
    std::vector<ClockSample>& v = d.satellites[sat];
    for (int64_t k = k0; k <= k1; ++k) {
      ClockSample c;
      c.t = GpsTime::from_seconds(static_cast<int64_t>(std::llround(k * interval_s)));
      c.bias_s = true_clock_s(sat, c.t);
      v.push_back(c);
    }
  }
  return d;
}

AntennaSet SimConstellation::satellite_antennas() const {
  AntennaSet set;
  set.pcv_type = 'A';
  for (const SimOrbit& o : orbits_) {
    const GnssSystem sys = o.sat.system;
    AntennaCalibration a;
    a.sat = o.sat;
    a.serial = o.sat.str();
    a.svn = strprintf("%c%03d", system_letter(sys), 100 + o.sat.prn);
    a.dazi_deg = 0.0;
    a.zen1_deg = 0.0;
    a.zen2_deg = 17.0;
    a.dzen_deg = 1.0;
    a.valid_from = gpst_from_calendar(CalendarTime{2000, 1, 1, 0, 0, 0.0});
    struct F {
      const char* code;
      double x, y, z;
    };
    F fr[3] = {};
    size_t nf = 2;
    const bool beidou_meo = sys == GnssSystem::BeiDou && !o.geo && o.a_m < 3.0e7;
    if (sys == GnssSystem::GPS) {
      a.type = "BLOCK IIF";
      fr[0] = {"G01", 0.394, 0.0, 1.25};
      fr[1] = {"G02", 0.394, 0.0, 1.25};
      fr[2] = {"G05", 0.394, 0.0, 1.15};
      nf = 3;
    } else if (sys == GnssSystem::Galileo) {
      a.type = "GALILEO-2";
      fr[0] = {"E01", 0.125, -0.01, 0.80};
      fr[1] = {"E05", 0.125, -0.01, 0.70};
    } else if (sys == GnssSystem::BeiDou) {
      a.type = beidou_meo ? "BEIDOU-3M" : (o.geo ? "BEIDOU-2G" : "BEIDOU-3I");
      const double x = beidou_meo ? -0.20 : 0.60;
      fr[0] = {"C02", x, 0.0, 1.10};
      fr[1] = {"C06", x, 0.0, beidou_meo ? 1.05 : 1.10};
    } else {
      continue;
    }
    const int id = static_cast<int>(sys) * 100 + o.sat.prn;
    const double dz = 0.05 * (2.0 * golden_frac(id, 3.0) - 1.0);
    for (size_t k = 0; k < nf; ++k) {
      AntennaFrequency f;
      f.code = fr[k].code;
      // Whole 0.01 mm, as ANTEX holds them (a written file reads back identically).
      auto q = [](double m) { return std::round(m * 1e5) / 1e5; };
      f.pco_m = Eigen::Vector3d(q(fr[k].x), q(fr[k].y), q(fr[k].z + dz));
      const double amp = (k == 0 ? 3.0e-3 : 2.0e-3);
      for (int n = 0; n <= 17; ++n) {
        const double u = n / 17.0;
        f.noazi_m.push_back(q(amp * (2.0 * u * u - 1.0)));
      }
      a.frequencies.push_back(std::move(f));
    }
    set.antennas.push_back(std::move(a));
  }
  return set;
}

}  // namespace gilnav
