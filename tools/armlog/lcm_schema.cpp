#include "lcm_schema.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace arm::armlog {

extern const char* const kLcmSchemaJson[];  // lcm_schema_data.cpp, generated; pieces, then null

namespace {

std::vector<LcmStruct> load() {
  std::string text;
  for (const char* const* p = kLcmSchemaJson; *p != nullptr; ++p) text += *p;
  const Json doc = Json::parse(text);
  std::vector<LcmStruct> out;
  for (const Json& t : doc.at("types")) {
    LcmStruct s;
    s.name = t.at("name").get<std::string>();
    s.package = t.at("package").get<std::string>();
    s.embedded = t.at("embedded").get<bool>();
    s.doc = t.at("doc").get<std::string>();
    for (const Json& c : t.at("constants")) {
      s.constants.push_back(
          LcmConstant{c.at("name").get<std::string>(), c.at("type").get<std::string>(),
                      c.at("unit").get<std::string>(), c.at("description").get<std::string>(),
                      c.at("value").get<double>()});
    }
    for (const Json& f : t.at("fields")) {
      LcmField field;
      field.name = f.at("name").get<std::string>();
      field.type = f.at("type").get<std::string>();
      field.unit = f.at("unit").get<std::string>();
      field.description = f.at("description").get<std::string>();
      for (const Json& d : f.at("dims")) {
        if (d.is_number_integer()) {
          field.dims.emplace_back(d.get<std::int64_t>());
        } else {
          field.dims.emplace_back(d.get<std::string>());
        }
      }
      s.fields.push_back(std::move(field));
    }
    out.push_back(std::move(s));
  }
  for (LcmStruct& s : out) {
    for (LcmField& f : s.fields) {
      for (const LcmStruct& n : out) {
        if (n.name == f.type) f.nested = &n;
      }
    }
  }
  return out;
}

struct Reader {
  const std::uint8_t* data;
  std::size_t size;
  std::size_t pos = 8;  // after the fingerprint

  const std::uint8_t* take(std::size_t n, const std::string& what) {
    if (size - pos < n) {
      throw std::runtime_error(fmt::format("{} needs {} bytes at byte {}, but only {} follow", what,
                                           n, pos, size - pos));
    }
    const std::uint8_t* p = data + pos;
    pos += n;
    return p;
  }
  std::uint64_t be(std::size_t n, const std::string& what) {
    const std::uint8_t* p = take(n, what);
    std::uint64_t u = 0;
    for (std::size_t i = 0; i < n; ++i) u = (u << 8) | p[i];
    return u;
  }
};

Json primitive(const std::string& type, Reader& r, const std::string& what) {
  if (type == "int8_t") return static_cast<std::int8_t>(r.be(1, what));
  if (type == "int16_t") return static_cast<std::int16_t>(r.be(2, what));
  if (type == "int32_t") return static_cast<std::int32_t>(r.be(4, what));
  if (type == "int64_t") return static_cast<std::int64_t>(r.be(8, what));
  if (type == "byte") return static_cast<std::uint8_t>(r.be(1, what));
  if (type == "boolean") return r.be(1, what) != 0;
  if (type == "float")
    return static_cast<double>(std::bit_cast<float>(static_cast<std::uint32_t>(r.be(4, what))));
  if (type == "double") return std::bit_cast<double>(r.be(8, what));
  if (type == "string") {
    const auto len = static_cast<std::int32_t>(r.be(4, what));
    if (len < 1) throw std::runtime_error(fmt::format("{}: string length {}", what, len));
    const std::uint8_t* p = r.take(static_cast<std::size_t>(len), what);
    return std::string(reinterpret_cast<const char*>(p), static_cast<std::size_t>(len) - 1);
  }
  throw std::runtime_error(fmt::format("{}: unknown type '{}'", what, type));
}

Json decode_struct(const LcmStruct& s, Reader& r, const std::string& path);

Json decode_value(const LcmField& f, Reader& r, const std::string& what) {
  if (f.nested != nullptr) return decode_struct(*f.nested, r, what);
  return primitive(f.type, r, what);
}

Json decode_dims(const LcmField& f, const Json& so_far, std::size_t dim, Reader& r,
                 const std::string& what) {
  if (dim == f.dims.size()) return decode_value(f, r, what);
  std::int64_t n = 0;
  if (const auto* fixed = std::get_if<std::int64_t>(&f.dims[dim])) {
    n = *fixed;
  } else {
    n = so_far.at(std::get<std::string>(f.dims[dim])).get<std::int64_t>();
  }
  if (n < 0) throw std::runtime_error(fmt::format("{}: count {} is negative", what, n));
  if (static_cast<std::uint64_t>(n) > r.size - r.pos) {
    throw std::runtime_error(
        fmt::format("{}: count {} is more than the {} bytes that follow", what, n, r.size - r.pos));
  }
  Json a = Json::array();
  for (std::int64_t i = 0; i < n; ++i) {
    a.push_back(decode_dims(f, so_far, dim + 1, r, fmt::format("{}[{}]", what, i)));
  }
  return a;
}

Json decode_struct(const LcmStruct& s, Reader& r, const std::string& path) {
  Json o = Json::object();
  for (const LcmField& f : s.fields) {
    const std::string what = path.empty() ? f.name : path + "." + f.name;
    o[f.name] = decode_dims(f, o, 0, r, what);
  }
  return o;
}

// As message_types.hpp's to_text: 17 significant digits read back to the same double.
std::string number_text(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return fmt::format("{:.17g}", x);
}

std::string primitive_text(const std::string& type, const Json& v) {
  if (v.is_boolean()) return v.get<bool>() ? "1" : "0";
  if (v.is_string()) return v.get<std::string>();
  if (type == "double" || type == "float") return number_text(v.get<double>());
  if (v.is_number_unsigned()) return fmt::format("{}", v.get<std::uint64_t>());
  return fmt::format("{}", v.get<std::int64_t>());
}

void flatten_into(const LcmStruct& s, const Json& o, const std::string& prefix,
                  std::vector<FlatCell>& out);

void flatten_value(const LcmField& f, const Json& v, std::size_t dim, const std::string& path,
                   std::vector<FlatCell>& out) {
  if (dim < f.dims.size()) {
    for (std::size_t i = 0; i < v.size(); ++i)
      flatten_value(f, v[i], dim + 1, fmt::format("{}[{}]", path, i), out);
    return;
  }
  if (f.nested != nullptr) {
    flatten_into(*f.nested, v, path + ".", out);
    return;
  }
  out.push_back(FlatCell{path, primitive_text(f.type, v)});
}

void flatten_into(const LcmStruct& s, const Json& o, const std::string& prefix,
                  std::vector<FlatCell>& out) {
  for (const LcmField& f : s.fields) flatten_value(f, o.at(f.name), 0, prefix + f.name, out);
}

std::string described(const std::string& unit, const std::string& description) {
  if (unit.empty()) return description;
  return fmt::format("[{}] {}", unit, description);
}

Json schema_of_value(const LcmField& f) {
  Json j = Json::object();
  if (f.nested != nullptr) return json_schema(*f.nested);
  if (f.type == "double" || f.type == "float") {
    j["type"] = Json::array({"number", "null"});  // non-finite values are written as null
  } else if (f.type == "string") {
    j["type"] = "string";
  } else if (f.type == "boolean") {
    j["type"] = "boolean";
  } else {
    j["type"] = "integer";
  }
  return j;
}

bool is_primitive(const std::string& t) {
  return t == "int8_t" || t == "int16_t" || t == "int32_t" || t == "int64_t" || t == "float" ||
         t == "double" || t == "string" || t == "boolean" || t == "byte";
}

// lcm-gen's hash steps (lcmgen.c): v = ((v << 8) ^ (v >> 55)) + c, on a signed 64-bit v with an
// arithmetic shift and c a signed char; computed unsigned here to avoid signed overflow.
std::uint64_t hash_update(std::uint64_t v, int c) {
  const auto sv = static_cast<std::int64_t>(v);
  const auto shifted = static_cast<std::uint64_t>(sv >> 55);
  return ((v << 8) ^ shifted) + static_cast<std::uint64_t>(static_cast<std::int64_t>(c));
}
std::uint64_t hash_string(std::uint64_t v, const std::string& s) {
  v = hash_update(v, static_cast<int>(s.size()));
  for (char c : s) v = hash_update(v, static_cast<signed char>(c));
  return v;
}

std::uint64_t base_hash(const LcmStruct& s) {
  std::uint64_t v = 0x12345678;
  for (const LcmField& f : s.fields) {
    v = hash_string(v, f.name);
    if (is_primitive(f.type)) v = hash_string(v, f.type);
    v = hash_update(v, static_cast<int>(f.dims.size()));
    for (const auto& d : f.dims) {
      if (const auto* fixed = std::get_if<std::int64_t>(&d)) {
        v = hash_update(v, 0);  // LCM_CONST
        v = hash_string(v, std::to_string(*fixed));
      } else {
        v = hash_update(v, 1);  // LCM_VAR
        v = hash_string(v, std::get<std::string>(d));
      }
    }
  }
  return v;
}

// As the generated _computeHash: the base hash plus every struct-typed member's, rotated left by
// one; a type already on the path counts 0 (recursive definitions).
std::uint64_t compute_hash(const LcmStruct& s, std::vector<const LcmStruct*>& path) {
  if (std::find(path.begin(), path.end(), &s) != path.end()) return 0;
  path.push_back(&s);
  std::uint64_t h = base_hash(s);
  for (const LcmField& f : s.fields) {
    if (f.nested != nullptr) h += compute_hash(*f.nested, path);
  }
  path.pop_back();
  return (h << 1) + ((h >> 63) & 1u);
}

}  // namespace

std::int64_t lcm_fingerprint(const LcmStruct& type) {
  std::vector<const LcmStruct*> path;
  return static_cast<std::int64_t>(compute_hash(type, path));
}

const std::vector<LcmStruct>& lcm_structs() {
  static const std::vector<LcmStruct> structs = load();
  return structs;
}

const LcmStruct* lcm_struct(std::string_view name) {
  for (const LcmStruct& s : lcm_structs()) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

Json decode_json(const LcmStruct& type, const std::uint8_t* data, std::size_t size) {
  if (size < 8) throw std::runtime_error(fmt::format("{} bytes has no fingerprint", size));
  std::uint64_t fp = 0;
  for (int i = 0; i < 8; ++i) fp = (fp << 8) | data[i];
  if (static_cast<std::int64_t>(fp) != lcm_fingerprint(type)) {
    throw std::runtime_error(fmt::format("type fingerprint {:#018x} is not {}'s", fp, type.name));
  }
  Reader r{data, size};
  Json o = decode_struct(type, r, "");
  if (r.pos != size) {
    throw std::runtime_error(
        fmt::format("{} bytes follow the last field of {}", size - r.pos, type.name));
  }
  return o;
}

std::vector<FlatCell> flatten(const LcmStruct& type, const Json& message) {
  std::vector<FlatCell> out;
  flatten_into(type, message, "", out);
  return out;
}

Json json_schema(const LcmStruct& type) {
  Json j = Json::object();
  j["$schema"] = "https://json-schema.org/draft/2020-12/schema";
  j["title"] = type.package.empty() ? type.name : type.package + "." + type.name;
  if (!type.doc.empty()) j["description"] = type.doc;
  j["type"] = "object";
  Json props = Json::object();
  Json required = Json::array();
  for (const LcmField& f : type.fields) {
    Json p = schema_of_value(f);
    for (std::size_t k = f.dims.size(); k-- > 0;) {  // innermost dimension first
      Json a = Json::object();
      a["type"] = "array";
      a["items"] = std::move(p);
      if (const auto* fixed = std::get_if<std::int64_t>(&f.dims[k])) {
        a["minItems"] = *fixed;
        a["maxItems"] = *fixed;
      }
      p = std::move(a);
    }
    if (f.nested != nullptr && f.dims.empty()) p.erase("$schema");
    if (p.contains("items") && p["items"].contains("$schema")) p["items"].erase("$schema");
    const std::string d = described(f.unit, f.description);
    if (!d.empty()) p["description"] = d;
    props[f.name] = std::move(p);
    required.push_back(f.name);
  }
  j["properties"] = std::move(props);
  j["required"] = std::move(required);
  return j;
}

}  // namespace arm::armlog
