// Reading YAML values with errors that name the file and the key path. Shared by the model's
// loaders and every configuration reader above them (the nodes' sections of a scenario, the
// plant's options, objective files): each error is a ModelError whose text is
//   <file>: key '<path>': <reason>        e.g. x.yaml: key 'controller.gains.kp': must be > 0, got
//   -1
#pragma once

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <initializer_list>
#include <string>
#include <vector>

#include "arm/model/model.hpp"

namespace arm::model {

/// A YAML node together with where it came from, for error messages.
// YAML::Node's assignment may throw; YamlAt is a value type used only while loading files.
struct YamlAt {  // NOLINT(bugprone-exception-escape)
  YAML::Node node;
  std::string file;
  std::string key;  ///< dotted path from the document root, e.g. "actuators[2].motor"

  [[nodiscard]] bool has(const std::string& k) const { return node.IsMap() && node[k]; }

  [[nodiscard]] YamlAt child(const std::string& k) const {
    if (!node.IsMap() || !node[k]) {
      throw ModelError(fmt::format("{}: key '{}' is missing", file, path(k)));
    }
    return {node[k], file, path(k)};
  }

  [[nodiscard]] YamlAt at(std::size_t i) const {
    return {node[i], file, fmt::format("{}[{}]", key, i)};
  }

  [[nodiscard]] std::string path(const std::string& k) const {
    return key.empty() ? k : key + "." + k;
  }

  [[nodiscard]] double number() const {
    try {
      const double v = node.as<double>();
      if (!std::isfinite(v)) throw YAML::Exception(node.Mark(), "not finite");
      return v;
    } catch (const YAML::Exception&) {
      throw ModelError(fmt::format("{}: key '{}' must be a finite number (line {})", file, key,
                                   node.Mark().line + 1));
    }
  }

  [[nodiscard]] std::string text() const {
    if (!node.IsScalar()) {
      throw ModelError(fmt::format("{}: key '{}' must be a string", file, key));
    }
    return node.as<std::string>();
  }

  [[nodiscard]] double number(const std::string& k) const { return child(k).number(); }
  [[nodiscard]] double number_or(const std::string& k, double fallback) const {
    return has(k) ? child(k).number() : fallback;
  }

  [[nodiscard]] Eigen::Vector3d vector3() const {
    if (!node.IsSequence() || node.size() != 3) {
      throw ModelError(fmt::format("{}: key '{}' must be a list of 3 numbers", file, key));
    }
    return {at(0).number(), at(1).number(), at(2).number()};
  }

  /// The text of a key of this mapping; a key that is not a scalar (`? [a, b]`, `{x: 1}: 2`)
  /// is an error naming this mapping and the key's line (yaml-cpp would throw a bare
  /// conversion error).
  [[nodiscard]] std::string key_text(const YAML::Node& k) const {
    if (!k.IsScalar()) {
      throw ModelError(fmt::format("{}: key '{}' has a key that is not a name (line {})", file,
                                   key.empty() ? "(top)" : key, k.Mark().line + 1));
    }
    return k.as<std::string>();
  }

  /// Throws naming the first key of this mapping that is not in `allowed`.
  void only_keys(std::initializer_list<const char*> allowed) const {
    if (!node.IsMap()) {
      throw ModelError(
          fmt::format("{}: key '{}' must be a mapping", file, key.empty() ? "(top)" : key));
    }
    for (const auto& kv : node) {
      const std::string k = key_text(kv.first);
      bool ok = false;
      for (const char* a : allowed) ok = ok || k == a;
      if (!ok) {
        std::string list;
        for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        throw ModelError(fmt::format("{}: unknown key '{}' (line {}); allowed here: {}", file,
                                     path(k), kv.first.Mark().line + 1, list));
      }
    }
  }

  [[nodiscard]] bool boolean() const {
    try {
      return node.as<bool>();
    } catch (const YAML::Exception&) {
      throw ModelError(fmt::format("{}: key '{}' must be true or false (line {})", file, key,
                                   node.Mark().line + 1));
    }
  }

  [[nodiscard]] std::size_t sequence_size() const {
    if (!node.IsSequence()) {
      throw ModelError(fmt::format("{}: key '{}' must be a list", file, key));
    }
    return node.size();
  }

  /// Throws ModelError "<file>: key '<key>': <reason>".
  [[noreturn]] void fail(const std::string& reason) const {
    throw ModelError(fmt::format("{}: key '{}': {}", file, key.empty() ? "(top)" : key, reason));
  }

  /// A finite number > 0.
  [[nodiscard]] double positive() const {
    const double v = number();
    if (!(v > 0.0)) fail(fmt::format("must be > 0, got {}", v));
    return v;
  }

  /// A finite number >= 0.
  [[nodiscard]] double non_negative() const {
    const double v = number();
    if (v < 0.0) fail(fmt::format("must be >= 0, got {}", v));
    return v;
  }

  /// A whole number in [lo, hi] (`what` names the unit: "cycles", "states").
  [[nodiscard]] long whole(long lo, long hi, const std::string& what) const {
    const double v = number();
    if (v != std::floor(v) || v < static_cast<double>(lo) || v > static_cast<double>(hi)) {
      fail(fmt::format("must be a whole number of {} in [{}, {}], got {}", what, lo, hi, v));
    }
    return static_cast<long>(v);
  }

  /// A list of `dof` finite numbers, one per joint of robot `robot` (its name, for the message).
  [[nodiscard]] std::vector<double> joint_vector(int dof, const std::string& robot) const {
    if (!node.IsSequence()) fail(fmt::format("must be a list of {} numbers [rad]", dof));
    if (static_cast<int>(node.size()) != dof) {
      fail(fmt::format("has {} entries but robot '{}' has {} joints", node.size(), robot, dof));
    }
    std::vector<double> out;
    out.reserve(node.size());
    for (std::size_t i = 0; i < node.size(); ++i) out.push_back(at(i).number());
    return out;
  }
};

/// Parses a YAML file; syntax errors become ModelError naming file and line, and a key given
/// twice in one mapping is an error naming both lines.
YamlAt load_yaml_file(const std::string& file);

}  // namespace arm::model
