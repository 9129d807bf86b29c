// Fingerprints of earlier versions of a message that logs still hold, for the log readers.
//
// LCM's fingerprint hashes the member names as well as their types, so renaming a field gives a
// type a new fingerprint although its bytes on the wire stay the same. A node on the bus refuses
// the old fingerprint (decode() fails, as for any other type). A log reader (armlog's LogReader,
// which armlog, the run report and the viewer read logs with, and the viewer's log index) calls
// upgrade_legacy_fingerprint() on each payload, so that an old log reads as if it had been
// written with the current messages/*.lcm.
//
// Only versions whose layout the current type keeps byte for byte belong here: the payload is
// decoded with the current layout. tests/messages/legacy_fingerprint_test.cpp generates each old
// version from a copy of its .lcm file (tests/messages/legacy/) and checks both the fingerprint
// and that its encoding is the current one's after the first 8 bytes.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "arm_msgs/lyapunov_report_t.hpp"

namespace arm::messages {

/// lyapunov_report_t version 1, which differs from version 2 only in the name of `citation`
/// (same type, same place; messages/README.md, "Versions"). Obtained from lcm-gen 1.3.1's getHash()
/// of that definition (the fingerprint its encoded messages start with); the test recomputes it.
inline constexpr std::int64_t kLyapunovReportV1Fingerprint =
    static_cast<std::int64_t>(0xc410b9cecb71a3a3ULL);

struct LegacyFingerprint {
  std::int64_t old_fingerprint;  ///< what the old version's messages start with
  std::int64_t fingerprint;      ///< the current type's, which reads them
  const char* type_name;         ///< the current type
};

/// Every earlier version a log may hold that the current types read unchanged.
inline std::array<LegacyFingerprint, 1> legacy_fingerprints() {
  return {{{kLyapunovReportV1Fingerprint, arm_msgs::lyapunov_report_t::getHash(),
            arm_msgs::lyapunov_report_t::getTypeName()}}};
}

/// If `data` starts with the fingerprint of an earlier version listed above, overwrites it with
/// the current type's and returns that entry; otherwise leaves the bytes alone and returns
/// nullptr.
inline const LegacyFingerprint* upgrade_legacy_fingerprint(std::uint8_t* data, std::size_t size) {
  if (data == nullptr || size < 8) return nullptr;
  std::uint64_t got = 0;
  for (std::size_t i = 0; i < 8; ++i) got = (got << 8U) | data[i];
  static const std::array<LegacyFingerprint, 1> known = legacy_fingerprints();
  for (const LegacyFingerprint& l : known) {
    if (got != static_cast<std::uint64_t>(l.old_fingerprint)) continue;
    const auto now = static_cast<std::uint64_t>(l.fingerprint);
    for (std::size_t i = 0; i < 8; ++i) data[i] = static_cast<std::uint8_t>(now >> (56U - 8U * i));
    return &l;
  }
  return nullptr;
}

}  // namespace arm::messages
