// Mesh URIs, mesh files (assimp) and convex hulls (quickhull) for URDF <mesh> elements.
#include "arm/model/mesh.hpp"

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fmt/format.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <unordered_map>

namespace arm::model {

namespace fs = std::filesystem;

namespace {

std::string joined(const std::vector<fs::path>& paths) {
  std::string out;
  for (const auto& p : paths) out += (out.empty() ? "" : ", ") + p.string();
  return out.empty() ? "nowhere" : out;
}

bool regular_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

}  // namespace

fs::path resolve_mesh_uri(const std::string& uri, const fs::path& base_dir,
                          const std::vector<fs::path>& package_path) {
  std::vector<fs::path> tried;
  auto found_or_throw = [&](const fs::path& candidate) {
    tried.push_back(candidate);
    if (regular_file(candidate)) return candidate;
    throw ModelError(fmt::format("'{}' not found (searched: {})", uri, joined(tried)));
  };
  const std::string package_scheme = "package://";
  const std::string file_scheme = "file://";
  if (uri.rfind(package_scheme, 0) == 0) {
    const std::string rest = uri.substr(package_scheme.size());
    const auto slash = rest.find('/');
    const std::string name = rest.substr(0, slash);
    const std::string inside = slash == std::string::npos ? "" : rest.substr(slash + 1);
    if (name.empty() || inside.empty()) {
      throw ModelError(fmt::format("'{}' is not package://NAME/PATH", uri));
    }
    for (const fs::path& entry : package_path) {
      // "a/pkg/" is "a/pkg"
      const fs::path dir = entry.filename().empty() ? entry.parent_path() : entry;
      for (const fs::path& candidate :
           {dir.filename() == name ? dir / inside : fs::path(), dir / name / inside}) {
        if (candidate.empty()) continue;
        tried.push_back(candidate);
        if (regular_file(candidate)) return candidate;
      }
    }
    if (tried.empty()) {
      throw ModelError(fmt::format(
          "'{}' not found: the package path is empty (set ROS_PACKAGE_PATH, or list the "
          "directories in a robot file's model.package_path)",
          uri));
    }
    throw ModelError(
        fmt::format("'{}' not found (searched: {}; the package path is the robot file's "
                    "model.package_path, then ROS_PACKAGE_PATH)",
                    uri, joined(tried)));
  }
  if (uri.rfind(file_scheme, 0) == 0) {
    const fs::path path = uri.substr(file_scheme.size());
    if (!path.is_absolute()) {
      throw ModelError(fmt::format("'{}' is not file:///ABSOLUTE/PATH", uri));
    }
    return found_or_throw(path);
  }
  if (const auto colon = uri.find("://"); colon != std::string::npos) {
    throw ModelError(fmt::format("'{}': unknown URI scheme '{}' (package://, file:// or a path)",
                                 uri, uri.substr(0, colon)));
  }
  const fs::path path(uri);
  return found_or_throw(path.is_absolute() ? path : base_dir / path);
}

std::vector<fs::path> mesh_package_path(const std::vector<fs::path>& extra) {
  std::vector<fs::path> out = extra;
  if (const char* env = std::getenv("ROS_PACKAGE_PATH")) {
    std::string entries(env);
    std::size_t start = 0;
    while (start <= entries.size()) {
      const auto end = std::min(entries.find(':', start), entries.size());
      if (end > start) out.emplace_back(entries.substr(start, end - start));
      start = end + 1;
    }
  }
  return out;
}

namespace {

void collect(const aiScene& scene, const aiNode& node, const aiMatrix4x4& parent,
             TriangleMesh& out) {
  const aiMatrix4x4 transform = parent * node.mTransformation;
  for (unsigned m = 0; m < node.mNumMeshes; ++m) {
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[m]];
    const int first = static_cast<int>(out.vertices.size());
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D p = transform * mesh.mVertices[v];
      out.vertices.emplace_back(p.x, p.y, p.z);
    }
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines
      out.triangles.emplace_back(first + static_cast<int>(face.mIndices[0]),
                                 first + static_cast<int>(face.mIndices[1]),
                                 first + static_cast<int>(face.mIndices[2]));
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) {
    collect(scene, *node.mChildren[c], transform, out);
  }
}

}  // namespace

TriangleMesh read_mesh_file(const fs::path& file) {
  std::string extension = file.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension != ".stl" && extension != ".obj" && extension != ".dae") {
    throw ModelError(fmt::format("{}: unknown mesh format '{}' (supported: .stl, .obj, .dae)",
                                 file.string(), extension));
  }
  if (!regular_file(file)) {
    throw ModelError(fmt::format("{}: not a regular file", file.string()));
  }
  Assimp::Importer importer;
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE,
                              aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* scene =
      importer.ReadFile(file.string(), aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                           aiProcess_SortByPType | aiProcess_FindInvalidData);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    throw ModelError(
        fmt::format("{}: cannot read the mesh ({})", file.string(), importer.GetErrorString()));
  }
  TriangleMesh out;
  collect(*scene, *scene->mRootNode, aiMatrix4x4(), out);
  if (out.triangles.empty()) {
    throw ModelError(fmt::format("{}: the mesh has no triangles", file.string()));
  }
  for (const auto& v : out.vertices) {
    if (!v.allFinite()) {
      throw ModelError(fmt::format("{}: the mesh has a vertex that is not finite", file.string()));
    }
  }
  return out;
}

namespace {

// Quickhull over distinct points: faces with their outside sets, a directed-edge map for the
// neighbours, each step adding the farthest outside point of a face and replacing the faces it
// sees (found by a walk from that face) with a fan from the horizon to it.
class Quickhull {
 public:
  explicit Quickhull(std::vector<Eigen::Vector3d> points) : p_(std::move(points)) {}

  TriangleMesh run() {
    if (p_.size() < 4)
      throw ModelError(fmt::format("{} distinct points span no volume", p_.size()));
    Eigen::Vector3d lo = p_[0], hi = p_[0];
    for (const auto& q : p_) {
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
    eps_ = 1e-9 * (hi - lo).norm();
    initial_simplex();
    for (std::size_t f = 0; f < faces_.size(); ++f) {
      while (faces_[f].alive && !faces_[f].outside.empty()) add_point(f);
    }
    TriangleMesh out;
    std::vector<int> index(p_.size(), -1);
    for (const auto& face : faces_) {
      if (!face.alive) continue;
      Eigen::Vector3i t;
      for (int k = 0; k < 3; ++k) {
        int& i = index[static_cast<std::size_t>(face.v[k])];
        if (i < 0) {
          i = static_cast<int>(out.vertices.size());
          out.vertices.push_back(p_[static_cast<std::size_t>(face.v[k])]);
        }
        t[k] = i;
      }
      out.triangles.push_back(t);
    }
    return out;
  }

 private:
  struct Face {
    int v[3];
    Eigen::Vector3d normal;
    double offset = 0.0;  // normal . x = offset on the face's plane
    bool alive = true;
    std::vector<int> outside;  // points above this face, assigned to it
  };

  double distance(const Face& f, int i) const {
    return f.normal.dot(p_[static_cast<std::size_t>(i)]) - f.offset;
  }
  static std::int64_t key(int a, int b) { return (static_cast<std::int64_t>(a) << 32) | b; }

  void add_face(int a, int b, int c) {
    Face f;
    f.v[0] = a;
    f.v[1] = b;
    f.v[2] = c;
    const Eigen::Vector3d& pa = p_[static_cast<std::size_t>(a)];
    f.normal = (p_[static_cast<std::size_t>(b)] - pa).cross(p_[static_cast<std::size_t>(c)] - pa);
    const double norm = f.normal.norm();
    f.normal = norm > 0.0 ? Eigen::Vector3d(f.normal / norm) : Eigen::Vector3d(0.0, 0.0, 1.0);
    f.offset = f.normal.dot(pa);
    const int index = static_cast<int>(faces_.size());
    for (int k = 0; k < 3; ++k) edges_[key(f.v[k], f.v[(k + 1) % 3])] = index;
    faces_.push_back(std::move(f));
  }

  // Gives each point to the face it is farthest above (by more than eps_), if any.
  void assign(const std::vector<int>& points, std::size_t first_face) {
    for (int i : points) {
      double best = eps_;
      std::size_t owner = faces_.size();
      for (std::size_t f = first_face; f < faces_.size(); ++f) {
        if (!faces_[f].alive) continue;
        const double d = distance(faces_[f], i);
        if (d > best) {
          best = d;
          owner = f;
        }
      }
      if (owner < faces_.size()) faces_[owner].outside.push_back(i);
    }
  }

  void initial_simplex() {
    const int n = static_cast<int>(p_.size());
    auto farthest = [&](auto&& score) {
      int best = 0;
      double best_score = -1.0;
      for (int i = 0; i < n; ++i) {
        const double s = score(p_[static_cast<std::size_t>(i)]);
        if (s > best_score) {
          best_score = s;
          best = i;
        }
      }
      return std::pair{best, best_score};
    };
    const int a = farthest([](const Eigen::Vector3d& q) { return -q.x(); }).first;
    const Eigen::Vector3d pa = p_[static_cast<std::size_t>(a)];
    const auto [b, ab] = farthest([&](const Eigen::Vector3d& q) { return (q - pa).norm(); });
    const Eigen::Vector3d u = (p_[static_cast<std::size_t>(b)] - pa).normalized();
    const auto [c, line] =
        farthest([&](const Eigen::Vector3d& q) { return (q - pa - u * u.dot(q - pa)).norm(); });
    const Eigen::Vector3d normal = u.cross(p_[static_cast<std::size_t>(c)] - pa).normalized();
    const auto [d, plane] =
        farthest([&](const Eigen::Vector3d& q) { return std::abs(normal.dot(q - pa)); });
    if (!(ab > eps_) || !(line > eps_) || !(plane > eps_)) {
      throw ModelError(fmt::format("the {} distinct points lie on one {} and span no volume",
                                   p_.size(), !(line > eps_) ? "line" : "plane"));
    }
    // Orient the tetrahedron's faces outward: d below the plane (a, b, c) means a, b, c turn
    // counter-clockwise seen from outside.
    if (normal.dot(p_[static_cast<std::size_t>(d)] - pa) < 0.0) {
      add_face(a, b, c);
      add_face(a, d, b);
      add_face(b, d, c);
      add_face(c, d, a);
    } else {
      add_face(a, c, b);
      add_face(a, b, d);
      add_face(b, c, d);
      add_face(c, a, d);
    }
    std::vector<int> rest;
    for (int i = 0; i < n; ++i) {
      if (i != a && i != b && i != c && i != d) rest.push_back(i);
    }
    assign(rest, 0);
  }

  void add_point(std::size_t start) {
    const Face& s = faces_[start];
    int apex = s.outside.front();
    for (int i : s.outside) {
      if (distance(s, i) > distance(s, apex)) apex = i;
    }
    // The faces the apex sees, by a walk over neighbours from `start`; the horizon is the
    // directed edges of seen faces whose neighbour across is not seen.
    std::vector<std::size_t> seen{start};
    std::vector<char> is_seen(faces_.size(), 0);
    is_seen[start] = 1;
    std::vector<std::pair<int, int>> horizon;
    for (std::size_t k = 0; k < seen.size(); ++k) {
      const Face& f = faces_[seen[k]];
      for (int e = 0; e < 3; ++e) {
        const int u = f.v[e], v = f.v[(e + 1) % 3];
        const auto across = edges_.find(key(v, u));
        if (across == edges_.end()) continue;  // cannot happen on a closed hull
        const auto g = static_cast<std::size_t>(across->second);
        if (is_seen[g] != 0) continue;
        if (distance(faces_[g], apex) > eps_) {
          is_seen[g] = 1;
          seen.push_back(g);
        } else {
          horizon.emplace_back(u, v);
        }
      }
    }
    std::vector<int> orphans;
    for (std::size_t f : seen) {
      Face& face = faces_[f];
      face.alive = false;
      for (int e = 0; e < 3; ++e) edges_.erase(key(face.v[e], face.v[(e + 1) % 3]));
      for (int i : face.outside) {
        if (i != apex) orphans.push_back(i);
      }
      face.outside.clear();
      face.outside.shrink_to_fit();
    }
    const std::size_t first_new = faces_.size();
    for (const auto& [u, v] : horizon) add_face(u, v, apex);
    assign(orphans, first_new);
  }

  std::vector<Eigen::Vector3d> p_;
  std::vector<Face> faces_;
  std::unordered_map<std::int64_t, int> edges_;  // directed edge (a, b) -> its face
  double eps_ = 0.0;
};

}  // namespace

TriangleMesh convex_hull(const std::vector<Eigen::Vector3d>& points) {
  for (const auto& q : points) {
    if (!q.allFinite()) throw ModelError("a point of the hull is not finite");
  }
  std::vector<Eigen::Vector3d> distinct = points;
  auto less = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  };
  std::sort(distinct.begin(), distinct.end(), less);
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  return Quickhull(std::move(distinct)).run();
}

}  // namespace arm::model
