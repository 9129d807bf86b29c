// Decoding bus messages without trusting them. lcm-gen's decode() in LCM 1.3.1 throws
// std::length_error on a negative array count and std::bad_alloc on an absurd one, and LCM's
// typed subscribe() lets that escape into its C dispatch; nodes decode raw buffers with this
// instead, so a malformed message becomes a counted refusal, never a crash. The generated decode
// is patched (messages/harden_generated.cmake) to refuse a negative count or one larger than the
// bytes that follow before it resizes, so one decode allocates at most about sizeof(element)
// times the packet's size.
#pragma once

#include <exception>
#include <optional>
#include <string>

namespace arm::messages {

/// Decodes `size` bytes into T. On failure returns nullopt and, if `why` is given, says why.
template <typename T>
std::optional<T> decode(const void* data, int size, std::string* why = nullptr) {
  T msg;
  try {
    if (size < 0 || msg.decode(data, 0, size) != size) {
      if (why != nullptr) {
        *why =
            "truncated, oversized, wrong type (fingerprint), or an array count or string length "
            "that does not fit the buffer";
      }
      return std::nullopt;
    }
  } catch (const std::exception& e) {
    if (why != nullptr) *why = std::string("malformed array length: ") + e.what();
    return std::nullopt;
  }
  return msg;
}

}  // namespace arm::messages
