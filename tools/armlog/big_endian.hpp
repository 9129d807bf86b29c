// Big-endian integers from raw bytes: the byte order of LCM's log format (eventlog.c) and of
// lcm-gen's encoding. Shared by armlog's log reader and its message accessors.
#pragma once

#include <cstdint>

namespace arm::armlog {

inline std::uint32_t be32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}

inline std::uint64_t be64(const std::uint8_t* p) {
  return (std::uint64_t{be32(p)} << 32) | std::uint64_t{be32(p + 4)};
}

}  // namespace arm::armlog
