#include "gilnav/ins/earth_model.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "gilnav/core/frames.hpp"

namespace gilnav {

Eigen::Vector3d w_ie_ecef() { return {0.0, 0.0, wgs84::kOmegaE}; }

double normal_gravity(double lat, double h) {
  const double s2 = std::sin(lat) * std::sin(lat);
  const double g0 = wgs84::kGammaEquator * (1.0 + wgs84::kSomiglianaK * s2) / std::sqrt(1.0 - wgs84::kE2 * s2);
  // m = omega^2 a^2 b / GM
  const double m = wgs84::kOmegaE * wgs84::kOmegaE * wgs84::kA * wgs84::kA * wgs84::kB / wgs84::kGM;
  return g0 * (1.0 - 2.0 / wgs84::kA * (1.0 + wgs84::kF + m - 2.0 * wgs84::kF * s2) * h +
               3.0 * h * h / (wgs84::kA * wgs84::kA));
}

Eigen::Vector3d gravity_ecef(const Eigen::Vector3d& p_ecef) {
  const Geodetic g = geodetic_from_ecef(p_ecef);
  const double cl = std::cos(g.lat);
  const Eigen::Vector3d up(cl * std::cos(g.lon), cl * std::sin(g.lon), std::sin(g.lat));
  return -normal_gravity(g.lat, g.h) * up;
}

Eigen::Vector3d gravitation_ecef(const Eigen::Vector3d& p_ecef) {
  const Eigen::Vector3d w = w_ie_ecef();
  return gravity_ecef(p_ecef) + w.cross(w.cross(p_ecef));
}

double meridian_radius(double lat) {
  const double s = std::sin(lat);
  const double d = 1.0 - wgs84::kE2 * s * s;
  return wgs84::kA * (1.0 - wgs84::kE2) / (d * std::sqrt(d));
}

double prime_vertical_radius(double lat) {
  const double s = std::sin(lat);
  return wgs84::kA / std::sqrt(1.0 - wgs84::kE2 * s * s);
}

}  // namespace gilnav
