// Robot files (launch/robots/<name>.yaml): which model to load, gravity, and actuator data.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "arm/model/loaders.hpp"
#include "arm/model/yaml_reading.hpp"

namespace arm::model {

namespace {

void require_non_negative(const YamlAt& at, const std::string& key, double v) {
  if (v < 0.0) {
    throw ModelError(fmt::format("{}: key '{}' must be >= 0, got {}", at.file, at.path(key), v));
  }
}

double non_negative(const YamlAt& at, const std::string& key) {
  const double v = at.number(key);
  require_non_negative(at, key, v);
  return v;
}

ActuatorSpec read_actuator(const YamlAt& a) {
  a.only_keys({"joint", "gear_ratio", "motor", "transmission", "friction", "limits"});
  ActuatorSpec spec;
  spec.joint = a.child("joint").text();
  spec.gear_ratio = a.number_or("gear_ratio", 1.0);
  if (!(spec.gear_ratio > 0.0)) {
    throw ModelError(fmt::format("{}: key '{}' must be > 0, got {}", a.file, a.path("gear_ratio"),
                                 spec.gear_ratio));
  }
  if (a.has("motor")) {
    const YamlAt m = a.child("motor");
    m.only_keys({"torque_constant", "back_emf_constant", "armature_resistance",
                 "armature_inductance", "rotor_inertia"});
    MotorSpec motor;
    motor.torque_constant = non_negative(m, "torque_constant");
    motor.back_emf_constant = non_negative(m, "back_emf_constant");
    motor.armature_resistance = non_negative(m, "armature_resistance");
    motor.armature_inductance =
        m.has("armature_inductance") ? non_negative(m, "armature_inductance") : 0.0;
    motor.rotor_inertia = non_negative(m, "rotor_inertia");
    if (motor.armature_resistance == 0.0) {
      throw ModelError(
          fmt::format("{}: key '{}' must be > 0", m.file, m.path("armature_resistance")));
    }
    spec.motor = motor;
  }
  if (a.has("transmission")) {
    const YamlAt t = a.child("transmission");
    t.only_keys({"stiffness", "damping"});
    spec.transmission = TransmissionSpec{non_negative(t, "stiffness"), non_negative(t, "damping")};
  }
  if (a.has("friction")) {
    const YamlAt f = a.child("friction");
    f.only_keys({"viscous", "coulomb", "coulomb_positive", "coulomb_negative", "stiction",
                 "stribeck_velocity"});
    FrictionSpec friction;
    friction.viscous = f.has("viscous") ? non_negative(f, "viscous") : 0.0;
    if (f.has("coulomb")) {
      friction.coulomb_positive = friction.coulomb_negative = non_negative(f, "coulomb");
    } else {
      friction.coulomb_positive =
          f.has("coulomb_positive") ? non_negative(f, "coulomb_positive") : 0.0;
      friction.coulomb_negative =
          f.has("coulomb_negative") ? non_negative(f, "coulomb_negative") : 0.0;
    }
    friction.stiction = f.has("stiction") ? non_negative(f, "stiction") : 0.0;
    friction.stribeck_velocity =
        f.has("stribeck_velocity") ? non_negative(f, "stribeck_velocity") : 0.0;
    spec.friction = friction;
  }
  if (a.has("limits")) {
    const YamlAt l = a.child("limits");
    l.only_keys({"voltage", "current", "torque"});
    for (const char* key : {"voltage", "current", "torque"}) {
      if (!l.has(key)) continue;
      const double v = l.number(key);
      if (!(v > 0.0)) {
        throw ModelError(fmt::format("{}: key '{}' must be > 0, got {}", l.file, l.path(key), v));
      }
      (std::string(key) == "voltage"   ? spec.limits.voltage
       : std::string(key) == "current" ? spec.limits.current
                                       : spec.limits.torque) = v;
    }
  }
  return spec;
}

// A bare URDF as the robot (model/README.md, "A bare URDF as a robot"): the URDF's model and,
// for every joint, the default actuator data: an ideal joint-torque source (gear ratio 1, no
// motor, rigid transmission, no friction) saturated at the URDF's <limit effort> (none for an
// effort of 0 or none given). Gravity is the model's default, 9.81 m/s^2 along -z of the base
// frame. Every report marks it ASSUMED.
RobotDescription load_bare_urdf(const std::filesystem::path& file) {
  RobotDescription out;
  out.file = file;
  out.description_file = file;
  out.model = load_urdf_file(file);
  out.actuators_assumed = true;
  out.description =
      fmt::format("bare URDF {}: actuator data ASSUMED (defaults)", file.filename().string());
  for (const Body& b : out.model.bodies) {
    ActuatorSpec spec;
    spec.joint = b.joint.name;
    spec.gear_ratio = 1.0;
    if (std::isfinite(b.joint.effort_limit)) spec.limits.torque = b.joint.effort_limit;
    out.actuators.push_back(spec);
  }
  return out;
}

}  // namespace

RobotDescription load_robot(const std::string& name_or_path,
                            const std::vector<std::filesystem::path>& search_dirs) {
  std::filesystem::path file(name_or_path);
  if (file.extension() == ".urdf") return load_bare_urdf(file);
  if (file.extension() != ".yaml" && file.extension() != ".yml") {
    std::string tried;
    bool found = false;
    for (const auto& dir : search_dirs) {
      const auto candidate = dir / (name_or_path + ".yaml");
      if (std::filesystem::exists(candidate)) {
        file = candidate;
        found = true;
        break;
      }
      tried += (tried.empty() ? "" : ", ") + dir.string();
    }
    if (!found) {
      const auto known = list_robots(search_dirs);
      std::string names;
      for (const auto& k : known) names += (names.empty() ? "" : ", ") + k;
      throw ModelError(fmt::format("unknown robot '{}' (looked in {}); known robots: {}",
                                   name_or_path, tried.empty() ? "no directories" : tried,
                                   names.empty() ? "none" : names));
    }
  }
  const YamlAt doc = load_yaml_file(file.string());
  doc.only_keys({"name", "description", "model", "gravity", "actuators"});
  RobotDescription out;
  out.file = file;
  out.description = doc.has("description") ? doc.child("description").text() : "";
  const YamlAt model = doc.child("model");
  model.only_keys({"urdf", "dh", "end_effector", "package_path"});
  const std::string end_effector =
      model.has("end_effector") ? model.child("end_effector").text() : "";
  const auto base = file.parent_path();
  if (model.has("urdf") == model.has("dh")) {
    throw ModelError(
        fmt::format("{}: key 'model' must have exactly one of 'urdf' and 'dh'", file.string()));
  }
  if (model.has("package_path") && !model.has("urdf")) {
    throw ModelError(
        fmt::format("{}: key 'model.package_path' is for a URDF's meshes; this "
                    "robot has no 'model.urdf'",
                    file.string()));
  }
  if (model.has("urdf")) {
    out.description_file = base / model.child("urdf").text();
    MeshSearch meshes;  // package:// directories, relative to the robot file's folder
    if (model.has("package_path")) {
      const YamlAt list = model.child("package_path");
      for (std::size_t i = 0; i < list.sequence_size(); ++i) {
        meshes.package_path.push_back(base / list.at(i).text());
      }
    }
    out.model = load_urdf_file(out.description_file, end_effector, meshes);
  } else {
    out.description_file = base / model.child("dh").text();
    out.model = load_dh_file(out.description_file);
    if (!end_effector.empty()) out.model.end_effector = out.model.frame_index(end_effector);
  }
  if (doc.has("name")) out.model.name = doc.child("name").text();
  if (doc.has("gravity")) out.model.gravity = doc.child("gravity").vector3();

  if (doc.has("actuators")) {
    const YamlAt list = doc.child("actuators");
    const std::size_t n = list.sequence_size();
    if (n != static_cast<std::size_t>(out.model.dof())) {
      throw ModelError(fmt::format("{}: key 'actuators' has {} entries; robot '{}' has {} joints",
                                   file.string(), n, out.model.name, out.model.dof()));
    }
    out.actuators.resize(n);
    std::vector<bool> seen(n, false);
    for (std::size_t i = 0; i < n; ++i) {
      ActuatorSpec spec = read_actuator(list.at(i));
      int j = -1;
      try {
        j = out.model.joint_index(spec.joint);
      } catch (const ModelError& e) {
        throw ModelError(
            fmt::format("{}: key 'actuators[{}].joint': {}", file.string(), i, e.what()));
      }
      if (seen[j]) {
        throw ModelError(fmt::format("{}: key 'actuators[{}].joint': joint '{}' appears twice",
                                     file.string(), i, spec.joint));
      }
      seen[j] = true;
      out.actuators[j] = spec;
    }
  } else {
    for (const Body& b : out.model.bodies) {
      ActuatorSpec spec;
      spec.joint = b.joint.name;
      out.actuators.push_back(spec);
    }
  }
  return out;
}

std::vector<std::filesystem::path> robot_search_path(const std::string& extra_dir) {
  std::vector<std::filesystem::path> dirs;
  if (!extra_dir.empty()) dirs.emplace_back(extra_dir);
  if (const char* env = std::getenv("ARM_ROBOTS_PATH")) dirs.emplace_back(env);
  if (const auto share = installed_share_dir()) {
    dirs.emplace_back(*share / "robots");
  } else {
    dirs.emplace_back(std::filesystem::path(ARM_SHARE_DIR) / "robots");
  }
  return dirs;
}

std::optional<std::filesystem::path> installed_share_dir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec || exe.parent_path().filename() != "bin") return std::nullopt;
  const auto share = exe.parent_path().parent_path() / "share" / "lyapunov-arm";
  if (!std::filesystem::is_directory(share, ec)) return std::nullopt;
  return share;
}

std::vector<std::string> list_robots(const std::vector<std::filesystem::path>& search_dirs) {
  std::vector<std::string> out;
  for (const auto& dir : search_dirs) {
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
      if (entry.path().extension() != ".yaml") continue;
      try {
        if (YAML::LoadFile(entry.path().string())["model"])
          out.push_back(entry.path().stem().string());
      } catch (const YAML::Exception&) {
        // Not a robot file; skip it.
      }
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace arm::model
