// Scene-driven GNSS visibility and two-ray multipath (see gnss_visibility.hpp).
#include "gilnav/sim/gnss_visibility.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/gnss/signals.hpp"

namespace gilnav {
namespace {

void require(bool ok, const char* name, const char* what) {
  if (!ok) throw OptionError(name, std::string("gnss_visibility.") + name + " must be " + what);
}

}  // namespace

void validate(const GnssVisibilityOptions& o) {
  require(o.sky_ray_length_m > 0, "sky_ray_length_m", "> 0");
  require(o.reflection_max_distance_m > 0, "reflection_max_distance_m", "> 0");
  require(o.nlos_cn0_loss_db >= 0, "nlos_cn0_loss_db", ">= 0");
  require(o.reflection_coefficient >= 0 && o.reflection_coefficient < 1, "reflection_coefficient", "in [0, 1)");
  require(o.correlator_spacing_chips > 0 && o.correlator_spacing_chips <= 1, "correlator_spacing_chips",
          "in (0, 1]");
  require(o.diffuse_code_sigma_m >= 0, "diffuse_code_sigma_m", ">= 0");
  require(o.diffuse_phase_sigma_m >= 0, "diffuse_phase_sigma_m", ">= 0");
  require(o.diffuse_tau_s > 0, "diffuse_tau_s", "> 0");
}

double two_ray_phase_error_m(double a, double theta_rad, double lambda_m) {
  return lambda_m / (2.0 * kPi) * std::atan2(a * std::sin(theta_rad), 1.0 + a * std::cos(theta_rad));
}

double two_ray_code_error_m(double a, double theta_rad, double delay_m, double chip_m, double spacing_chips) {
  const double alpha = a * std::cos(theta_rad), s = 0.5 * spacing_chips * chip_m;
  if (delay_m <= 0.0 || delay_m >= chip_m + s) return 0.0;
  if (delay_m <= s * (1.0 + alpha)) return alpha * delay_m / (1.0 + alpha);
  if (delay_m <= chip_m - s * (1.0 - alpha)) return alpha * s;
  return alpha * (chip_m + s - delay_m) / (2.0 - alpha);
}

double sim_code_chip_length_m(GnssSystem sys, int band) {
  double rate = 0.0;  // chip/s
  if (sys == GnssSystem::GPS) rate = band == 1 ? 1.023e6 : (band == 2 || band == 5) ? 10.23e6 : 0.0;
  if (sys == GnssSystem::Galileo) rate = band == 1 ? 1.023e6 : band == 5 ? 10.23e6 : 0.0;
  if (sys == GnssSystem::BeiDou) rate = band == 2 ? 2.046e6 : band == 6 ? 10.23e6 : 0.0;
  if (rate == 0.0)
    throw Error("sim_code_chip_length_m: band " + std::to_string(band) + " of " + system_name(sys) +
                " not simulated");
  return kSpeedOfLightMps / rate;
}

SceneGnssVisibility::SceneGnssVisibility(const Scene& scene, const Eigen::Vector3d& origin_ecef,
                                         const Eigen::Matrix3d& R_ecef_enu0, const GnssVisibilityOptions& opt)
    : scene_(scene), origin_ecef_(origin_ecef), R_ecef_enu0_(R_ecef_enu0), opt_(opt) {
  validate(opt_);
}

Visibility SceneGnssVisibility::operator()(const SatId& sat, const Eigen::Vector3d& p_rcv_ecef,
                                           const Eigen::Vector3d& p_sat_ecef) const {
  const Eigen::Vector3d p_enu0 = R_ecef_enu0_.transpose() * (p_rcv_ecef - origin_ecef_);
  const Eigen::Vector3d u_enu0 = (R_ecef_enu0_.transpose() * (p_sat_ecef - p_rcv_ecef)).normalized();
  Visibility v;
  const bool los = scene_.line_of_sight(p_enu0, p_enu0 + opt_.sky_ray_length_m * u_enu0);
  const bool want_reflection = !los || (opt_.multipath && opt_.reflection_coefficient > 0);
  const auto refl = want_reflection ? scene_.reflection(p_enu0, u_enu0, opt_.reflection_max_distance_m)
                                    : std::optional<Scene::Reflection>();
  if (los) {
    v.path = SignalPath::LineOfSight;
    if (refl) {
      const auto [b1, b2] = sim_bands(sat.system, opt_.gps_l5);
      const double a = opt_.reflection_coefficient, delta = refl->extra_path_m;
      for (int b = 0; b < 2; ++b) {
        const int band = b == 0 ? b1 : b2;
        const double lambda = wavelength_m(carrier_frequency_hz_or_throw(sat.system, band));
        const double theta = 2.0 * kPi * delta / lambda;
        v.multipath_phase_band_m[b] = two_ray_phase_error_m(a, theta, lambda);
        const double chip = sim_code_chip_length_m(sat.system, band);
        v.multipath_code_band_m[b] = two_ray_code_error_m(a, theta, delta, chip, opt_.correlator_spacing_chips);
        v.multipath_cn0_band_db[b] = 10.0 * std::log10(1.0 + a * a + 2.0 * a * std::cos(theta));
      }
    }
  } else if (refl) {
    v.path = SignalPath::Nlos;
    v.extra_delay_m = refl->extra_path_m;
    v.cn0_loss_db = opt_.nlos_cn0_loss_db;
  } else {
    v.path = SignalPath::Blocked;
    return v;
  }
  const double sin_el = std::max(u_enu0.z(), 0.1);
  v.diffuse_code_sigma_m = opt_.diffuse_code_sigma_m / sin_el;
  v.diffuse_phase_sigma_m = opt_.diffuse_phase_sigma_m / sin_el;
  v.diffuse_tau_s = opt_.diffuse_tau_s;
  return v;
}

VisibilityFn SceneGnssVisibility::fn() const {
  return [this](const SatId& sat, const Eigen::Vector3d& p_rcv, const Eigen::Vector3d& p_sat) {
    return (*this)(sat, p_rcv, p_sat);
  };
}

}  // namespace gilnav
