// GLONASS broadcast orbit: GLONASS ICD (edition 5.1, A.3.1.2) equations of motion in the rotating PZ-90
// frame, integrated with classical 4th-order Runge-Kutta from tb to t.
//   dv/dt = -mu/r^3 p - 3/2 J2 mu ae^2 / r^5 [x(1-5z^2/r^2), y(1-5z^2/r^2), z(3-5z^2/r^2)]
//           + [we^2 x + 2 we vy, we^2 y - 2 we vx, 0] + a_lunisolar
// The luni-solar acceleration is the broadcast one, constant over the interval (as the ICD's simplified
// algorithm prescribes).
#include <algorithm>
#include <cmath>

#include "gilnav/gnss/ephemeris.hpp"

namespace gilnav {

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;

Vec6 derivative(const Vec6& s, const Eigen::Vector3d& a_ls) {
  const double x = s[0], y = s[1], z = s[2];
  const double r2 = x * x + y * y + z * z;
  const double r = std::sqrt(r2);
  const double mu_r3 = broadcast::kGmGlonass / (r2 * r);
  const double j2 = 1.5 * broadcast::kJ2Glonass * broadcast::kGmGlonass * broadcast::kAGlonass *
                    broadcast::kAGlonass / (r2 * r2 * r);
  const double z2r2 = 5.0 * z * z / r2;
  const double we = broadcast::kOmegaEGlonass;
  Vec6 d;
  d.head<3>() = s.tail<3>();
  d[3] = -mu_r3 * x - j2 * x * (1.0 - z2r2) + we * we * x + 2.0 * we * s[4] + a_ls[0];
  d[4] = -mu_r3 * y - j2 * y * (1.0 - z2r2) + we * we * y - 2.0 * we * s[3] + a_ls[1];
  d[5] = -mu_r3 * z - j2 * z * (3.0 - z2r2) + a_ls[2];
  return d;
}

}  // namespace

BroadcastState glonass_state(const GlonassEphemeris& eph, const GpsTime& t, double max_step_s) {
  const double dt = t - eph.toe;
  const double step_max = max_step_s > 0.0 ? max_step_s : 60.0;
  const int n = std::max(1, static_cast<int>(std::ceil(std::fabs(dt) / step_max)));
  const double h = dt / n;
  Vec6 s;
  s << eph.p_pz90_m, eph.v_pz90_m_s;
  if (dt != 0.0) {
    for (int i = 0; i < n; ++i) {
      const Vec6 k1 = derivative(s, eph.a_lunisolar_m_s2);
      const Vec6 k2 = derivative(s + 0.5 * h * k1, eph.a_lunisolar_m_s2);
      const Vec6 k3 = derivative(s + 0.5 * h * k2, eph.a_lunisolar_m_s2);
      const Vec6 k4 = derivative(s + h * k3, eph.a_lunisolar_m_s2);
      s += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
  }
  BroadcastState out;
  out.p_ecef_m = s.head<3>();
  out.v_ecef_m_s = s.tail<3>();
  out.dt_sat_s = eph.clock_bias_s + eph.rel_freq_bias * dt;
  out.ddt_sat_s_s = eph.rel_freq_bias;
  out.dt_rel_s = 0.0;
  return out;
}

}  // namespace gilnav
