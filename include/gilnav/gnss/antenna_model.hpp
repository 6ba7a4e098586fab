// Evaluation of antenna phase-centre models read by io/antex.hpp (ANTEX 1.4 / NGS .pcv).
//
// Sign convention (ANTEX 1.4, section 3):
//   receiver:  mean phase centre = ARP + PCO (north, east, up);
//              observed distance = geometric distance to the mean phase centre + PCV(zenith, azimuth)
//   satellite: mean phase centre = CM + PCO (satellite body frame x, y, z);
//              observed distance = geometric distance to the mean phase centre + PCV(nadir[, azimuth])
// Angles in degrees: receiver zenith angle and azimuth (clockwise from north toward east); satellite
// nadir angle and azimuth as defined in the body frame. Values in metres.
//
// PCV interpolation: linear in zenith/nadir over the NOAZI row, or bilinear in (azimuth, zenith) over
// the azimuth grid when the antenna has one. Angles outside [zen1, zen2] take the edge value (ANTEX
// grids usually end at 90 deg for receivers, 14-17 deg for GPS satellites). Everything returns
// nullopt ("not available") when the frequency is absent; nothing throws.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "gilnav/io/antex.hpp"

namespace gilnav {

// PCO of one frequency ("G01", "G02", "E05", ...): receiver N/E/U, satellite body x/y/z [m].
std::optional<Eigen::Vector3d> antenna_pco_m(const AntennaCalibration& ant, const std::string& freq);

// PCV [m] at a zenith (receiver) or nadir (satellite) angle and azimuth [deg]. The azimuth is used only
// when the antenna has an azimuth-dependent grid (dazi > 0) and use_azimuth is true.
double antenna_pcv_m(const AntennaCalibration& ant, const AntennaFrequency& f, double zenith_deg,
                     double azimuth_deg = 0.0, bool use_azimuth = true);
std::optional<double> antenna_pcv_m(const AntennaCalibration& ant, const std::string& freq, double zenith_deg,
                                    double azimuth_deg = 0.0, bool use_azimuth = true);

// Receiver: correction [m] to add to the geometric range computed from the ARP, for the unit line of
// sight los_enu (receiver -> satellite, local east/north/up at the receiver):
//   -(PCO_enu . los_enu) + PCV(zenith, azimuth).
std::optional<double> receiver_antenna_range_correction_m(const AntennaCalibration& ant, const std::string& freq,
                                                          const Eigen::Vector3d& los_enu);

// Satellite: PCO as an ECEF vector (CM -> mean phase centre) given the rotation from the satellite
// body frame (IGS convention, from the attitude model) to ECEF.
std::optional<Eigen::Vector3d> satellite_pco_ecef_m(const AntennaCalibration& ant, const std::string& freq,
                                                    const Eigen::Matrix3d& R_ecef_body);

// Satellite PCV [m] at a nadir angle [deg] (NOAZI unless an azimuth grid exists and azimuth is given).
std::optional<double> satellite_pcv_m(const AntennaCalibration& ant, const std::string& freq, double nadir_deg,
                                      std::optional<double> azimuth_deg = std::nullopt);

}  // namespace gilnav
