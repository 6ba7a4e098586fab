// Tropospheric delay: a priori zenith delays and mapping functions for PPP.
//
// Zenith delays (troposphere.cpp):
//  - Meteorology from a standard atmosphere at the station height (no grids): pressure from the
//    barometric formula of the 1976 U.S. Standard Atmosphere troposphere layer
//    p = 1013.25 (1 - 2.2557e-5 h)^5.2568 hPa, T = 15 - 6.5e-3 h deg C, water vapour pressure from
//    relative humidity (default 50 %) with a Magnus-type saturation formula. This replaces GPT (which
//    needs grids); the a priori wet delay is only a starting value for the estimated ZWD.
//  - Saastamoinen (1972) hydrostatic delay in the form of Davis et al. (1985):
//      ZHD = 0.0022768 p / (1 - 0.00266 cos(2 phi) - 0.00028 h_km)   [m, p in hPa]
//    and Saastamoinen's wet delay ZWD = 0.002277 (1255 / T + 0.05) e   [m, T in K, e in hPa].
//    Sea level, standard atmosphere, phi = 45 deg: ZHD = 2.3070 m.
//  - Alternatively the latitude/season model of RTCA DO-229 (MOPS) appendix A.4.2.4, the "UNB3"
//    model of Collins & Langley (1997): P, T, e, lapse rates beta, lambda tabulated (mean + annual
//    amplitude) at |lat| 15..75 deg, interpolated, cos(2 pi (doy - 28) / 365.25) season (day 211 in
//    the south); zenith delays at sea level from k1 = 77.604 K/hPa, k2 = 382000 K^2/hPa,
//    Rd = 287.054 J/(kg K), g_m = 9.784 m/s^2, scaled to the height with the lapse rate. This is
//    the grid-free stand-in for GPT-class a priori meteorology.
// Mapping functions (mapping_function.cpp):
//  - GMF (Boehm, Niell, Tregoning, Schuh 2006, GRL 33 L07304): b, c of the continued fraction fixed,
//    a from degree/order 9 spherical harmonics (mean + annual amplitude; coefficients as published
//    with the paper and in the IERS Conventions 2010 software, sec. 9.2), Niell (1996) height
//    correction for the hydrostatic part. IERS Conventions 2010 sec. 9.2 recommends VMF1, or GMF.
//  - NMF (Niell 1996, JGR 101 B2, 3227-3246, table 3): latitude-interpolated coefficients, annual
//    hydrostatic term, same height correction. Provided as a fallback and cross-check.
//  - Gradient mapping of Chen & Herring (1997, JGR 102 B9): m_g = 1 / (sin e tan e + 0.0032);
//    slant gradient delay = m_g (G_N cos az + G_E sin az).
// Slant delay: STD = m_h ZHD + m_w ZWD (+ gradient part); d STD / d ZWD = m_w.
#pragma once

#include "gilnav/core/time.hpp"

namespace gilnav {

struct Meteo {
  double p_hpa = 1013.25;  // total pressure
  double t_k = 288.15;     // temperature
  double e_hpa = 0.0;      // water vapour partial pressure
};

// Standard atmosphere at ellipsoidal/orthometric height h_m (valid -500 m .. 11 km; heights outside
// are clamped to that range), relative humidity in [0, 1].
Meteo standard_atmosphere(double h_m, double rel_humidity = 0.5);

// Saastamoinen zenith hydrostatic delay [m]: p [hPa], geodetic latitude [rad], height [m].
double saastamoinen_zhd_m(double p_hpa, double lat_rad, double h_m);
// Saastamoinen zenith wet delay [m]: temperature [K], water vapour pressure [hPa].
double saastamoinen_zwd_m(double t_k, double e_hpa);

struct ZenithDelays {
  double zhd_m = 0.0;
  double zwd_m = 0.0;
};
// Standard atmosphere + Saastamoinen at a station.
ZenithDelays a_priori_zenith_delays(double lat_rad, double h_m, double rel_humidity = 0.5);

// RTCA MOPS / UNB3 zenith delays at geodetic latitude [rad], height [m] (0 .. ~10 km) and day of year.
ZenithDelays mops_zenith_delays(double lat_rad, double h_m, double day_of_year);

struct MappingFunctions {
  double hydrostatic = 1.0;  // m_h, dimensionless
  double wet = 1.0;          // m_w, = d(slant delay) / d(ZWD)
};

// GMF at modified Julian date mjd (any scale; only the season matters), geodetic latitude/longitude
// [rad], height above mean sea level [m] (ellipsoidal height is acceptable: 100 m error changes m_h
// by < 3e-5 at 5 deg) and elevation [rad]. Elevations below 1 deg are evaluated at 1 deg.
MappingFunctions gmf(double mjd, double lat_rad, double lon_rad, double h_m, double el_rad);
// Niell (1996) mapping functions; same conventions (the wet part depends on latitude only).
MappingFunctions niell(double mjd, double lat_rad, double h_m, double el_rad);

// The normalised continued fraction of Marini (1972) / Herring (1992) in 3 terms, at elevation el:
//   m = (1 + a/(1 + b/(1 + c))) / (sin e + a/(sin e + b/(sin e + c))). Equals 1 at 90 deg.
double marini_continued_fraction(double el_rad, double a, double b, double c);

// Chen & Herring gradient partials: slant delay += d_gn * G_N + d_ge * G_E (G_N, G_E in metres).
struct GradientPartials {
  double d_gn = 0.0;
  double d_ge = 0.0;
};
GradientPartials chen_herring_gradient_partials(double el_rad, double az_rad);

// Slant delay [m] and partials for a PPP estimator that estimates ZWD (and optionally gradients).
struct SlantTropo {
  double delay_m = 0.0;
  double d_zwd = 0.0;  // = m_w
  GradientPartials d_gradient;
  MappingFunctions mf;
};
SlantTropo slant_tropo_delay(const ZenithDelays& zenith, const MappingFunctions& mf, double el_rad,
                             double az_rad, double g_north_m = 0.0, double g_east_m = 0.0);

}  // namespace gilnav
