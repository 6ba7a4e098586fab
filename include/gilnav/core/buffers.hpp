// Work buffers that keep their capacity between steps (the real-time loop allocates nothing once warmed
// up): when one must grow, it grows with headroom, so that a slightly larger sweep or epoch later on
// does not allocate again.
#pragma once

#include <cstddef>

namespace gilnav {

// Room for at least n elements in v; when it has to grow, room for 1.5 n.
template <class Vector>
void reserve_with_headroom(Vector& v, std::size_t n) {
  if (v.capacity() < n) v.reserve(n + n / 2);
}

// Copies src into dst (a vector), reusing dst's memory (growing it with headroom when needed).
template <class Vector>
void assign_with_headroom(Vector& dst, const Vector& src) {
  reserve_with_headroom(dst, src.size());
  dst.assign(src.begin(), src.end());
}

}  // namespace gilnav
