// Meshes for URDF <mesh> elements: where a mesh URI points, reading a mesh file, and the convex
// hull that a collision mesh becomes (model/README.md, "Meshes").
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "arm/model/model.hpp"

namespace arm::model {

/// A triangle mesh: vertices [m] in the mesh's frame and triangles as indices into them.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
};

/// The file a URDF mesh URI names:
///   package://NAME/REST  `<dir>/REST` for the first `dir` of `package_path` whose folder name is
///                        NAME (the package folder itself), or `<dir>/NAME/REST` (a parent of it);
///   file:///abs/path     the absolute path;
///   an absolute path     itself; a relative path: relative to `base_dir` (the URDF's folder).
/// Throws ModelError("'<uri>' not found (searched: ...)") naming every path it tried, or naming
/// the problem with the URI (an empty package name, another scheme).
std::filesystem::path resolve_mesh_uri(const std::string& uri,
                                       const std::filesystem::path& base_dir,
                                       const std::vector<std::filesystem::path>& package_path);

/// `extra` followed by the entries of the environment variable ROS_PACKAGE_PATH (colon-separated,
/// empty entries skipped): the directories package:// URIs are searched in.
std::vector<std::filesystem::path> mesh_package_path(
    const std::vector<std::filesystem::path>& extra);

/// Reads a mesh file with assimp: STL (ASCII or binary), OBJ or COLLADA (.dae), chosen by the
/// file's extension (case-insensitive). Node transforms are applied; COLLADA's <unit meter> is
/// applied (the vertices come out in metres), its <up_axis> is not (the coordinates are taken in
/// the link's frame as written; the URDF's <origin> orients the mesh). Polygons are
/// triangulated; points and lines dropped. Throws ModelError with the reason (unknown format,
/// unreadable file, no triangles, non-finite vertices).
TriangleMesh read_mesh_file(const std::filesystem::path& file);

/// The convex hull of `points`, computed by Qhull (quickhull: Barber, Dobkin and Huhdanpaa
/// (1996), ACM TOMS 22(4); options "Qt", triangulated output): its vertices (a subset of
/// `points`; points on a face or an edge are not vertices) and its triangular faces,
/// counter-clockwise seen from outside. Round-off is Qhull's (a point outside a face by less
/// than its precision counts as on it). Throws ModelError if the points span no volume (fewer
/// than four, all on one plane).
TriangleMesh convex_hull(const std::vector<Eigen::Vector3d>& points);

}  // namespace arm::model
