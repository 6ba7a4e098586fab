// Tropospheric mapping functions: GMF (Boehm et al. 2006) and NMF (Niell 1996); see troposphere.hpp.
//
// GMF. With t = sin(lat), the coefficient a of the continued fraction is (Boehm et al. 2006, eq. 1-2)
//   a = a_mean + a_amp cos(2 pi (doy - 28) / 365.25),
//   a_mean, a_amp = 1e-5 * sum_{n=0..9} sum_{m=0..n} P_nm(t) (A_nm cos(m lon) + B_nm sin(m lon)),
// P_nm the unnormalised associated Legendre functions without the Condon-Shortley phase
// (Heiskanen & Moritz 1967, eq. 1-62), coefficients ordered n = 0..9, m = 0..n. doy counts days from
// MJD 44239 (1980-01-01) + 1, and the reference day 28 is Niell's. Hydrostatic b = 0.0029 and
// c = c0 + ((cos(2 pi doy/365.25 + psi) + 1) c11 / 2 + c10) (1 - cos lat), c0 = 0.062,
// (c10, c11, psi) = (0.001, 0.005, 0) north and (0.002, 0.007, pi) south; wet b = 0.00146, c = 0.04391.
// The coefficient tables below are the published GMF coefficients (Boehm et al. 2006 supplement, as
// distributed with the IERS Conventions 2010 software collection, routine GMF). The evaluation code
// is written here from the formulas above; IERS test case reproduced in test/troposphere_test.cpp.
#include <algorithm>
#include <cmath>

#include "gilnav/core/frames.hpp"
#include "gilnav/gnss/troposphere.hpp"

namespace gilnav {

namespace {

constexpr double kMjd19800101 = 44239.0;
constexpr double kMinElevationRad = 1.0 * kDegToRad;

// Niell (1996) height correction coefficients (hydrostatic, per km of height).
constexpr double kHtA = 2.53e-5;
constexpr double kHtB = 5.49e-3;
constexpr double kHtC = 1.14e-3;

// GMF spherical-harmonic coefficients, units 1e-5, index i = n (n + 1) / 2 + m.
constexpr double kAhMean[55] = {
    +1.2517e+02, +8.503e-01, +6.936e-02, -6.760e+00, +1.771e-01,
    +1.130e-02, +5.963e-01, +1.808e-02, +2.801e-03, -1.414e-03,
    -1.212e+00, +9.300e-02, +3.683e-03, +1.095e-03, +4.671e-05,
    +3.959e-01, -3.867e-02, +5.413e-03, -5.289e-04, +3.229e-04,
    +2.067e-05, +3.000e-01, +2.031e-02, +5.900e-03, +4.573e-04,
    -7.619e-05, +2.327e-06, +3.845e-06, +1.182e-01, +1.158e-02,
    +5.445e-03, +6.219e-05, +4.204e-06, -2.093e-06, +1.540e-07,
    -4.280e-08, -4.751e-01, -3.490e-02, +1.758e-03, +4.019e-04,
    -2.799e-06, -1.287e-06, +5.468e-07, +7.580e-08, -6.300e-09,
    -1.160e-01, +8.301e-03, +8.771e-04, +9.955e-05, -1.718e-06,
    -2.012e-06, +1.170e-08, +1.790e-08, -1.300e-09, +1.000e-10,
};
constexpr double kBhMean[55] = {
    +0.000e+00, +0.000e+00, +3.249e-02, +0.000e+00, +3.324e-02,
    +1.850e-02, +0.000e+00, -1.115e-01, +2.519e-02, +4.923e-03,
    +0.000e+00, +2.737e-02, +1.595e-02, -7.332e-04, +1.933e-04,
    +0.000e+00, -4.796e-02, +6.381e-03, -1.599e-04, -3.685e-04,
    +1.815e-05, +0.000e+00, +7.033e-02, +2.426e-03, -1.111e-03,
    -1.357e-04, -7.828e-06, +2.547e-06, +0.000e+00, +5.779e-03,
    +3.133e-03, -5.312e-04, -2.028e-05, +2.323e-07, -9.100e-08,
    -1.650e-08, +0.000e+00, +3.688e-02, -8.638e-04, -8.514e-05,
    -2.828e-05, +5.403e-07, +4.390e-07, +1.350e-08, +1.800e-09,
    +0.000e+00, -2.736e-02, -2.977e-04, +8.113e-05, +2.329e-07,
    +8.451e-07, +4.490e-08, -8.100e-09, -1.500e-09, +2.000e-10,
};
constexpr double kAhAmp[55] = {
    -2.738e-01, -2.837e+00, +1.298e-02, -3.588e-01, +2.413e-02,
    +3.427e-02, -7.624e-01, +7.272e-02, +2.160e-02, -3.385e-03,
    +4.424e-01, +3.722e-02, +2.195e-02, -1.503e-03, +2.426e-04,
    +3.013e-01, +5.762e-02, +1.019e-02, -4.476e-04, +6.790e-05,
    +3.227e-05, +3.123e-01, -3.535e-02, +4.840e-03, +3.025e-06,
    -4.363e-05, +2.854e-07, -1.286e-06, -6.725e-01, -3.730e-02,
    +8.964e-04, +1.399e-04, -3.990e-06, +7.431e-06, -2.796e-07,
    -1.601e-07, +4.068e-02, -1.352e-02, +7.282e-04, +9.594e-05,
    +2.070e-06, -9.620e-08, -2.742e-07, -6.370e-08, -6.300e-09,
    +8.625e-02, -5.971e-03, +4.705e-04, +2.335e-05, +4.226e-06,
    +2.475e-07, -8.850e-08, -3.600e-08, -2.900e-09, +0.000e+00,
};
constexpr double kBhAmp[55] = {
    +0.000e+00, +0.000e+00, -1.136e-01, +0.000e+00, -1.868e-01,
    -1.399e-02, +0.000e+00, -1.043e-01, +1.175e-02, -2.240e-03,
    +0.000e+00, -3.222e-02, +1.333e-02, -2.647e-03, -2.316e-05,
    +0.000e+00, +5.339e-02, +1.107e-02, -3.116e-03, -1.079e-04,
    -1.299e-05, +0.000e+00, +4.861e-03, +8.891e-03, -6.448e-04,
    -1.279e-05, +6.358e-06, -1.417e-07, +0.000e+00, +3.041e-02,
    +1.150e-03, -8.743e-04, -2.781e-05, +6.367e-07, -1.140e-08,
    -4.200e-08, +0.000e+00, -2.982e-02, -3.000e-03, +1.394e-05,
    -3.290e-05, -1.705e-07, +7.440e-08, +2.720e-08, -6.600e-09,
    +0.000e+00, +1.236e-02, -9.981e-04, -3.792e-05, -1.355e-05,
    +1.162e-06, -1.789e-07, +1.470e-08, -2.400e-09, -4.000e-10,
};
constexpr double kAwMean[55] = {
    +5.640e+01, +1.555e+00, -1.011e+00, -3.975e+00, +3.171e-02,
    +1.065e-01, +6.175e-01, +1.376e-01, +4.229e-02, +3.028e-03,
    +1.688e+00, -1.692e-01, +5.478e-02, +2.473e-02, +6.059e-04,
    +2.278e+00, +6.614e-03, -3.505e-04, -6.697e-03, +8.402e-04,
    +7.033e-04, -3.236e+00, +2.184e-01, -4.611e-02, -1.613e-02,
    -1.604e-03, +5.420e-05, +7.922e-05, -2.711e-01, -4.406e-01,
    -3.376e-02, -2.801e-03, -4.090e-04, -2.056e-05, +6.894e-06,
    +2.317e-06, +1.941e+00, -2.562e-01, +1.598e-02, +5.449e-03,
    +3.544e-04, +1.148e-05, +7.503e-06, -5.667e-07, -3.660e-08,
    +8.683e-01, -5.931e-02, -1.864e-03, -1.277e-04, +2.029e-04,
    +1.269e-05, +1.629e-06, +9.660e-08, -1.015e-07, -5.000e-10,
};
constexpr double kBwMean[55] = {
    +0.000e+00, +0.000e+00, +2.592e-01, +0.000e+00, +2.974e-02,
    -5.471e-01, +0.000e+00, -5.926e-01, -1.030e-01, -1.567e-02,
    +0.000e+00, +1.710e-01, +9.025e-02, +2.689e-02, +2.243e-03,
    +0.000e+00, +3.439e-01, +2.402e-02, +5.410e-03, +1.601e-03,
    +9.669e-05, +0.000e+00, +9.502e-02, -3.063e-02, -1.055e-03,
    -1.067e-04, -1.130e-04, +2.124e-05, +0.000e+00, -3.129e-01,
    +8.463e-03, +2.253e-04, +7.413e-05, -9.376e-05, -1.606e-06,
    +2.060e-06, +0.000e+00, +2.739e-01, +1.167e-03, -2.246e-05,
    -1.287e-04, -2.438e-05, -7.561e-07, +1.158e-06, +4.950e-08,
    +0.000e+00, -1.344e-01, +5.342e-03, +3.775e-04, -6.756e-05,
    -1.686e-06, -1.184e-06, +2.768e-07, +2.730e-08, +5.700e-09,
};
constexpr double kAwAmp[55] = {
    +1.023e-01, -2.695e+00, +3.417e-01, -1.405e-01, +3.175e-01,
    +2.116e-01, +3.536e+00, -1.505e-01, -1.660e-02, +2.967e-02,
    +3.819e-01, -1.695e-01, -7.444e-02, +7.409e-03, -6.262e-03,
    -1.836e+00, -1.759e-02, -6.256e-02, -2.371e-03, +7.947e-04,
    +1.501e-04, -8.603e-01, -1.360e-01, -3.629e-02, -3.706e-03,
    -2.976e-04, +1.857e-05, +3.021e-05, +2.248e+00, -1.178e-01,
    +1.255e-02, +1.134e-03, -2.161e-04, -5.817e-06, +8.836e-07,
    -1.769e-07, +7.313e-01, -1.188e-01, +1.145e-02, +1.011e-03,
    +1.083e-04, +2.570e-06, -2.140e-06, -5.710e-08, +2.000e-08,
    -1.632e+00, -6.948e-03, -3.893e-03, +8.592e-04, +7.577e-05,
    +4.539e-06, -3.852e-07, -2.213e-07, -1.370e-08, +5.800e-09,
};
constexpr double kBwAmp[55] = {
    +0.000e+00, +0.000e+00, -8.865e-02, +0.000e+00, -4.309e-01,
    +6.340e-02, +0.000e+00, +1.162e-01, +6.176e-02, -4.234e-03,
    +0.000e+00, +2.530e-01, +4.017e-02, -6.204e-03, +4.977e-03,
    +0.000e+00, -1.737e-01, -5.638e-03, +1.488e-04, +4.857e-04,
    -1.809e-04, +0.000e+00, -1.514e-01, -1.685e-02, +5.333e-03,
    -7.611e-05, +2.394e-05, +8.195e-06, +0.000e+00, +9.326e-02,
    -1.275e-02, -3.071e-04, +5.374e-05, -3.391e-05, -7.436e-06,
    +6.747e-07, +0.000e+00, -8.637e-02, -3.807e-03, -6.833e-04,
    -3.861e-05, -2.268e-05, +1.454e-06, +3.860e-07, -1.068e-07,
    +0.000e+00, -2.658e-02, -1.947e-03, +7.131e-04, -3.506e-05,
    +1.885e-07, +5.792e-07, +3.990e-08, +2.000e-08, -5.700e-09,
};

// Unnormalised associated Legendre functions P_nm(t), n, m <= 9, no Condon-Shortley phase:
// P_mm = (2m - 1) sqrt(1 - t^2) P_{m-1,m-1}; P_{m+1,m} = (2m + 1) t P_mm;
// (n - m) P_nm = (2n - 1) t P_{n-1,m} - (n + m - 1) P_{n-2,m}.
void legendre9(double t, double P[10][10]) {
  const double s = std::sqrt(std::max(0.0, 1.0 - t * t));
  P[0][0] = 1.0;
  for (int m = 1; m <= 9; ++m) P[m][m] = (2.0 * m - 1.0) * s * P[m - 1][m - 1];
  for (int m = 0; m < 9; ++m) P[m + 1][m] = (2.0 * m + 1.0) * t * P[m][m];
  for (int m = 0; m <= 9; ++m) {
    for (int n = m + 2; n <= 9; ++n) {
      P[n][m] = ((2.0 * n - 1.0) * t * P[n - 1][m] - (n + m - 1.0) * P[n - 2][m]) / (n - m);
    }
  }
}

// sum_i (A_i cos(m lon) + B_i sin(m lon)) P_nm * 1e-5.
double harmonic_sum(const double A[55], const double B[55], const double P[10][10], double lon) {
  double sum = 0.0;
  int i = 0;
  for (int n = 0; n <= 9; ++n) {
    for (int m = 0; m <= n; ++m, ++i) {
      sum += P[n][m] * (A[i] * std::cos(m * lon) + B[i] * std::sin(m * lon));
    }
  }
  return sum * 1e-5;
}

// Niell height correction dm/dh per km: 1/sin e - f(e; a_ht, b_ht, c_ht).
double height_correction_per_km(double el) {
  return 1.0 / std::sin(el) - marini_continued_fraction(el, kHtA, kHtB, kHtC);
}

// Linear interpolation in |latitude| over the NMF table nodes 15, 30, ..., 75 deg, clamped outside.
double interp_lat(const double v[5], double abs_lat_deg) {
  if (abs_lat_deg <= 15.0) return v[0];
  if (abs_lat_deg >= 75.0) return v[4];
  const int i = std::min(3, static_cast<int>((abs_lat_deg - 15.0) / 15.0));
  const double f = (abs_lat_deg - 15.0 - 15.0 * i) / 15.0;
  return v[i] * (1.0 - f) + v[i + 1] * f;
}

}  // namespace

double marini_continued_fraction(double el_rad, double a, double b, double c) {
  const double s = std::sin(el_rad);
  return (1.0 + a / (1.0 + b / (1.0 + c))) / (s + a / (s + b / (s + c)));
}

MappingFunctions gmf(double mjd, double lat_rad, double lon_rad, double h_m, double el_rad) {
  const double el = std::max(el_rad, kMinElevationRad);
  const double doy = mjd - kMjd19800101 + 1.0 - 28.0;  // days since Niell's reference day 28
  const double season = std::cos(doy / 365.25 * 2.0 * kPi);

  double P[10][10] = {};
  legendre9(std::sin(lat_rad), P);

  MappingFunctions out;
  // Hydrostatic.
  const double bh = 0.0029;
  const double c0h = 0.062;
  const bool south = lat_rad < 0.0;
  const double phh = south ? kPi : 0.0;
  const double c11h = south ? 0.007 : 0.005;
  const double c10h = south ? 0.002 : 0.001;
  const double ch = c0h + ((std::cos(doy / 365.25 * 2.0 * kPi + phh) + 1.0) * c11h / 2.0 + c10h) * (1.0 - std::cos(lat_rad));
  const double ah = harmonic_sum(kAhMean, kBhMean, P, lon_rad) + harmonic_sum(kAhAmp, kBhAmp, P, lon_rad) * season;
  out.hydrostatic = marini_continued_fraction(el, ah, bh, ch) + height_correction_per_km(el) * h_m * 1e-3;
  // Wet.
  const double aw = harmonic_sum(kAwMean, kBwMean, P, lon_rad) + harmonic_sum(kAwAmp, kBwAmp, P, lon_rad) * season;
  out.wet = marini_continued_fraction(el, aw, 0.00146, 0.04391);
  return out;
}

MappingFunctions niell(double mjd, double lat_rad, double h_m, double el_rad) {
  // Niell (1996) table 3, nodes at |latitude| 15, 30, 45, 60, 75 deg.
  static constexpr double kAAvg[5] = {1.2769934e-3, 1.2683230e-3, 1.2465397e-3, 1.2196049e-3, 1.2045996e-3};
  static constexpr double kBAvg[5] = {2.9153695e-3, 2.9152299e-3, 2.9288445e-3, 2.9022565e-3, 2.9024912e-3};
  static constexpr double kCAvg[5] = {62.610505e-3, 62.837393e-3, 63.721774e-3, 63.824265e-3, 64.258455e-3};
  static constexpr double kAAmp[5] = {0.0, 1.2709626e-5, 2.6523662e-5, 3.4000452e-5, 4.1202191e-5};
  static constexpr double kBAmp[5] = {0.0, 2.1414979e-5, 3.0160779e-5, 7.2562722e-5, 11.723375e-5};
  static constexpr double kCAmp[5] = {0.0, 9.0128400e-5, 4.3497037e-5, 84.795348e-5, 170.37206e-5};
  static constexpr double kAWet[5] = {5.8021897e-4, 5.6794847e-4, 5.8118019e-4, 5.9727542e-4, 6.1641693e-4};
  static constexpr double kBWet[5] = {1.4275268e-3, 1.5138625e-3, 1.4572752e-3, 1.5007428e-3, 1.7599082e-3};
  static constexpr double kCWet[5] = {4.3472961e-2, 4.6729510e-2, 4.3908931e-2, 4.4626982e-2, 5.4736038e-2};

  const double el = std::max(el_rad, kMinElevationRad);
  const double abs_lat_deg = std::fabs(lat_rad) * kRadToDeg;
  // Days since the reference day 28 (northern hemisphere); half a year later in the south.
  double doy = mjd - kMjd19800101 + 1.0 - 28.0;
  if (lat_rad < 0.0) doy += 365.25 / 2.0;
  const double season = std::cos(2.0 * kPi * doy / 365.25);

  const double a = interp_lat(kAAvg, abs_lat_deg) - interp_lat(kAAmp, abs_lat_deg) * season;
  const double b = interp_lat(kBAvg, abs_lat_deg) - interp_lat(kBAmp, abs_lat_deg) * season;
  const double c = interp_lat(kCAvg, abs_lat_deg) - interp_lat(kCAmp, abs_lat_deg) * season;
  MappingFunctions out;
  out.hydrostatic = marini_continued_fraction(el, a, b, c) + height_correction_per_km(el) * h_m * 1e-3;
  out.wet = marini_continued_fraction(el, interp_lat(kAWet, abs_lat_deg), interp_lat(kBWet, abs_lat_deg),
                                      interp_lat(kCWet, abs_lat_deg));
  return out;
}

}  // namespace gilnav
