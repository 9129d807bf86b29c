// The arm_msgs types armlog knows: which channel carries which type, how to check a payload
// before trusting it, the header every standalone type starts with, and field access by name
// for every type (csv, plot, resim), driven by the messages/*.lcm definitions.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "lcm_schema.hpp"

namespace arm::armlog {

/// utime [us], sender_id, seq: the first three fields of every standalone arm_msgs type.
struct Header {
  std::int64_t utime = 0;
  std::int64_t sender_id = 0;
  std::int64_t seq = 0;
};

struct TypeInfo {
  std::string_view name;            ///< "arm_state_t"
  std::string_view channel_suffix;  ///< "ARM_STATE": channels "<prefix>/ARM_STATE" carry it
  std::int64_t fingerprint = 0;
  /// Problem with a payload of this type ("" if none). Types with arrays are checked against
  /// the buffer size before decoding (a corrupted count must not allocate gigabytes); types
  /// marked full_check are then decoded completely, the others only have their header read.
  std::string (*check)(const std::uint8_t* data, int size) = nullptr;
  bool full_check = false;
};

/// Every standalone type of messages/ (embedded ones never travel alone).
const std::vector<TypeInfo>& known_types();
const TypeInfo* type_by_fingerprint(std::int64_t fingerprint);
const TypeInfo* type_by_name(std::string_view name);
/// The type a channel name implies by its last component ("arm1/ARM_STATE" -> arm_state_t).
const TypeInfo* type_by_channel(std::string_view channel);

/// What one event's payload is.
struct Classified {
  const TypeInfo* type = nullptr;  ///< nullptr: a type armlog does not know (not an error)
  std::optional<Header> header;    ///< for known types
  std::string problem;  ///< message-level damage: wrong fingerprint for the channel, bad counts,
                        ///< a payload that does not decode; "" if fine
  bool earlier_version = false;  ///< the problem: a fingerprint of an earlier version of the type
};
Classified classify(std::string_view channel, const std::uint8_t* data, std::size_t size);

// ---- field access ------------------------------------------------------------------------

using Value = std::variant<std::int64_t, double, std::string, std::vector<std::int64_t>,
                           std::vector<double>, std::vector<std::string>>;

/// A decoded message whose fields can be read by name.
class Accessor {
 public:
  virtual ~Accessor() = default;
  Accessor() = default;
  Accessor(const Accessor&) = delete;
  Accessor& operator=(const Accessor&) = delete;
  [[nodiscard]] virtual std::string_view type_name() const = 0;
  [[nodiscard]] virtual const std::vector<std::string>& field_names() const = 0;
  /// Decodes a payload (already checked by classify); false if it does not decode.
  virtual bool decode(const std::uint8_t* data, std::size_t size) = 0;
  /// Field `index` (into field_names()) of the message decoded last.
  [[nodiscard]] virtual Value get(std::size_t index) const = 0;
  /// The message decoded last, as JSON (lcm_schema.hpp's decode_json).
  [[nodiscard]] virtual const Json& message() const = 0;
  /// Its definition in messages/*.lcm.
  [[nodiscard]] virtual const LcmStruct& type() const = 0;
  /// Index of a field, or nullopt.
  [[nodiscard]] std::optional<std::size_t> find(std::string_view name) const;
};

/// An accessor for any standalone type of known_types(), its fields those of its messages/*.lcm
/// definition in order (nested ones as JSON text); nullptr for other names.
std::unique_ptr<Accessor> make_accessor(std::string_view type_name);

/// Bitwise equality (NaN equals NaN with the same bits; -0 differs from +0).
bool same_bits(const Value& a, const Value& b);
/// One value as text: doubles with 17 significant digits (they read back exactly), nan, inf.
std::string to_text(const Value& v);
std::string to_text(double x);

}  // namespace arm::armlog
