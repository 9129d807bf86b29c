// The bus types as messages/*.lcm define them (generated at build time by lcm_schema.py, so a
// field added or renamed there reaches every column and schema without an edit here), a decoder
// of any of them into JSON driven by those definitions, the columns csv flattens a message into,
// and the JSON Schema of each type (for MCAP).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <variant>
#include <vector>

namespace arm::armlog {

using Json = nlohmann::ordered_json;

struct LcmStruct;

struct LcmField {
  std::string name;
  std::string type;  ///< "double", "int32_t", "string", "boolean", "byte", ... or a struct name
  /// Dimensions, outermost first: a fixed length or the name of an earlier integer field.
  std::vector<std::variant<std::int64_t, std::string>> dims;
  std::string unit;         ///< from "// [unit] ..." ("-" dimensionless); "" if none given
  std::string description;  ///< the rest of the trailing comment
  const LcmStruct* nested = nullptr;  ///< the struct type, for a struct-typed field
};

struct LcmConstant {
  std::string name, type, unit, description;
  double value = 0.0;
};

struct LcmStruct {
  std::string name;  ///< "arm_state_t"
  std::string package;
  bool embedded = false;  ///< travels only inside another type
  std::string doc;
  std::vector<LcmConstant> constants;
  std::vector<LcmField> fields;
};

/// Every type of messages/*.lcm.
const std::vector<LcmStruct>& lcm_structs();
/// nullptr if unknown.
const LcmStruct* lcm_struct(std::string_view name);

/// The type fingerprint lcm-gen computes from the same definition (names, primitive types and
/// dimensions of the fields, nested types' fingerprints): equal to the generated getHash() when
/// this description and lcm-gen read the .lcm file alike.
std::int64_t lcm_fingerprint(const LcmStruct& type);

/// A message (with its 8-byte fingerprint, which must be lcm_fingerprint(type)) as a JSON object,
/// fields in wire order: integers as numbers, booleans as true/false, doubles as numbers
/// (non-finite ones as NaN/inf values, which nlohmann writes as null), strings as strings, byte
/// arrays as arrays of numbers, nested structs as objects. Throws std::runtime_error on a short
/// buffer, a negative count, trailing bytes or another fingerprint.
Json decode_json(const LcmStruct& type, const std::uint8_t* data, std::size_t size);

/// One CSV column of a message: its path ("q[1]", "knots[0].q[2]", "utime") and its text
/// (doubles with 17 significant digits, booleans 0/1, strings unquoted).
struct FlatCell {
  std::string path;
  std::string text;
};
std::vector<FlatCell> flatten(const LcmStruct& type, const Json& message);

/// The JSON Schema (draft 2020-12) of a type, as Foxglove reads it: "title" the type
/// ("arm_msgs.arm_state_t"), per field "type", arrays with "items" (and min/maxItems when
/// fixed), nested structs inline, and "description" with the unit first ("[rad] measured ...").
/// Doubles may be null (non-finite).
Json json_schema(const LcmStruct& type);

}  // namespace arm::armlog
