// Mesh URIs, mesh files (assimp) and convex hulls (Qhull) for URDF <mesh> elements.
#include "arm/model/mesh.hpp"

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fmt/format.h>
#include <libqhull_r/qhull_ra.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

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

// qhull's own error text: it writes to a FILE, here a memory stream.
class ErrorText {
 public:
  ErrorText() : file_(open_memstream(&buffer_, &size_)) {}
  ErrorText(const ErrorText&) = delete;
  ErrorText& operator=(const ErrorText&) = delete;
  ~ErrorText() {
    if (file_ != nullptr) std::fclose(file_);
    std::free(buffer_);
  }
  [[nodiscard]] FILE* file() const { return file_; }
  std::string text() {
    if (file_ == nullptr) return "";
    std::fflush(file_);
    std::string t(buffer_, size_);
    const auto end = t.find_last_not_of(" \n");
    return end == std::string::npos ? "" : t.substr(0, end + 1);
  }

 private:
  char* buffer_ = nullptr;
  std::size_t size_ = 0;
  FILE* file_ = nullptr;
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
  if (distinct.size() < 4) {
    throw ModelError(fmt::format("{} distinct points span no volume", distinct.size()));
  }
  std::vector<coordT> coords;
  coords.reserve(3 * distinct.size());
  for (const auto& q : distinct) coords.insert(coords.end(), {q.x(), q.y(), q.z()});

  // Qhull (the reference implementation of quickhull) with triangulated output (Qt): every
  // facet a triangle; coplanar points are merged into facets and are not vertices.
  qhT qh_storage;
  qhT* qh = &qh_storage;
  ErrorText errors;
  qh_zero(qh, errors.file());
  char command[] = "qhull Qt";
  const int code = qh_new_qhull(qh, 3, static_cast<int>(distinct.size()), coords.data(), False,
                                command, nullptr, errors.file());
  TriangleMesh out;
  std::string failure;
  if (code != 0) {
    failure = errors.text();
  } else {
    std::vector<int> index(distinct.size(), -1);
    facetT* facet = nullptr;
    FORALLfacets {
      if (facet->degenerate) continue;  // a zero-area triangle of Qt's triangulation
      Eigen::Vector3i t;
      int k = 0;
      vertexT* vertex = nullptr;
      vertexT** vertexp = nullptr;
      FOREACHvertex_(facet->vertices) {
        if (k == 3) break;
        const auto id = static_cast<std::size_t>(qh_pointid(qh, vertex->point));
        if (index[id] < 0) {
          index[id] = static_cast<int>(out.vertices.size());
          out.vertices.push_back(distinct[id]);
        }
        t[k++] = index[id];
      }
      if (k != 3) continue;
      // Counter-clockwise seen from outside: along the facet's outward normal.
      const Eigen::Vector3d& a = out.vertices[static_cast<std::size_t>(t[0])];
      const Eigen::Vector3d n = (out.vertices[static_cast<std::size_t>(t[1])] - a)
                                    .cross(out.vertices[static_cast<std::size_t>(t[2])] - a);
      const Eigen::Vector3d outward(facet->normal[0], facet->normal[1], facet->normal[2]);
      if (n.dot(outward) < 0.0) std::swap(t[1], t[2]);
      out.triangles.push_back(t);
    }
  }
  qh_freeqhull(qh, !qh_ALL);
  int long_left = 0, short_left = 0;
  qh_memfreeshort(qh, &long_left, &short_left);
  if (code != 0) {
    // QH6154: the initial simplex is flat (every point on one plane, or one line).
    throw ModelError(fmt::format("{} distinct points span no volume (qhull: {})", distinct.size(),
                                 failure.substr(0, failure.find('\n'))));
  }
  return out;
}

}  // namespace arm::model
