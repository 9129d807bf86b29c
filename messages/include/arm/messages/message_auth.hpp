// Authenticated bus messages (optional per robot, off by default): an HMAC-SHA256 tag with a
// shared key over a message's own encoding, bound to the channel it travels on. LCM has no
// authentication of its own, so without this any process on the network can command the arm.
//
// What is signed: "arm-sim mac v1", a NUL, the channel name, a NUL, then the message encoded
// (LCM wire format, type fingerprint first) with mac_length = 0 and no mac bytes. The sender id
// and sequence number are inside that encoding, so a forged sender or a changed seq breaks the
// tag, and replays are refused by the receivers' sequence rules (the plant's command gate keeps
// the last seq per sender; the controller does the same for selections). The channel is in the
// tag so that a command recorded for one arm cannot be replayed to another arm with the same key.
//
// The key: 32 bytes, kept in a file as 64 hex digits (e.g. `openssl rand -hex 32 > key`,
// then `chmod 600 key`). The file must not be readable by group or others.
//
// Message types that carry a tag have the fields `int32_t mac_length` (0 or kMacBytes) and
// `byte mac[mac_length]` (arm_command_t, controller_select_t).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace arm::messages {

inline constexpr std::size_t kMacBytes = 32;  // HMAC-SHA256

struct AuthKey {
  std::array<std::uint8_t, 32> bytes{};
};

/// Reads a key file: exactly 64 hex digits, optionally followed by one newline. Returns the key,
/// or an error that names the file and says what is wrong with it (missing, unreadable, readable
/// by group or others, wrong length, a character that is not a hex digit).
std::variant<AuthKey, std::string> load_auth_key(const std::string& path);

/// The tag over `size` bytes of an encoded message (mac_length 0) sent on `channel`.
std::array<std::uint8_t, kMacBytes> message_mac(const AuthKey& key, std::string_view channel,
                                                const std::uint8_t* data, std::size_t size);

enum class AuthResult : std::uint8_t {
  kOk,           ///< the tag matches
  kUnsigned,     ///< mac_length is 0
  kWrongLength,  ///< mac_length is neither 0 nor kMacBytes, or disagrees with mac's size
  kMismatch,     ///< a tag of the right length that does not match (forged, altered or other key)
};

/// One line for a refusal reason, e.g. "unsigned (authentication is on for this robot)".
const char* describe(AuthResult r);

/// The message encoded as it is signed: a copy with mac_length 0 and no mac bytes.
template <typename Msg>
std::vector<std::uint8_t> signed_encoding(Msg m) {
  m.mac_length = 0;
  m.mac.clear();
  std::vector<std::uint8_t> out(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(out.data(), 0, static_cast<int>(out.size()));
  return out;
}

/// Sets m's mac to the tag of m (its other fields as they are now) on `channel`.
template <typename Msg>
void sign(Msg& m, const AuthKey& key, std::string_view channel) {
  const std::vector<std::uint8_t> bytes = signed_encoding(m);
  const auto tag = message_mac(key, channel, bytes.data(), bytes.size());
  m.mac.assign(tag.begin(), tag.end());
  m.mac_length = static_cast<std::int32_t>(kMacBytes);
}

/// Compares in constant time (the comparison does not leak how many bytes matched).
bool tags_equal(const std::uint8_t* a, const std::uint8_t* b, std::size_t size);

/// Checks m's tag against `key` and `channel`.
template <typename Msg>
AuthResult verify(const Msg& m, const AuthKey& key, std::string_view channel) {
  if (m.mac_length == 0 && m.mac.empty()) return AuthResult::kUnsigned;
  if (m.mac_length != static_cast<std::int32_t>(kMacBytes) || m.mac.size() != kMacBytes) {
    return AuthResult::kWrongLength;
  }
  const std::vector<std::uint8_t> bytes = signed_encoding(m);
  const auto tag = message_mac(key, channel, bytes.data(), bytes.size());
  return tags_equal(tag.data(), m.mac.data(), kMacBytes) ? AuthResult::kOk : AuthResult::kMismatch;
}

}  // namespace arm::messages
