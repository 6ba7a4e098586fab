#include "gilnav/gnss/antenna_model.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "gilnav/core/frames.hpp"

namespace gilnav {
namespace {

// Linear interpolation along one row of `nzen` values at zenith z.
double interp_row(const double* row, int nzen, double zen1, double dzen, double z) {
  if (nzen == 1) return row[0];
  double u = (z - zen1) / dzen;
  u = std::clamp(u, 0.0, static_cast<double>(nzen - 1));
  const int i = std::min(static_cast<int>(u), nzen - 2);
  const double a = u - i;
  return row[i] * (1.0 - a) + row[i + 1] * a;
}

}  // namespace

std::optional<Eigen::Vector3d> antenna_pco_m(const AntennaCalibration& ant, const std::string& freq) {
  const AntennaFrequency* f = ant.frequency(freq);
  if (!f) return std::nullopt;
  return f->pco_m;
}

double antenna_pcv_m(const AntennaCalibration& ant, const AntennaFrequency& f, double zenith_deg, double azimuth_deg,
                     bool use_azimuth) {
  const int nzen = ant.num_zenith();
  if (nzen < 1 || f.noazi_m.size() != static_cast<size_t>(nzen)) return 0.0;
  const int nazi = ant.num_azimuth();
  if (!use_azimuth || nazi < 2 || f.grid_m.size() != static_cast<size_t>(nazi * nzen))
    return interp_row(f.noazi_m.data(), nzen, ant.zen1_deg, ant.dzen_deg, zenith_deg);
  double az = std::fmod(azimuth_deg, 360.0);
  if (az < 0) az += 360.0;
  const double v = std::clamp(az / ant.dazi_deg, 0.0, static_cast<double>(nazi - 1));
  const int j = std::min(static_cast<int>(v), nazi - 2);
  const double b = v - j;
  const double r0 = interp_row(&f.grid_m[static_cast<size_t>(j * nzen)], nzen, ant.zen1_deg, ant.dzen_deg, zenith_deg);
  const double r1 =
      interp_row(&f.grid_m[static_cast<size_t>((j + 1) * nzen)], nzen, ant.zen1_deg, ant.dzen_deg, zenith_deg);
  return r0 * (1.0 - b) + r1 * b;
}

std::optional<double> antenna_pcv_m(const AntennaCalibration& ant, const std::string& freq, double zenith_deg,
                                    double azimuth_deg, bool use_azimuth) {
  const AntennaFrequency* f = ant.frequency(freq);
  if (!f) return std::nullopt;
  return antenna_pcv_m(ant, *f, zenith_deg, azimuth_deg, use_azimuth);
}

std::optional<double> receiver_antenna_range_correction_m(const AntennaCalibration& ant, const std::string& freq,
                                                          const Eigen::Vector3d& los_enu) {
  const AntennaFrequency* f = ant.frequency(freq);
  const double norm = los_enu.norm();
  if (!f || !(norm > 0)) return std::nullopt;
  const Eigen::Vector3d e = los_enu / norm;
  const Eigen::Vector3d pco_enu(f->pco_m.y(), f->pco_m.x(), f->pco_m.z());  // N,E,U -> E,N,U
  const double zenith_deg = std::acos(std::clamp(e.z(), -1.0, 1.0)) * kRadToDeg;
  double azimuth_deg = std::atan2(e.x(), e.y()) * kRadToDeg;  // clockwise from north
  if (azimuth_deg < 0) azimuth_deg += 360.0;
  return -pco_enu.dot(e) + antenna_pcv_m(ant, *f, zenith_deg, azimuth_deg, true);
}

std::optional<Eigen::Vector3d> satellite_pco_ecef_m(const AntennaCalibration& ant, const std::string& freq,
                                                    const Eigen::Matrix3d& R_ecef_body) {
  const AntennaFrequency* f = ant.frequency(freq);
  if (!f) return std::nullopt;
  return Eigen::Vector3d(R_ecef_body * f->pco_m);
}

std::optional<double> satellite_pcv_m(const AntennaCalibration& ant, const std::string& freq, double nadir_deg,
                                      std::optional<double> azimuth_deg) {
  const AntennaFrequency* f = ant.frequency(freq);
  if (!f) return std::nullopt;
  return antenna_pcv_m(ant, *f, nadir_deg, azimuth_deg.value_or(0.0), azimuth_deg.has_value());
}

}  // namespace gilnav
