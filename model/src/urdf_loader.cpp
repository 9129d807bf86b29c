// URDF -> Model with urdfdom. Fixed joints are merged into the moving body they hang from.
// urdfdom logs an unparsable inertial value and goes on with a zero inertia, so the numbers of
// each <inertial> are first read here with tinyxml (the parser urdfdom uses); a tree walk
// refuses kinematic loops, which urdfdom builds into its link graph without a word. <mesh>
// geometry is read with assimp (mesh.cpp); a collision mesh becomes its convex hull.
#include <console_bridge/console.h>
#include <fmt/format.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>

#include "arm/model/loaders.hpp"
#include "arm/model/mesh.hpp"

namespace arm::model {

namespace {

// Collects urdfdom's console messages so that a parse failure can say why.
class CapturingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char* /*filename*/,
           int /*line*/) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN)
      messages += (messages.empty() ? "" : "; ") + text;
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR)
      errors += (errors.empty() ? "" : "; ") + text;
  }
  std::string messages;
  std::string errors;  ///< what urdfdom reported as an error, even where it went on
};

// A whole finite number, as urdfdom would read it, or nullopt ("heavy", "nan", "1e999", "").
std::optional<double> finite_number(const std::string& text) {
  const char* begin = text.c_str();
  while (*begin == ' ' || *begin == '\t' || *begin == '\n' || *begin == '\r') ++begin;
  if (*begin == '\0') return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(begin, &end);  // an overflow is inf; an underflow, ~0, is kept
  if (end == begin || !std::isfinite(v)) return std::nullopt;
  while (*end == ' ' || *end == '\t' || *end == '\n' || *end == '\r') ++end;
  if (*end != '\0') return std::nullopt;
  return v;
}

// "attribute 'value' is missing" / "attribute 'value' is 'heavy', not a finite number".
std::string attribute_problem(const TiXmlElement& e, const char* attribute, int count) {
  const char* raw = e.Attribute(attribute);
  if (raw == nullptr) return fmt::format("attribute '{}' is missing", attribute);
  std::istringstream words{std::string(raw)};
  std::string word;
  int n = 0;
  bool ok = true;
  while (words >> word) {
    ++n;
    ok = ok && finite_number(word).has_value();
  }
  if (ok && n == count) return "";
  return fmt::format("attribute '{}' is '{}', not {}", attribute, raw,
                     count == 1 ? "a finite number" : fmt::format("{} finite numbers", count));
}

// Every number of every link's <inertial> (origin, mass, inertia) must be there and finite.
void check_inertial_numbers(const std::string& xml, const std::string& source) {
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error()) return;  // urdfdom reports a malformed document with its own reason
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) return;
  for (const TiXmlElement* link = robot->FirstChildElement("link"); link != nullptr;
       link = link->NextSiblingElement("link")) {
    const char* name_attr = link->Attribute("name");
    const std::string name = name_attr != nullptr ? name_attr : "";
    for (const TiXmlElement* in = link->FirstChildElement("inertial"); in != nullptr;
         in = in->NextSiblingElement("inertial")) {
      auto refuse = [&](const char* element, const std::string& problem) {
        throw ModelError(
            fmt::format("{}: link '{}': <inertial><{}> {}", source, name, element, problem));
      };
      if (const TiXmlElement* o = in->FirstChildElement("origin")) {
        for (const char* a : {"xyz", "rpy"}) {
          if (o->Attribute(a) == nullptr) continue;  // optional, 0 0 0
          if (auto p = attribute_problem(*o, a, 3); !p.empty()) refuse("origin", p);
        }
      }
      const TiXmlElement* mass = in->FirstChildElement("mass");
      if (mass == nullptr) refuse("mass", "element is missing");
      if (auto p = attribute_problem(*mass, "value", 1); !p.empty()) refuse("mass", p);
      const TiXmlElement* inertia = in->FirstChildElement("inertia");
      if (inertia == nullptr) refuse("inertia", "element is missing");
      for (const char* a : {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"}) {
        if (auto p = attribute_problem(*inertia, a, 1); !p.empty()) refuse("inertia", p);
      }
    }
  }
}

Eigen::Isometry3d to_isometry(const urdf::Pose& pose) {
  double x = 0, y = 0, z = 0, w = 1;
  pose.rotation.getQuaternion(x, y, z, w);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return t;
}

// Inertia of a URDF link expressed in the frame `body_T_link` of the body it joins.
Inertial link_inertial(const urdf::Link& link, const Eigen::Isometry3d& body_T_link) {
  Inertial in;
  if (!link.inertial) return in;
  const urdf::Inertial& u = *link.inertial;
  const Eigen::Isometry3d body_T_inertial = body_T_link * to_isometry(u.origin);
  Eigen::Matrix3d i;
  i << u.ixx, u.ixy, u.ixz, u.ixy, u.iyy, u.iyz, u.ixz, u.iyz, u.izz;
  in.mass = u.mass;
  in.com = body_T_inertial.translation();
  in.inertia_com = body_T_inertial.linear() * i * body_T_inertial.linear().transpose();
  return in;
}

// Lumps two rigid bodies given in the same frame into one (parallel-axis theorem).
Inertial combine(const Inertial& a, const Inertial& b) {
  Inertial out;
  out.mass = a.mass + b.mass;
  if (out.mass <= 0.0) {
    out.inertia_com = a.inertia_com + b.inertia_com;
    return out;
  }
  out.com = (a.mass * a.com + b.mass * b.com) / out.mass;
  auto shift = [&](const Inertial& x) {
    const Eigen::Vector3d d = x.com - out.com;
    return Eigen::Matrix3d(x.inertia_com + x.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() -
                                                     d * d.transpose()));
  };
  out.inertia_com = shift(a) + shift(b);
  return out;
}

// A URDF <mesh>: the file its URI names, read; for a collision shape its convex hull.
void read_mesh(const urdf::Mesh& m, bool collision, const std::string& link,
               const std::string& source, const MeshSearch& search, Shape& s) {
  const char* element = collision ? "collision" : "visual";
  std::filesystem::path file;
  try {
    file = resolve_mesh_uri(m.filename, search.base_dir, mesh_package_path(search.package_path));
  } catch (const ModelError& e) {
    throw ModelError(fmt::format("{}: link '{}': <{}> mesh {}", source, link, element, e.what()));
  }
  s.kind = Shape::Kind::kMesh;
  s.size = Eigen::Vector3d(m.scale.x, m.scale.y, m.scale.z);
  s.mesh_file = file.string();
  bool read = false;
  try {
    TriangleMesh mesh = read_mesh_file(file);
    read = true;
    for (auto& v : mesh.vertices) v = v.cwiseProduct(s.size);
    if (collision) mesh = convex_hull(mesh.vertices);
    s.vertices = std::move(mesh.vertices);
    s.triangles = std::move(mesh.triangles);
  } catch (const ModelError& e) {
    throw ModelError(fmt::format("{}: link '{}': <{}> mesh '{}': {}{}", source, link, element,
                                 m.filename, e.what(),
                                 read ? " (a collision mesh becomes its convex hull)" : ""));
  }
}

// One URDF <geometry> as a Shape at `origin` (body frame).
Shape make_shape(const urdf::Geometry& g, const Eigen::Isometry3d& origin, bool collision,
                 const std::string& link, const std::string& source, const MeshSearch& search) {
  Shape s;
  s.origin = origin;
  switch (g.type) {
    case urdf::Geometry::BOX: {
      const auto& b = dynamic_cast<const urdf::Box&>(g);
      s.kind = Shape::Kind::kBox;
      s.size = Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z);
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& y = dynamic_cast<const urdf::Cylinder&>(g);
      s.kind = Shape::Kind::kCylinder;
      s.size = Eigen::Vector3d(y.radius, y.length, 0.0);
      break;
    }
    case urdf::Geometry::SPHERE: {
      const auto& y = dynamic_cast<const urdf::Sphere&>(g);
      s.kind = Shape::Kind::kSphere;
      s.size = Eigen::Vector3d(y.radius, 0.0, 0.0);
      break;
    }
    case urdf::Geometry::MESH:
      read_mesh(dynamic_cast<const urdf::Mesh&>(g), collision, link, source, search, s);
      break;
    default:
      throw ModelError(fmt::format("{}: link '{}' has a <{}> geometry of unknown type", source,
                                   link, collision ? "collision" : "visual"));
  }
  return s;
}

void add_shapes(const urdf::Link& link, const Eigen::Isometry3d& body_T_link,
                const std::string& source, const MeshSearch& search, std::vector<Shape>& collision,
                std::vector<Shape>& visual) {
  for (const auto& c : link.collision_array) {
    if (!c || !c->geometry) continue;
    collision.push_back(make_shape(*c->geometry, body_T_link * to_isometry(c->origin), true,
                                   link.name, source, search));
  }
  for (const auto& v : link.visual_array) {
    if (!v || !v->geometry) continue;
    visual.push_back(make_shape(*v->geometry, body_T_link * to_isometry(v->origin), false,
                                link.name, source, search));
  }
}

struct Builder {
  Model& model;
  const std::string& source;
  const MeshSearch& search;
  std::map<std::string, std::string> reached;  // link name -> the joint it was reached by

  // Visits `link`, rigidly attached to body `body` (-1 = base) at `body_T_link`.
  void visit(const urdf::Link& link, int body, const Eigen::Isometry3d& body_T_link) {
    model.frames.push_back(Frame{link.name, body, body_T_link});
    if (body >= 0) {
      Body& b = model.bodies[body];
      b.inertial = combine(b.inertial, link_inertial(link, body_T_link));
      add_shapes(link, body_T_link, source, search, b.collision, b.visual);
    } else {
      add_shapes(link, body_T_link, source, search, model.base_collision, model.base_visual);
    }
    for (const auto& joint : link.child_joints) {
      const urdf::Joint& j = *joint;
      urdf::LinkConstSharedPtr child_ptr;
      for (const auto& c : link.child_links) {
        if (c->name == j.child_link_name) child_ptr = c;
      }
      if (!child_ptr) {
        throw ModelError(fmt::format("{}: joint '{}' names child link '{}', which is missing",
                                     source, j.name, j.child_link_name));
      }
      // urdfdom links a loop (a joint whose child is an ancestor) into its graph; walking it
      // would never end. A link reached twice is a loop or a link with two parent joints.
      if (const auto seen = reached.find(child_ptr->name); seen != reached.end()) {
        throw ModelError(fmt::format(
            "{}: joint '{}' makes a kinematic loop: its child link '{}' is already in the tree "
            "({}); a URDF is a tree, each link the child of at most one joint",
            source, j.name, child_ptr->name,
            seen->second.empty() ? "it is the root link"
                                 : fmt::format("reached through joint '{}'", seen->second)));
      }
      reached.emplace(child_ptr->name, j.name);
      const Eigen::Isometry3d origin =
          body_T_link * to_isometry(j.parent_to_joint_origin_transform);
      if (j.type == urdf::Joint::FIXED) {
        visit(*child_ptr, body, origin);
        continue;
      }
      if (j.type != urdf::Joint::REVOLUTE && j.type != urdf::Joint::CONTINUOUS &&
          j.type != urdf::Joint::PRISMATIC) {
        throw ModelError(
            fmt::format("{}: joint '{}' is floating or planar; only revolute, "
                        "continuous, prismatic and fixed joints are supported",
                        source, j.name));
      }
      Body b;
      b.name = child_ptr->name;
      b.parent = body;
      b.joint.name = j.name;
      b.joint.type =
          j.type == urdf::Joint::PRISMATIC ? JointType::kPrismatic : JointType::kRevolute;
      b.joint.origin = origin;
      const Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
      if (!(axis.norm() > 1e-12)) {
        throw ModelError(fmt::format("{}: joint '{}' has a zero axis", source, j.name));
      }
      b.joint.axis = axis.normalized();
      if (j.limits) {
        for (const auto& [attribute, value] :
             {std::pair{"effort", j.limits->effort}, std::pair{"velocity", j.limits->velocity}}) {
          if (value < 0.0) {
            throw ModelError(
                fmt::format("{}: joint '{}': <limit> attribute '{}' is {}; it must "
                            "be >= 0 (0: no limit)",
                            source, j.name, attribute, value));
          }
        }
        if (j.type != urdf::Joint::CONTINUOUS) {
          b.joint.lower = j.limits->lower;
          b.joint.upper = j.limits->upper;
        }
        if (j.limits->velocity > 0) b.joint.velocity_limit = j.limits->velocity;
        if (j.limits->effort > 0) b.joint.effort_limit = j.limits->effort;
      }
      model.bodies.push_back(b);
      visit(*child_ptr, model.dof() - 1, Eigen::Isometry3d::Identity());
    }
  }
};

}  // namespace

Model load_urdf_string(const std::string& xml, const std::string& end_effector,
                       const std::string& source, const MeshSearch& meshes) {
  check_inertial_numbers(xml, source);
  static std::mutex console_mutex;  // console_bridge's handler is process-global
  urdf::ModelInterfaceSharedPtr urdf;
  // urdfdom holds a link's children by shared_ptr, so a kinematic loop (refused below) is a
  // reference cycle that is never freed: unlink the children when the parse is done with.
  struct UnlinkChildren {
    urdf::ModelInterfaceSharedPtr& model;
    explicit UnlinkChildren(urdf::ModelInterfaceSharedPtr& m) : model(m) {}
    UnlinkChildren(const UnlinkChildren&) = delete;
    UnlinkChildren& operator=(const UnlinkChildren&) = delete;
    UnlinkChildren(UnlinkChildren&&) = delete;
    UnlinkChildren& operator=(UnlinkChildren&&) = delete;
    ~UnlinkChildren() {
      if (!model) return;
      for (auto& entry : model->links_) {
        if (!entry.second) continue;
        entry.second->child_links.clear();
        entry.second->child_joints.clear();
      }
    }
  } unlink_children{urdf};
  std::string messages, errors;
  {
    std::lock_guard<std::mutex> lock(console_mutex);
    CapturingHandler handler;
    console_bridge::useOutputHandler(&handler);
    urdf = urdf::parseURDF(xml);
    console_bridge::restorePreviousOutputHandler();
    messages = handler.messages;
    errors = handler.errors;
  }
  if (!urdf) {
    throw ModelError(fmt::format("{}: not a valid URDF ({})", source,
                                 messages.empty() ? "urdfdom gave no reason" : messages));
  }
  // urdfdom goes on past some errors (an inertial it cannot read becomes zero): refuse them.
  if (!errors.empty()) throw ModelError(fmt::format("{}: not a valid URDF ({})", source, errors));
  Model model;
  model.name = urdf->getName();
  Builder builder{model, source, meshes, {}};
  builder.reached.emplace(urdf->getRoot()->name, "");
  builder.visit(*urdf->getRoot(), -1, Eigen::Isometry3d::Identity());
  if (model.bodies.empty()) {
    throw ModelError(fmt::format("{}: robot '{}' has no moving joint", source, model.name));
  }
  model.end_effector = end_effector.empty() ? static_cast<int>(model.frames.size()) - 1
                                            : model.frame_index(end_effector);
  try {
    validate(model);
  } catch (const ModelError& e) {
    throw ModelError(fmt::format("{}: {}", source, e.what()));
  }
  return model;
}

Model load_urdf_file(const std::filesystem::path& path, const std::string& end_effector,
                     const MeshSearch& meshes) {
  std::ifstream in(path);
  if (!in) throw ModelError(fmt::format("{}: cannot open URDF file", path.string()));
  std::stringstream buffer;
  buffer << in.rdbuf();
  MeshSearch search = meshes;
  if (search.base_dir.empty()) search.base_dir = path.parent_path();
  return load_urdf_string(buffer.str(), end_effector, path.string(), search);
}

}  // namespace arm::model
