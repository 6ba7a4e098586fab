// Decoding the per-point fields of binary point-cloud files (PCD, PLY) into PointXYZIRT: one scalar of
// 1, 2, 4 or 8 bytes of a kind (float, signed, unsigned) in either byte order, and the field slots.
// Private to io/.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "gilnav/io/point_cloud.hpp"

namespace gilnav::point_fields {

// Slots of PointXYZIRT a file field fills.
enum Slot { kX = 0, kY = 1, kZ = 2, kIntensity = 3, kRing = 4, kTime = 5, kNone = -1 };

// kind: 'f' float (size 4 or 8), 'i' signed, 'u' unsigned (size 1, 2, 4, 8).
inline double decode(const unsigned char* p, int size, char kind, bool big_endian) {
  std::uint64_t v = 0;
  for (int i = 0; i < size; ++i) v |= static_cast<std::uint64_t>(p[big_endian ? size - 1 - i : i]) << (8 * i);
  if (kind == 'f') {
    if (size == 4) {
      const auto u = static_cast<std::uint32_t>(v);
      float x;
      std::memcpy(&x, &u, 4);
      return x;
    }
    double x;
    std::memcpy(&x, &v, 8);
    return x;
  }
  if (kind == 'u') return static_cast<double>(v);
  const int bits = 8 * size;  // signed: sign-extend
  const std::int64_t s = bits == 64 ? static_cast<std::int64_t>(v) : static_cast<std::int64_t>(v << (64 - bits)) >> (64 - bits);
  return static_cast<double>(s);
}

// A ring outside 0..65535 (or not finite) is clamped, never an undefined conversion.
inline void assign(PointXYZIRT& p, int slot, double v) {
  switch (slot) {
    case kX: p.x = static_cast<float>(v); break;
    case kY: p.y = static_cast<float>(v); break;
    case kZ: p.z = static_cast<float>(v); break;
    case kIntensity: p.intensity = static_cast<float>(v); break;
    case kRing: p.ring = static_cast<std::uint16_t>(std::clamp(std::isfinite(v) ? v : 0.0, 0.0, 65535.0)); break;
    case kTime: p.time = static_cast<float>(v); break;
    default: break;
  }
}

}  // namespace gilnav::point_fields
