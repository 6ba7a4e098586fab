#include <gtest/gtest.h>

#include "gilnav/core/frames.hpp"

using namespace gilnav;

namespace {
void expect_round_trip(double lat_deg, double lon_deg, double h) {
  const Geodetic g{lat_deg * kDegToRad, lon_deg * kDegToRad, h};
  const Eigen::Vector3d p = ecef_from_geodetic(g);
  const Geodetic back = geodetic_from_ecef(p);
  const Eigen::Vector3d p2 = ecef_from_geodetic(back);
  EXPECT_LT((p2 - p).norm(), 1e-4) << "lat " << lat_deg << " lon " << lon_deg << " h " << h;
  EXPECT_NEAR(back.h, h, 1e-4);
  EXPECT_NEAR(back.lat, g.lat, 1e-4 / wgs84::kA);
}
}  // namespace

TEST(Frames, EcefGeodeticRoundTrip) {
  for (double h : {0.0, 10000.0, -100.0})
    for (double lat : {0.0, 0.1, 45.0, 55.4853, -33.9, 89.9999, 90.0, -90.0})
      for (double lon : {0.0, 8.4577, 114.17, -179.9}) expect_round_trip(lat, lon, h);
}

TEST(Frames, KnownPoints) {
  const Eigen::Vector3d eq = ecef_from_geodetic({0.0, 0.0, 0.0});
  EXPECT_NEAR(eq.x(), wgs84::kA, 1e-9);
  const Eigen::Vector3d pole = ecef_from_geodetic({90.0 * kDegToRad, 0.0, 10000.0});
  EXPECT_NEAR(pole.z(), wgs84::kB + 10000.0, 1e-6);
  const Geodetic gp = geodetic_from_ecef(Eigen::Vector3d(0.0, 0.0, -wgs84::kB - 5.0));
  EXPECT_NEAR(gp.lat, -90.0 * kDegToRad, 1e-12);
  EXPECT_NEAR(gp.h, 5.0, 1e-6);
  // On the ellipsoid surface tan(geodetic lat) = tan(geocentric lat) / (1 - e^2) (independent relation).
  const double lat_c = 40.0 * kDegToRad, r_dir_x = std::cos(lat_c), r_dir_z = std::sin(lat_c);
  // Radius of the ellipse along the geocentric direction: x^2/a^2 + z^2/b^2 = 1.
  const double rad = 1.0 / std::sqrt(r_dir_x * r_dir_x / (wgs84::kA * wgs84::kA) + r_dir_z * r_dir_z / (wgs84::kB * wgs84::kB));
  const Geodetic s = geodetic_from_ecef(Eigen::Vector3d(rad * r_dir_x, 0.0, rad * r_dir_z));
  EXPECT_NEAR(s.lat, std::atan(std::tan(lat_c) / (1.0 - wgs84::kE2)), 1e-12);
  EXPECT_NEAR(s.h, 0.0, 1e-6);
  // Longitude of the ESBC reference is atan2(y, x).
  const Geodetic esbc = geodetic_from_ecef(Eigen::Vector3d(3582104.7655, 532590.1789, 5232755.1393));
  EXPECT_NEAR(esbc.lon, std::atan2(532590.1789, 3582104.7655), 1e-15);
}

TEST(Frames, EnuAndNedAxes) {
  const double lat = 30.0 * kDegToRad, lon = 60.0 * kDegToRad;
  const Eigen::Matrix3d R = R_enu_ecef(lat, lon);
  EXPECT_LT((R * R.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-14);
  // Up is the ellipsoid normal: moving along +h changes only U.
  const Eigen::Vector3d p0 = ecef_from_geodetic({lat, lon, 0.0});
  const Eigen::Vector3d p1 = ecef_from_geodetic({lat, lon, 2.0});
  const Eigen::Vector3d d = enu_error(p1, p0);
  EXPECT_NEAR(d.x(), 0.0, 1e-9);
  EXPECT_NEAR(d.y(), 0.0, 1e-9);
  EXPECT_NEAR(d.z(), 2.0, 1e-9);
  // A small step north.
  const Eigen::Vector3d pn = ecef_from_geodetic({lat + 1e-6, lon, 0.0});
  const Eigen::Vector3d dn = enu_error(pn, p0);
  EXPECT_GT(dn.y(), 6.0);
  EXPECT_NEAR(dn.x(), 0.0, 1e-6);
  // NED = (N, E, -U).
  const Eigen::Vector3d v(1.0, 2.0, 3.0);
  const Eigen::Vector3d enu = R * v, ned = R_ned_ecef(lat, lon) * v;
  EXPECT_NEAR(ned.x(), enu.y(), 1e-12);
  EXPECT_NEAR(ned.y(), enu.x(), 1e-12);
  EXPECT_NEAR(ned.z(), -enu.z(), 1e-12);
}
