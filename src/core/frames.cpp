#include "gilnav/core/frames.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace gilnav {

Eigen::Vector3d ecef_from_geodetic(const Geodetic& g) {
  const double s = std::sin(g.lat), c = std::cos(g.lat);
  const double n = wgs84::kA / std::sqrt(1.0 - wgs84::kE2 * s * s);  // prime-vertical radius
  return {(n + g.h) * c * std::cos(g.lon), (n + g.h) * c * std::sin(g.lon), (n * (1.0 - wgs84::kE2) + g.h) * s};
}

Geodetic geodetic_from_ecef(const Eigen::Vector3d& p) {
  Geodetic g;
  const double rho = std::hypot(p.x(), p.y());
  g.lon = rho > 0.0 ? std::atan2(p.y(), p.x()) : 0.0;
  // Fixed-point iteration lat = atan2(z + N e^2 sin(lat), rho): contracts by about e^2 per step.
  double lat = std::atan2(p.z(), rho * (1.0 - wgs84::kE2));
  for (int i = 0; i < 30; ++i) {
    const double s = std::sin(lat);
    const double n = wgs84::kA / std::sqrt(1.0 - wgs84::kE2 * s * s);
    const double next = std::atan2(p.z() + n * wgs84::kE2 * s, rho);
    const bool done = std::abs(next - lat) < 1e-15;
    lat = next;
    if (done) break;
  }
  const double s = std::sin(lat), c = std::cos(lat);
  g.lat = lat;
  // Height along the normal, well conditioned at the poles and at the equator alike.
  g.h = rho * c + p.z() * s - wgs84::kA * std::sqrt(1.0 - wgs84::kE2 * s * s);
  return g;
}

Eigen::Matrix3d R_enu_ecef(double lat, double lon) {
  const double sl = std::sin(lat), cl = std::cos(lat), so = std::sin(lon), co = std::cos(lon);
  Eigen::Matrix3d R;
  R << -so, co, 0.0,            //
      -sl * co, -sl * so, cl,  //
      cl * co, cl * so, sl;
  return R;
}

Eigen::Matrix3d R_ned_ecef(double lat, double lon) {
  const Eigen::Matrix3d enu = R_enu_ecef(lat, lon);
  Eigen::Matrix3d R;
  R.row(0) = enu.row(1);
  R.row(1) = enu.row(0);
  R.row(2) = -enu.row(2);
  return R;
}

Eigen::Vector3d enu_error(const Eigen::Vector3d& p_est_ecef, const Eigen::Vector3d& p_ref_ecef) {
  const Geodetic g = geodetic_from_ecef(p_ref_ecef);
  return R_enu_ecef(g.lat, g.lon) * (p_est_ecef - p_ref_ecef);
}

}  // namespace gilnav
