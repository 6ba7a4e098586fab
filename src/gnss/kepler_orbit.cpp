// Keplerian broadcast orbit and clock: IS-GPS-200 table 20-IV (GPS, QZSS; CNAV terms of
// IS-GPS-200 table 30-II), Galileo OS SIS ICD 5.1.1, BeiDou ICD 5.2.4.12 (MEO/IGSO and GEO).
#include <cmath>

#include "gilnav/core/frames.hpp"
#include "gilnav/gnss/ephemeris.hpp"

namespace gilnav {

double kepler_gm(GnssSystem s) {
  switch (s) {
    case GnssSystem::Galileo: return broadcast::kGmGalileo;
    case GnssSystem::BeiDou: return broadcast::kGmBeidou;
    default: return broadcast::kGmGps;
  }
}

double kepler_omega_e(GnssSystem s) {
  return s == GnssSystem::BeiDou ? broadcast::kOmegaEBeidou : broadcast::kOmegaEGps;
}

double kepler_clock_polynomial_s(const KeplerEphemeris& eph, const GpsTime& t) {
  const double tc = t - eph.toc;
  return eph.af0_s + tc * (eph.af1_s_s + tc * eph.af2_s_s2);
}

namespace {

struct Anomaly {
  double a_m;       // semi-major axis at t
  double n_rad_s;   // corrected mean motion (CNAV: mean over [toe, t])
  double m_dot_rad_s;  // rate of the mean anomaly at t
  double e_rad;     // eccentric anomaly
  double tk_s;      // t - toe
};

Anomaly solve(const KeplerEphemeris& eph, const GpsTime& t) {
  Anomaly k;
  k.tk_s = t - eph.toe;
  const double gm = kepler_gm(eph.sat.system);
  const double a0 = eph.sqrt_a_sqrtm * eph.sqrt_a_sqrtm;
  k.a_m = a0 + eph.a_dot_m_s * k.tk_s;
  const double n0 = std::sqrt(gm / (a0 * a0 * a0));
  k.n_rad_s = n0 + eph.delta_n_rad_s + 0.5 * eph.delta_n_dot_rad_s2 * k.tk_s;
  k.m_dot_rad_s = n0 + eph.delta_n_rad_s + eph.delta_n_dot_rad_s2 * k.tk_s;
  const double m = eph.m0_rad + k.n_rad_s * k.tk_s;
  double e_anom = m;
  for (int i = 0; i < 30; ++i) {
    const double d = (e_anom - eph.e * std::sin(e_anom) - m) / (1.0 - eph.e * std::cos(e_anom));
    e_anom -= d;
    if (std::fabs(d) < 1e-13) break;
  }
  k.e_rad = e_anom;
  return k;
}

// Rotation about x / z by angle a as in the BeiDou ICD: R_X(a) = [1 0 0; 0 cos sin; 0 -sin cos].
Eigen::Matrix3d rot_x(double a) {
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, std::cos(a), std::sin(a), 0, -std::sin(a), std::cos(a);
  return r;
}
Eigen::Matrix3d rot_z(double a) {
  Eigen::Matrix3d r;
  r << std::cos(a), std::sin(a), 0, -std::sin(a), std::cos(a), 0, 0, 0, 1;
  return r;
}
Eigen::Matrix3d rot_z_derivative(double a) {  // d R_Z(a) / da
  Eigen::Matrix3d r;
  r << -std::sin(a), std::cos(a), 0, -std::cos(a), -std::sin(a), 0, 0, 0, 0;
  return r;
}

}  // namespace

double kepler_eccentric_anomaly_rad(const KeplerEphemeris& eph, const GpsTime& t) { return solve(eph, t).e_rad; }

BroadcastState kepler_state(const KeplerEphemeris& eph, const GpsTime& t) {
  const Anomaly k = solve(eph, t);
  const double e = eph.e;
  const double sin_e = std::sin(k.e_rad), cos_e = std::cos(k.e_rad);
  const double one_m_ecos = 1.0 - e * cos_e;
  const double e_dot = k.m_dot_rad_s / one_m_ecos;
  const double sq = std::sqrt(1.0 - e * e);
  const double nu = std::atan2(sq * sin_e, cos_e - e);
  const double nu_dot = e_dot * sq / one_m_ecos;

  const double phi = nu + eph.omega_rad;
  const double s2 = std::sin(2.0 * phi), c2 = std::cos(2.0 * phi);
  const double du = eph.cus_rad * s2 + eph.cuc_rad * c2;
  const double dr = eph.crs_m * s2 + eph.crc_m * c2;
  const double di = eph.cis_rad * s2 + eph.cic_rad * c2;
  const double u = phi + du;
  const double r = k.a_m * one_m_ecos + dr;
  const double inc = eph.i0_rad + eph.idot_rad_s * k.tk_s + di;
  const double u_dot = nu_dot * (1.0 + 2.0 * (eph.cus_rad * c2 - eph.cuc_rad * s2));
  const double r_dot = k.a_m * e * sin_e * e_dot + eph.a_dot_m_s * one_m_ecos +
                       2.0 * nu_dot * (eph.crs_m * c2 - eph.crc_m * s2);
  const double i_dot = eph.idot_rad_s + 2.0 * nu_dot * (eph.cis_rad * c2 - eph.cic_rad * s2);

  // Position and velocity in the orbital plane.
  const double xp = r * std::cos(u), yp = r * std::sin(u);
  const double xp_dot = r_dot * std::cos(u) - r * u_dot * std::sin(u);
  const double yp_dot = r_dot * std::sin(u) + r * u_dot * std::cos(u);

  const double we = kepler_omega_e(eph.sat.system);
  const bool geo = eph.is_beidou_geo();
  // Node longitude: Earth-fixed for MEO/IGSO; inertial-like (no Earth rotation since toe) for GEO.
  const double node_rate = geo ? eph.omega_dot_rad_s : eph.omega_dot_rad_s - we;
  const double node = eph.omega0_rad + node_rate * k.tk_s - we * eph.toe_sow;
  const double cn = std::cos(node), sn = std::sin(node), ci = std::cos(inc), si = std::sin(inc);

  Eigen::Vector3d p(xp * cn - yp * ci * sn, xp * sn + yp * ci * cn, yp * si);
  Eigen::Vector3d v(xp_dot * cn - yp_dot * ci * sn + yp * si * sn * i_dot - p.y() * node_rate,
                    xp_dot * sn + yp_dot * ci * cn - yp * si * cn * i_dot + p.x() * node_rate,
                    yp_dot * si + yp * ci * i_dot);

  BroadcastState s;
  if (geo) {
    const double ang = we * k.tk_s;
    const Eigen::Matrix3d rx = rot_x(-5.0 * kDegToRad);
    s.p_ecef_m = rot_z(ang) * rx * p;
    s.v_ecef_m_s = rot_z(ang) * rx * v + we * rot_z_derivative(ang) * rx * p;
  } else {
    s.p_ecef_m = p;
    s.v_ecef_m_s = v;
  }

  const double gm = kepler_gm(eph.sat.system);
  const double f = -2.0 * std::sqrt(gm * k.a_m) * e / (broadcast::kC * broadcast::kC);
  s.dt_rel_s = f * sin_e;
  const double tc = t - eph.toc;
  s.dt_sat_s = kepler_clock_polynomial_s(eph, t) + s.dt_rel_s;
  s.ddt_sat_s_s = eph.af1_s_s + 2.0 * eph.af2_s_s2 * tc + f * cos_e * e_dot;
  return s;
}

}  // namespace gilnav
