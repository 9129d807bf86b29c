// URDF meshes: the meshed arm the test writes (tests/support/mesh_arm.hpp) loads through a robot
// file (package:// through model.package_path, paths relative to the URDF), its collision meshes
// become convex hulls that hold every vertex, COLLADA's unit is applied and its up axis is not,
// and a missing file, an unknown format and an empty mesh are refused naming the link, the URI
// and the paths searched.
#include "arm/model/mesh.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <iterator>
#include <map>
#include <random>

#include "arm/model/loaders.hpp"
#include "mesh_arm.hpp"
#include "temp_path.hpp"

namespace arm::model {
namespace {

namespace fs = std::filesystem;

class MeshArm : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = test::unique_temp_path("mesh_arm");
    fs::remove_all(root_);
    robot_file_ = test::write_mesh_arm(root_);
  }
  void TearDown() override { fs::remove_all(root_); }
  [[nodiscard]] std::string urdf() const {
    return (root_ / "mesh_arm" / "urdf" / "mesh_arm.urdf").string();
  }
  fs::path root_, robot_file_;
};

// The hull of each box mesh is the box: its 8 corners. Tolerance 1e-6 m: the binary STL holds
// float32 millimetres and the OBJ is read by assimp as float32 (ai_real), a relative 6e-8.
void expect_box_corners(const Shape& s, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                        const std::string& what) {
  ASSERT_EQ(s.kind, Shape::Kind::kMesh) << what;
  ASSERT_EQ(s.vertices.size(), 8U) << what;
  EXPECT_EQ(s.triangles.size(), 12U) << what;  // a closed triangulated hull of 8 vertices
  for (const auto& v : s.vertices) {
    for (int i = 0; i < 3; ++i) {
      EXPECT_TRUE(std::abs(v[i] - lo[i]) < 1e-6 || std::abs(v[i] - hi[i]) < 1e-6)
          << what << ": vertex " << v.transpose() << " is not a corner of the box";
    }
  }
}

TEST_F(MeshArm, LoadsPackageAndRelativeUrisAndEveryFormatAsTheBoxesOfPlanar2link) {
  const RobotDescription robot = load_robot(robot_file_.string(), {});
  const Model& m = robot.model;
  const test::MeshArmBoxes b;
  ASSERT_EQ(m.dof(), 2);
  ASSERT_EQ(m.base_collision.size(), 1U);
  expect_box_corners(m.base_collision[0], b.base_lo, b.base_hi, "base (ASCII STL, relative)");
  ASSERT_EQ(m.bodies[0].collision.size(), 1U);
  expect_box_corners(m.bodies[0].collision[0], b.link1_lo, b.link1_hi,
                     "link1 (binary STL in mm, scale 0.001, package://)");
  EXPECT_TRUE(m.bodies[0].collision[0].size == Eigen::Vector3d::Constant(0.001));
  ASSERT_EQ(m.bodies[1].collision.size(), 1U);
  expect_box_corners(m.bodies[1].collision[0], -b.link2_half, b.link2_half, "link2 (OBJ)");
  EXPECT_LT((m.bodies[1].collision[0].origin.translation() - b.link2_origin).norm(), 1e-15);
  EXPECT_EQ(fs::path(m.bodies[1].collision[0].mesh_file).filename(), "link2.obj");
  // The visual mesh is the file's triangles, not a hull: 6 faces of 2 x 20 x 20.
  ASSERT_EQ(m.bodies[0].visual.size(), 1U);
  const Shape& visual = m.bodies[0].visual[0];
  EXPECT_EQ(visual.triangles.size(), 6U * 2 * test::kVisualSubdivision * test::kVisualSubdivision);
  EXPECT_TRUE(m.bodies[1].visual.empty());
}

// COLLADA: <unit meter="0.001"> is applied (millimetres in the file, metres out) and <up_axis>
// Z_UP or Y_UP is not (assimp would turn the file to Y up; a link frame has no up). Tolerance
// 1e-6 m: assimp holds coordinates as float32.
TEST_F(MeshArm, ColladaUnitIsAppliedAndItsUpAxisIsNot) {
  const test::MeshArmBoxes b;
  for (const char* up : {"Z_UP", "Y_UP"}) {
    const fs::path file = root_ / (std::string("box_") + up + ".dae");
    test::write_dae(file, test::box_mesh(b.link1_lo, b.link1_hi), 0.001, up);
    const TriangleMesh mesh = read_mesh_file(file);
    ASSERT_EQ(mesh.triangles.size(), 12U) << up;
    Eigen::Vector3d lo = mesh.vertices.front(), hi = lo;
    for (const auto& v : mesh.vertices) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    EXPECT_LT((lo - b.link1_lo).norm(), 1e-6) << up << ": " << lo.transpose();
    EXPECT_LT((hi - b.link1_hi).norm(), 1e-6) << up << ": " << hi.transpose();
  }
}

// The hull holds every point, checked without the hull code's own decisions: every input point
// is on the inner side of every face plane (a face's plane from its three vertices), every face
// has the other hull vertices behind it (convexity), every edge is shared by exactly two faces
// and V - E + F = 2 (a closed surface), and the support in 500 random directions is the points'
// own. Clouds: a cube's lattice (many coplanar and collinear points), 1000 points on a sphere
// (every one a hull vertex) and 1000 inside it, and a thin slab. Tolerance 1e-9 of the cloud's
// size: the hull's own round-off allowance (mesh.hpp), far below any geometric effect.
TEST(ConvexHull, HoldsEveryPointAndIsAClosedConvexSurface) {
  std::mt19937 rng(20261225);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<std::vector<Eigen::Vector3d>> clouds(3);
  for (int i = 0; i <= 4; ++i) {
    for (int j = 0; j <= 4; ++j) {
      for (int k = 0; k <= 4; ++k) clouds[0].emplace_back(0.1 * i, 0.2 * j, 0.05 * k);
    }
  }
  for (int i = 0; i < 2000; ++i) {
    Eigen::Vector3d p(normal(rng), normal(rng), normal(rng));
    const double inside = 0.99 * std::abs(unit(rng));  // strictly inside the unit sphere
    clouds[1].push_back(i % 2 == 0 ? Eigen::Vector3d(p.normalized())
                                   : Eigen::Vector3d(inside * p.normalized()));
    clouds[2].emplace_back(unit(rng), unit(rng), 1e-3 * unit(rng));
  }
  for (std::size_t c = 0; c < clouds.size(); ++c) {
    const auto& points = clouds[c];
    const TriangleMesh hull = convex_hull(points);
    Eigen::Vector3d lo = points[0], hi = points[0];
    for (const auto& p : points) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const double tol = 1e-9 * (hi - lo).norm();
    std::map<std::pair<int, int>, int> edges;
    for (const auto& t : hull.triangles) {
      const Eigen::Vector3d& a = hull.vertices[static_cast<std::size_t>(t[0])];
      const Eigen::Vector3d n = (hull.vertices[static_cast<std::size_t>(t[1])] - a)
                                    .cross(hull.vertices[static_cast<std::size_t>(t[2])] - a);
      ASSERT_GT(n.norm(), 0.0) << "cloud " << c << ": a degenerate face";
      const Eigen::Vector3d u = n.normalized();
      double worst = -1.0;
      for (const auto& p : points) worst = std::max(worst, u.dot(p - a));
      EXPECT_LE(worst, tol) << "cloud " << c << ": a point is outside a face by " << worst;
      for (int k = 0; k < 3; ++k)
        ++edges[{std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])}];
    }
    for (const auto& [edge, count] : edges) {
      EXPECT_EQ(count, 2) << "cloud " << c << ": edge " << edge.first << "-" << edge.second;
    }
    EXPECT_EQ(static_cast<int>(hull.vertices.size()) - static_cast<int>(edges.size()) +
                  static_cast<int>(hull.triangles.size()),
              2)
        << "cloud " << c;
    for (int d = 0; d < 500; ++d) {
      const Eigen::Vector3d dir =
          Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
      double of_points = -1e300, of_hull = -1e300;
      for (const auto& p : points) of_points = std::max(of_points, dir.dot(p));
      for (const auto& v : hull.vertices) of_hull = std::max(of_hull, dir.dot(v));
      EXPECT_NEAR(of_hull, of_points, tol) << "cloud " << c << ", direction " << dir.transpose();
    }
    if (c == 1) {
      EXPECT_EQ(hull.vertices.size(), 1000U);  // exactly the points on the sphere
    }
    std::cout << "cloud " << c << ": " << points.size() << " points, hull of "
              << hull.vertices.size() << " vertices and " << hull.triangles.size() << " faces\n";
  }
  // Four points on a plane span no volume.
  EXPECT_THROW((void)convex_hull({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}), ModelError);
}

// Replaces `from` by `to` once in the URDF text.
void edit(const std::string& file, const std::string& from, const std::string& to) {
  std::ifstream in(file);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  std::ofstream(file) << text;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ModelError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST_F(MeshArm, AMissingMeshNamesTheLinkTheUriAndEveryPathSearched) {
  edit(urdf(), "package://mesh_arm/meshes/link1.stl", "package://mesh_arm/meshes/gone.stl");
  const std::string e = error_of([&] { (void)load_robot(robot_file_.string(), {}); });
  EXPECT_NE(e.find("mesh_arm.urdf: link 'link1': <collision> mesh 'package://mesh_arm/meshes/"
                   "gone.stl' not found (searched: "),
            std::string::npos)
      << e;
  EXPECT_NE(e.find((root_ / "." / "mesh_arm" / "meshes" / "gone.stl").string()), std::string::npos)
      << e;
  // Without the robot file's package path (a bare URDF) and with none in the environment.
  const char* saved = std::getenv("ROS_PACKAGE_PATH");
  const std::string saved_value = saved != nullptr ? saved : "";
  ::unsetenv("ROS_PACKAGE_PATH");
  const std::string bare = error_of([&] { (void)load_urdf_file(urdf()); });
  EXPECT_NE(bare.find("' not found: the package path is empty (set ROS_PACKAGE_PATH"),
            std::string::npos)
      << bare;
  // ROS_PACKAGE_PATH with the package directory itself finds it (the other mesh names fixed).
  edit(urdf(), "package://mesh_arm/meshes/gone.stl", "package://mesh_arm/meshes/link1.stl");
  ::setenv("ROS_PACKAGE_PATH", ("/nonexistent:" + (root_ / "mesh_arm").string()).c_str(), 1);
  EXPECT_NO_THROW((void)load_urdf_file(urdf()));
  if (saved != nullptr) {
    ::setenv("ROS_PACKAGE_PATH", saved_value.c_str(), 1);
  } else {
    ::unsetenv("ROS_PACKAGE_PATH");
  }
  // A relative path that is not there names the path tried.
  edit(urdf(), "meshes/link2.obj", "meshes/nothere.obj");
  const std::string relative = error_of([&] { (void)load_robot(robot_file_.string(), {}); });
  EXPECT_NE(relative.find("link 'link2': <collision> mesh 'meshes/nothere.obj' not found "
                          "(searched: " +
                          (root_ / "mesh_arm" / "urdf" / "meshes" / "nothere.obj").string()),
            std::string::npos)
      << relative;
}

TEST_F(MeshArm, AnUnknownFormatAnEmptyMeshAndAFlatCollisionMeshAreRefused) {
  std::ofstream(root_ / "mesh_arm" / "urdf" / "meshes" / "link2.ply") << "ply\n";
  edit(urdf(), "meshes/link2.obj", "meshes/link2.ply");
  std::string e = error_of([&] { (void)load_robot(robot_file_.string(), {}); });
  EXPECT_NE(e.find("link 'link2': <collision> mesh 'meshes/link2.ply': "), std::string::npos) << e;
  EXPECT_NE(e.find("unknown mesh format '.ply' (supported: .stl, .obj, .dae)"), std::string::npos)
      << e;

  std::ofstream(root_ / "mesh_arm" / "urdf" / "meshes" / "empty.obj") << "# nothing\n";
  edit(urdf(), "meshes/link2.ply", "meshes/empty.obj");
  e = error_of([&] { (void)load_robot(robot_file_.string(), {}); });
  EXPECT_NE(e.find("link 'link2': <collision> mesh 'meshes/empty.obj': "), std::string::npos) << e;

  // One square (two triangles) as a collision mesh: its hull has no volume.
  std::ofstream(root_ / "mesh_arm" / "urdf" / "meshes" / "flat.obj")
      << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n";
  edit(urdf(), "meshes/empty.obj", "meshes/flat.obj");
  e = error_of([&] { (void)load_robot(robot_file_.string(), {}); });
  EXPECT_NE(e.find("link 'link2': <collision> mesh 'meshes/flat.obj': "), std::string::npos) << e;
  EXPECT_NE(e.find("span no volume"), std::string::npos) << e;
  EXPECT_NE(e.find("convex hull"), std::string::npos) << e;
}

TEST(MeshUri, FileUrisAbsolutePathsAndBadSchemesAreNamed) {
  const fs::path dir = test::unique_temp_path("mesh_uri");
  fs::create_directories(dir / "pkg" / "m");
  std::ofstream(dir / "pkg" / "m" / "a.stl") << "solid a\nendsolid a\n";
  EXPECT_EQ(resolve_mesh_uri("file://" + (dir / "pkg/m/a.stl").string(), "/", {}),
            dir / "pkg/m/a.stl");
  EXPECT_EQ(resolve_mesh_uri((dir / "pkg/m/a.stl").string(), "/", {}), dir / "pkg/m/a.stl");
  EXPECT_EQ(resolve_mesh_uri("package://pkg/m/a.stl", "/", {dir}), dir / "pkg/m/a.stl");
  EXPECT_EQ(resolve_mesh_uri("package://pkg/m/a.stl", "/", {dir / "pkg"}), dir / "pkg/m/a.stl");
  EXPECT_NE(error_of([&] {
              (void)resolve_mesh_uri("http://x/a.stl", dir, {});
            }).find("unknown URI scheme 'http'"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              (void)resolve_mesh_uri("package://a.stl", dir, {});
            }).find("is not package://NAME/PATH"),
            std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace arm::model
