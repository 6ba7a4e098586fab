// Random numbers of the simulator, private to src/sim. Every mapping is written out (no std::
// distributions), so a seed gives the same numbers on every standard library.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace gilnav::sim_random {

constexpr double kTwoPi = 6.283185307179586476925;

// SplitMix64 finaliser (Steele, Lea & Flood 2014): a well-mixed 64-bit hash of x.
inline std::uint64_t mix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// Sequential streams: uniform [0, 1) from the 53 high bits, uniform [a, b), Box-Muller normal (two draws).
inline double uniform01(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }
inline double uniform(std::mt19937_64& g, double a, double b) { return a + (b - a) * uniform01(g); }
inline double gaussian(std::mt19937_64& g) {
  const double u1 = 1.0 - uniform01(g), u2 = uniform01(g);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

// Counter-based draws from a hash h: uniform (0, 1), and a normal from h and mix64(h).
inline double u01(std::uint64_t h) { return (static_cast<double>(h >> 11) + 0.5) * 0x1.0p-53; }
inline double gauss(std::uint64_t h) { return std::sqrt(-2.0 * std::log(u01(h))) * std::cos(kTwoPi * u01(mix64(h))); }

}  // namespace gilnav::sim_random
