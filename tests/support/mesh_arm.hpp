// A meshed arm the tests write themselves: the shipped planar_2link (launch/robots/
// planar_2link.urdf: kinematics and inertial parameters of Kelly, Santibanez and Loria (2005) as
// cited there) with every collision box replaced by a mesh of the same box, in the three formats
// and the three kinds of URI the URDF loader reads:
//   <root>/mesh_arm/urdf/mesh_arm.urdf
//   base   collision ../meshes/base.stl            ASCII STL, relative to the URDF, metres
//   link1  collision package://mesh_arm/meshes/link1.stl   binary STL in millimetres, scale 0.001
//          visual    package://mesh_arm/meshes/link1.dae   COLLADA, <unit meter="0.001">, Z_UP,
//                                                          a box subdivided into many triangles
//   link2  collision meshes/link2.obj (relative)   OBJ, centred, placed by the <origin>
//   <root>/mesh_arm.yaml   robot file: model.package_path [.] (the root is the package's parent)
// so that the meshed arm and planar_2link have the same link shapes.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace arm::test {

struct BoxMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;  // counter-clockwise seen from outside
};

// The box [lo, hi] with each face split into n x n squares of two triangles (n = 1: 12 triangles).
inline BoxMesh box_mesh(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int n = 1) {
  BoxMesh m;
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const int first = static_cast<int>(m.vertices.size());
      for (int i = 0; i <= n; ++i) {
        for (int j = 0; j <= n; ++j) {
          Eigen::Vector3d p;
          p[axis] = side == 0 ? lo[axis] : hi[axis];
          p[u] = lo[u] + (hi[u] - lo[u]) * i / n;
          p[v] = lo[v] + (hi[v] - lo[v]) * j / n;
          m.vertices.push_back(p);
        }
      }
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          const int a = first + i * (n + 1) + j, b = a + (n + 1), c = b + 1, d = a + 1;
          // (u, v) turns counter-clockwise about +axis; reversed on the low side.
          if (side == 1) {
            m.triangles.emplace_back(a, b, c);
            m.triangles.emplace_back(a, c, d);
          } else {
            m.triangles.emplace_back(a, c, b);
            m.triangles.emplace_back(a, d, c);
          }
        }
      }
    }
  }
  return m;
}

inline Eigen::Vector3d normal_of(const BoxMesh& m, const Eigen::Vector3i& t) {
  const Eigen::Vector3d& a = m.vertices[static_cast<std::size_t>(t[0])];
  return (m.vertices[static_cast<std::size_t>(t[1])] - a)
      .cross(m.vertices[static_cast<std::size_t>(t[2])] - a)
      .normalized();
}

inline void write_ascii_stl(const std::filesystem::path& file, const BoxMesh& m, double unit) {
  std::ofstream out(file);
  out.precision(17);
  out << "solid box\n";
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d n = normal_of(m, t);
    out << " facet normal " << n.x() << " " << n.y() << " " << n.z() << "\n  outer loop\n";
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d p = m.vertices[static_cast<std::size_t>(t[k])] / unit;
      out << "   vertex " << p.x() << " " << p.y() << " " << p.z() << "\n";
    }
    out << "  endloop\n endfacet\n";
  }
  out << "endsolid box\n";
}

// Binary STL: an 80-byte header, a uint32 count, then per triangle 12 float32 and a uint16.
inline void write_binary_stl(const std::filesystem::path& file, const BoxMesh& m, double unit) {
  std::ofstream out(file, std::ios::binary);
  char header[80] = {};
  std::strncpy(header, "binary box", sizeof header - 1);
  out.write(header, sizeof header);
  const auto count = static_cast<std::uint32_t>(m.triangles.size());
  out.write(reinterpret_cast<const char*>(&count), sizeof count);
  for (const auto& t : m.triangles) {
    float values[12];
    const Eigen::Vector3d n = normal_of(m, t);
    for (int i = 0; i < 3; ++i) values[i] = static_cast<float>(n[i]);
    for (int k = 0; k < 3; ++k) {
      for (int i = 0; i < 3; ++i) {
        values[3 + 3 * k + i] =
            static_cast<float>(m.vertices[static_cast<std::size_t>(t[k])][i] / unit);
      }
    }
    out.write(reinterpret_cast<const char*>(values), sizeof values);
    const std::uint16_t attribute = 0;
    out.write(reinterpret_cast<const char*>(&attribute), sizeof attribute);
  }
}

inline void write_obj(const std::filesystem::path& file, const BoxMesh& m) {
  std::ofstream out(file);
  out.precision(17);
  for (const auto& v : m.vertices) out << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
  for (const auto& t : m.triangles)
    out << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
}

// COLLADA 1.4.1 with one geometry in one node; coordinates written in `unit` metres.
inline void write_dae(const std::filesystem::path& file, const BoxMesh& m, double unit,
                      const std::string& up_axis) {
  std::ofstream out(file);
  out.precision(17);
  out << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
      << "<COLLADA version=\"1.4.1\">\n"
      << "  <asset><unit name=\"u\" meter=\"" << unit << "\"/><up_axis>" << up_axis
      << "</up_axis></asset>\n"
      << "  <library_geometries><geometry id=\"box-mesh\" name=\"box\"><mesh>\n"
      << "    <source id=\"box-positions\"><float_array id=\"box-positions-array\" count=\""
      << 3 * m.vertices.size() << "\">";
  for (const auto& v : m.vertices)
    out << v.x() / unit << " " << v.y() / unit << " " << v.z() / unit << " ";
  out << "</float_array>\n      <technique_common><accessor source=\"#box-positions-array\" "
         "count=\""
      << m.vertices.size() << "\" stride=\"3\"><param name=\"X\" type=\"float\"/>"
      << "<param name=\"Y\" type=\"float\"/><param name=\"Z\" type=\"float\"/></accessor>"
      << "</technique_common></source>\n"
      << "    <vertices id=\"box-vertices\"><input semantic=\"POSITION\" "
         "source=\"#box-positions\"/>"
      << "</vertices>\n"
      << "    <triangles count=\"" << m.triangles.size()
      << "\"><input semantic=\"VERTEX\" source=\"#box-vertices\" offset=\"0\"/><p>";
  for (const auto& t : m.triangles) out << t[0] << " " << t[1] << " " << t[2] << " ";
  out << "</p></triangles>\n  </mesh></geometry></library_geometries>\n"
      << "  <library_visual_scenes><visual_scene id=\"Scene\" name=\"Scene\">"
      << "<node id=\"box\" name=\"box\"><instance_geometry url=\"#box-mesh\"/></node>"
      << "</visual_scene></library_visual_scenes>\n"
      << "  <scene><instance_visual_scene url=\"#Scene\"/></scene>\n</COLLADA>\n";
}

// The link boxes of planar_2link.urdf, as [lo, hi] in each link's frame.
struct MeshArmBoxes {
  Eigen::Vector3d base_lo{-0.185, -0.075, 0.0}, base_hi{-0.035, 0.075, 0.65};
  Eigen::Vector3d link1_lo{-0.03, -0.03, -0.29}, link1_hi{0.03, 0.03, 0.03};
  Eigen::Vector3d link2_half{0.02, 0.02, 0.15};  // centred; the URDF's <origin> places it
  Eigen::Vector3d link2_origin{0.07, 0.0, -0.13};
};

// Subdivision of link 1's visual box: 6 faces x 2 n^2 triangles.
inline constexpr int kVisualSubdivision = 20;

// Writes the meshed arm under `root` (created); returns the robot file's path.
inline std::filesystem::path write_mesh_arm(const std::filesystem::path& root) {
  namespace fs = std::filesystem;
  const MeshArmBoxes b;
  fs::create_directories(root / "mesh_arm" / "urdf" / "meshes");
  fs::create_directories(root / "mesh_arm" / "meshes");
  write_ascii_stl(root / "mesh_arm" / "meshes" / "base.stl", box_mesh(b.base_lo, b.base_hi), 1.0);
  write_binary_stl(root / "mesh_arm" / "meshes" / "link1.stl", box_mesh(b.link1_lo, b.link1_hi),
                   0.001);
  write_dae(root / "mesh_arm" / "meshes" / "link1.dae",
            box_mesh(b.link1_lo, b.link1_hi, kVisualSubdivision), 0.001, "Z_UP");
  write_obj(root / "mesh_arm" / "urdf" / "meshes" / "link2.obj",
            box_mesh(-b.link2_half, b.link2_half));
  std::ofstream urdf(root / "mesh_arm" / "urdf" / "mesh_arm.urdf");
  urdf << R"(<?xml version="1.0"?>
<!-- planar_2link (launch/robots/planar_2link.urdf: its kinematics and inertial parameters, from
     Kelly, Santibanez and Loria (2005) as cited there) with its collision boxes as meshes. -->
<robot name="mesh_arm">
  <link name="base_link">
    <collision><geometry><mesh filename="../meshes/base.stl"/></geometry></collision>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/><child link="link1"/>
    <origin xyz="0 0 0.6" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="5.0" effort="150.0"/>
  </joint>
  <link name="link1">
    <inertial><origin xyz="0 0 -0.0983" rpy="0 0 0"/><mass value="6.5225"/>
      <inertia ixx="0.1213" ixy="0" ixz="0" iyy="0.1213" iyz="0" izz="0.02"/></inertial>
    <visual><geometry><mesh filename="package://mesh_arm/meshes/link1.dae"/></geometry></visual>
    <collision><geometry>
      <mesh filename="package://mesh_arm/meshes/link1.stl" scale="0.001 0.001 0.001"/>
    </geometry></collision>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 -0.26" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="5.0" effort="15.0"/>
  </joint>
  <link name="link2">
    <inertial><origin xyz="0 0 -0.0229" rpy="0 0 0"/><mass value="2.0458"/>
      <inertia ixx="0.01616" ixy="0" ixz="0" iyy="0.01616" iyz="0" izz="0.002"/></inertial>
    <collision><origin xyz="0.07 0 -0.13" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/link2.obj"/></geometry></collision>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="link2"/><child link="tool"/><origin xyz="0 0 -0.26" rpy="0 0 0"/>
  </joint>
  <link name="tool"/>
</robot>
)";
  urdf.close();
  const fs::path robot = root / "mesh_arm.yaml";
  std::ofstream yaml(robot);
  yaml << "name: mesh_arm\n"
          "description: \"planar_2link with mesh collision shapes (test)\"\n"
          "model:\n"
          "  urdf: mesh_arm/urdf/mesh_arm.urdf\n"
          "  end_effector: tool\n"
          "  package_path: [.]             # package://mesh_arm/... is ./mesh_arm/...\n"
          "gravity: [0.0, 0.0, -9.81]      # [m/s^2] as planar_2link.yaml\n";
  return robot;
}

}  // namespace arm::test
