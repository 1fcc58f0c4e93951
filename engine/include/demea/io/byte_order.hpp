#pragma once
// The host's byte order, for binary formats that name theirs (PLY, PC2, MDD).
#include <cstdint>
#include <cstring>

namespace demea {

inline bool host_is_little_endian() {
  const uint16_t probe = 1;
  unsigned char first = 0;
  std::memcpy(&first, &probe, 1);
  return first == 1;
}

}  // namespace demea
