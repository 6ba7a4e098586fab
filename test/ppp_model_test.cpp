#include <gtest/gtest.h>

#include "gilnav/core/frames.hpp"
#include "gilnav/gnss/ppp_model.hpp"
#include "gilnav/gnss/satellite_attitude.hpp"
#include "gilnav/gnss/satellite_source.hpp"
#include "gilnav/gnss/signals.hpp"
#include "gilnav/gnss/sun_moon.hpp"

using namespace gilnav;

namespace {

struct Scene {
  GpsTime t = GpsTime::from_week_tow(2111, 360000.0);
  Eigen::Vector3d p_rcv = ecef_from_geodetic({55.49 * kDegToRad, 8.46 * kDegToRad, 60.0});
  SatelliteState st;
  Scene() {
    // A MEO satellite roughly above the receiver, moving east.
    const Eigen::Vector3d up = p_rcv.normalized();
    st.p_ecef = up * 29600e3 + Eigen::Vector3d(0, 3.0e6, 0);
    st.v_ecef = up.cross(Eigen::Vector3d::UnitZ()).normalized() * 3600.0;
  }
};

PppModelOutput eval(const PppModelOptions& opt, SatId sat, const Scene& s) {
  PppModel model(opt, nullptr, "", Eigen::Vector3d::Zero());
  const PppEpochGeometry g = model.begin_epoch(s.t, s.p_rcv);
  PppSatelliteInput in;
  in.sat = sat;
  in.state = &s.st;
  in.f1_hz = freq::kGalE1Hz;
  in.f2_hz = freq::kGalE5aHz;
  in.antex_freq1 = "E01";
  in.antex_freq2 = "E05";
  PppModelOutput out;
  EXPECT_TRUE(model.evaluate(g, in, s.p_rcv, ZenithDelays{2.3, 0.1}, &out));
  return out;
}

}  // namespace

TEST(PppModel, GalileoFallbackPcoIsTheBodyOffsetAlongTheLineOfSight) {
  const Scene s;
  PppModelOptions none;
  none.galileo_fallback_pco_m.clear();
  PppModelOptions conv;  // default conventional offset
  const SatId e{GnssSystem::Galileo, 24};
  const PppModelOutput a = eval(none, e, s), b = eval(conv, e, s);
  EXPECT_FALSE(a.satellite_pco_fallback);
  EXPECT_TRUE(b.satellite_pco_fallback);
  // Expected change: los . (R_ecef_body * pco), body axes from the nominal yaw attitude.
  const SatelliteAxes ax = nominal_yaw_attitude(s.st.p_ecef, s.st.v_ecef, sun_position_ecef(s.t));
  const auto& c = conv.galileo_fallback_pco_m;
  const Eigen::Vector3d pco = c[0] * ax.ex + c[1] * ax.ey + c[2] * ax.ez;
  EXPECT_NEAR(b.range_m - a.range_m, a.los_ecef.dot(pco), 1e-4);
  EXPECT_LT(b.range_m - a.range_m, -0.5);  // z points to the Earth: the range shortens by about z
  // A GPS satellite (no ANTEX given) gets no Galileo offset.
  const SatId g{GnssSystem::GPS, 5};
  EXPECT_NEAR(eval(conv, g, s).range_m, eval(none, g, s).range_m, 1e-9);
  EXPECT_FALSE(eval(conv, g, s).satellite_pco_fallback);
}
