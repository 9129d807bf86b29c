// Fingerprints of earlier versions of a message that logs still hold, for the log readers.
//
// LCM's fingerprint hashes the member names as well as their types, so renaming a field gives a
// type a new fingerprint although its bytes on the wire stay the same. A node on the bus refuses
// the old fingerprint (decode() fails, as for any other type). A log reader (armlog's LogReader,
// which armlog, the run report and the viewer read logs with, and the viewer's log index) calls
// upgrade_legacy_fingerprint() on each payload, so that an old log reads as if it had been
// written with the current messages/*.lcm.
//
// Only versions whose layout the current type keeps byte for byte belong here, or extends only
// by fields appended at the end that are empty variable arrays (a count of 0, all zero bytes):
// the payload is decoded with the current layout, after upgrade_legacy_message has appended
// those bytes. tests/messages/legacy_fingerprint_test.cpp generates each old version from a copy
// of its .lcm file (tests/messages/legacy/) and checks both the fingerprint and that its
// encoding is the current one's after the first 8 bytes (and before the appended ones).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/lyapunov_report_t.hpp"

namespace arm::messages {

/// lyapunov_report_t version 1, which differs from version 2 only in the name of `citation`
/// (same type, same place; messages/README.md, "Versions"). Obtained from lcm-gen 1.3.1's getHash()
/// of that definition (the fingerprint its encoded messages start with); the test recomputes it.
inline constexpr std::int64_t kLyapunovReportV1Fingerprint =
    static_cast<std::int64_t>(0xc410b9cecb71a3a3ULL);

/// arm_state_t version 1, before num_contacts and contacts[] were appended (messages/README.md,
/// "Versions"): a version 1 payload plus 4 zero bytes (num_contacts = 0) is a version 2 payload.
/// From lcm-gen 1.3.1's hash of that definition; the test recomputes it.
inline constexpr std::int64_t kArmStateV1Fingerprint =
    static_cast<std::int64_t>(0xab5886543cbc681aULL);

struct LegacyFingerprint {
  std::int64_t old_fingerprint;  ///< what the old version's messages start with
  std::int64_t fingerprint;      ///< the current type's, which reads them
  const char* type_name;         ///< the current type
  /// zero bytes the current layout has after the old one's (empty appended arrays' counts)
  std::size_t appended_zero_bytes = 0;
};

/// Every earlier version a log may hold that the current types read.
inline std::array<LegacyFingerprint, 2> legacy_fingerprints() {
  return {{{kLyapunovReportV1Fingerprint, arm_msgs::lyapunov_report_t::getHash(),
            arm_msgs::lyapunov_report_t::getTypeName(), 0},
           {kArmStateV1Fingerprint, arm_msgs::arm_state_t::getHash(),
            arm_msgs::arm_state_t::getTypeName(), 4}}};
}

/// The entry whose old fingerprint `data` starts with, or nullptr.
inline const LegacyFingerprint* find_legacy_fingerprint(const std::uint8_t* data,
                                                        std::size_t size) {
  if (data == nullptr || size < 8) return nullptr;
  std::uint64_t got = 0;
  for (std::size_t i = 0; i < 8; ++i) got = (got << 8U) | data[i];
  static const std::array<LegacyFingerprint, 2> known = legacy_fingerprints();
  for (const LegacyFingerprint& l : known) {
    if (got == static_cast<std::uint64_t>(l.old_fingerprint)) return &l;
  }
  return nullptr;
}

/// If `data` starts with the fingerprint of an earlier version listed above whose layout the
/// current one keeps (a rename: no appended bytes), overwrites it with the current type's and
/// returns that entry; otherwise leaves the bytes alone and returns nullptr. Versions with
/// appended fields need upgrade_legacy_message.
inline const LegacyFingerprint* upgrade_legacy_fingerprint(std::uint8_t* data, std::size_t size) {
  const LegacyFingerprint* l = find_legacy_fingerprint(data, size);
  if (l == nullptr || l->appended_zero_bytes != 0) return nullptr;
  const auto now = static_cast<std::uint64_t>(l->fingerprint);
  for (std::size_t i = 0; i < 8; ++i) data[i] = static_cast<std::uint8_t>(now >> (56U - 8U * i));
  return l;
}

/// The same for every listed version: overwrites the fingerprint with the current type's and
/// appends the entry's zero bytes (what the log readers call on each payload). Returns the
/// entry, or nullptr (bytes untouched) when `data` is not an earlier version.
inline const LegacyFingerprint* upgrade_legacy_message(std::vector<std::uint8_t>& data) {
  const LegacyFingerprint* l = find_legacy_fingerprint(data.data(), data.size());
  if (l == nullptr) return nullptr;
  const auto now = static_cast<std::uint64_t>(l->fingerprint);
  for (std::size_t i = 0; i < 8; ++i) data[i] = static_cast<std::uint8_t>(now >> (56U - 8U * i));
  data.insert(data.end(), l->appended_zero_bytes, std::uint8_t{0});
  return l;
}

}  // namespace arm::messages
