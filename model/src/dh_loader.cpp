// Standard Denavit-Hartenberg table -> Model, Koditschek (1987)'s 3.1.2 convention:
//   i-1 F_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i).
// The Model puts each joint's motion first, so body i's frame is DH frame i-1 turned by q_i
// about its z (revolute) or slid along it (prismatic); DH frame i is body i's frame times the
// fixed part Tz(d) Tx(a) Rx(alpha) (revolute) or Tx(a) Rx(alpha) (prismatic), which becomes the
// next joint's origin. COM and inertia rows are given in DH frame i and moved into body i.
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <set>
#include <utility>

#include "arm/model/loaders.hpp"
#include "arm/model/yaml_reading.hpp"

namespace arm::model {

namespace detail {

namespace {

// yaml-cpp keeps both entries of a key written twice and reads the first: the second, which a
// reader of the file takes to be in force, would be ignored. A node reached again through an
// alias (same mark) is walked once, so nested aliases cannot make the walk exponential.
void refuse_duplicate_keys(const YAML::Node& node, const std::string& file, const std::string& key,
                           std::set<std::pair<int, int>>& walked) {
  if (!node.IsMap() && !node.IsSequence()) return;
  if (!walked.insert({node.Mark().line, node.Mark().column}).second) return;
  if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i)
      refuse_duplicate_keys(node[i], file, fmt::format("{}[{}]", key, i), walked);
    return;
  }
  std::map<std::string, int> lines;
  for (const auto& kv : node) {
    if (!kv.first.IsScalar()) continue;  // YamlAt::key_text refuses it where it is read
    const std::string k = kv.first.Scalar();
    std::string path = key;
    if (!path.empty()) path += '.';
    path += k;
    const int line = kv.first.Mark().line + 1;
    if (const auto [it, fresh] = lines.emplace(k, line); !fresh) {
      throw ModelError(fmt::format("{}: key '{}' is given twice (lines {} and {}); give it once",
                                   file, path, it->second, line));
    }
    refuse_duplicate_keys(kv.second, file, path, walked);
  }
}

}  // namespace

}  // namespace detail

YamlAt load_yaml_file(const std::string& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) {
    throw ModelError(fmt::format("{}: is a directory, not a YAML file", file));
  }
  try {
    YamlAt doc{YAML::LoadFile(file), file, ""};
    std::set<std::pair<int, int>> walked;
    detail::refuse_duplicate_keys(doc.node, file, "", walked);
    return doc;
  } catch (const YAML::BadFile&) {
    throw ModelError(fmt::format("{}: cannot open file", file));
  } catch (const YAML::Exception& e) {
    throw ModelError(
        fmt::format("{}: YAML syntax error at line {}: {}", file, e.mark.line + 1, e.msg));
  }
}

namespace {

Eigen::Isometry3d rot_z(double angle) {
  return Eigen::Isometry3d(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()));
}
Eigen::Isometry3d rot_x(double angle) {
  return Eigen::Isometry3d(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX()));
}
Eigen::Isometry3d trans(double x, double z) {
  return Eigen::Isometry3d(Eigen::Translation3d(x, 0.0, z));
}

}  // namespace

Model load_dh_file(const std::filesystem::path& path) {
  const YamlAt doc = load_yaml_file(path.string());
  doc.only_keys({"name", "joints"});  // a misspelt optional key is an error, not a default
  const YamlAt joints = doc.child("joints");
  Model model;
  model.name = doc.has("name") ? doc.child("name").text() : path.stem().string();
  model.frames.push_back(Frame{"base", -1, Eigen::Isometry3d::Identity()});
  Eigen::Isometry3d previous_fixed = Eigen::Isometry3d::Identity();
  const std::size_t n = joints.sequence_size();
  for (std::size_t i = 0; i < n; ++i) {
    const YamlAt row = joints.at(i);
    row.only_keys({"type", "a", "alpha", "d", "theta", "name", "lower", "upper", "velocity",
                   "effort", "mass", "com", "inertia"});
    const std::string type = row.child("type").text();
    if (type != "revolute" && type != "prismatic") {
      throw ModelError(fmt::format("{}: key '{}' must be 'revolute' or 'prismatic', not '{}'",
                                   path.string(), row.path("type"), type));
    }
    const double a = row.number("a");
    const double alpha = row.number("alpha");
    const double d = row.number("d");
    const double theta = row.number("theta");
    Body b;
    b.parent = static_cast<int>(i) - 1;
    b.joint.name = row.has("name") ? row.child("name").text() : fmt::format("joint{}", i + 1);
    b.name = fmt::format("link{}", i + 1);
    b.joint.axis = Eigen::Vector3d::UnitZ();
    Eigen::Isometry3d fixed;
    if (type == "revolute") {
      b.joint.type = JointType::kRevolute;
      b.joint.origin = previous_fixed * rot_z(theta);
      fixed = trans(0.0, d) * trans(a, 0.0) * rot_x(alpha);
    } else {
      b.joint.type = JointType::kPrismatic;
      b.joint.origin = previous_fixed * rot_z(theta) * trans(0.0, d);
      fixed = trans(a, 0.0) * rot_x(alpha);
    }
    b.joint.lower = row.number_or("lower", b.joint.lower);
    b.joint.upper = row.number_or("upper", b.joint.upper);
    for (const char* key : {"velocity", "effort"}) {
      if (row.has(key) && !(row.number(key) > 0.0)) {
        throw ModelError(fmt::format("{}: key '{}' must be > 0, got {}", path.string(),
                                     row.path(key), row.number(key)));
      }
    }
    b.joint.velocity_limit = row.number_or("velocity", b.joint.velocity_limit);
    b.joint.effort_limit = row.number_or("effort", b.joint.effort_limit);
    b.inertial.mass = row.number("mass");
    b.inertial.com = fixed * row.child("com").vector3();
    const YamlAt inertia = row.child("inertia");
    if (inertia.sequence_size() != 6) {
      throw ModelError(fmt::format("{}: key '{}' must be [Ixx, Iyy, Izz, Ixy, Ixz, Iyz]",
                                   path.string(), inertia.key));
    }
    Eigen::Matrix3d i_dh;
    const double ixx = inertia.at(0).number(), iyy = inertia.at(1).number(),
                 izz = inertia.at(2).number(), ixy = inertia.at(3).number(),
                 ixz = inertia.at(4).number(), iyz = inertia.at(5).number();
    i_dh << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
    b.inertial.inertia_com = fixed.linear() * i_dh * fixed.linear().transpose();
    model.bodies.push_back(b);
    model.frames.push_back(Frame{b.name, static_cast<int>(i), Eigen::Isometry3d::Identity()});
    model.frames.push_back(Frame{fmt::format("dh_frame{}", i + 1), static_cast<int>(i), fixed});
    previous_fixed = fixed;
  }
  model.end_effector = static_cast<int>(model.frames.size()) - 1;
  try {
    validate(model);
  } catch (const ModelError& e) {
    throw ModelError(fmt::format("{}: {}", path.string(), e.what()));
  }
  return model;
}

}  // namespace arm::model
