// Control points: spheres fixed to the arm's bodies that cover their collision shapes, so that
// an obstacle potential evaluated at these spheres keeps the whole arm, not only the tool, away
// from obstacles (Khatib 1986, IJRR 5(1), applies the potential to points on the links, his
// "points subjected to the potential"; here a fixed sphere cover of each link's shapes). A mesh
// (its convex hull) is covered as the box that bounds its vertices in its own frame.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "arm/task/objective.hpp"

namespace arm::task {
namespace {

// Spheres at the centres of n equal segments of a prism of length `length` along `axis` (shape
// frame) whose cross-section fits in a disc of radius `cross`: each sphere holds its segment
// (its farthest point is a corner at sqrt(cross^2 + (length / 2n)^2)).
void cover_prism(const model::Shape& shape, int axis, double length, double cross, double spacing,
                 int body, const std::string& label, std::vector<ArmPoint>& out) {
  const int n = std::max(1, static_cast<int>(std::ceil(length / spacing - 1e-9)));
  const double segment = length / n;
  const double radius = std::hypot(cross, 0.5 * segment);
  for (int k = 0; k < n; ++k) {
    Eigen::Vector3d local = Eigen::Vector3d::Zero();
    local[axis] = -0.5 * length + (k + 0.5) * segment;
    ArmPoint p;
    p.body = body;
    p.offset = shape.origin * local;
    p.radius = radius;
    p.label = fmt::format("{}[{}]", label, k);
    out.push_back(std::move(p));
  }
}

// A box of full extents `size` centred on `shape`'s frame: spheres along its longest axis.
void cover_box(const model::Shape& shape, const Eigen::Vector3d& size, double spacing, int body,
               const std::string& label, std::vector<ArmPoint>& out) {
  int axis = 0;
  for (int i = 1; i < 3; ++i) {
    if (size[i] > size[axis]) axis = i;
  }
  const double a = size[(axis + 1) % 3];
  const double c = size[(axis + 2) % 3];
  cover_prism(shape, axis, size[axis], 0.5 * std::hypot(a, c), spacing, body, label, out);
}

}  // namespace

std::vector<ArmPoint> control_points(const model::Model& model, double spacing) {
  if (!(spacing > 0.0) || !std::isfinite(spacing)) {
    throw ObjectiveError(
        fmt::format("control_points: spacing must be finite and > 0, got {}", spacing));
  }
  std::vector<ArmPoint> out;
  for (int b = 0; b < model.dof(); ++b) {
    const model::Body& body = model.bodies[static_cast<std::size_t>(b)];
    if (body.collision.empty()) {
      ArmPoint p;
      p.body = b;
      p.label = body.name + ".origin";
      out.push_back(std::move(p));
      continue;
    }
    for (std::size_t s = 0; s < body.collision.size(); ++s) {
      const model::Shape& shape = body.collision[s];
      const std::string label = fmt::format("{}.collision{}", body.name, s);
      switch (shape.kind) {
        case model::Shape::Kind::kSphere: {
          ArmPoint p;
          p.body = b;
          p.offset = shape.origin.translation();
          p.radius = shape.size[0];
          p.label = label;
          out.push_back(std::move(p));
          break;
        }
        case model::Shape::Kind::kCylinder:
          cover_prism(shape, 2, shape.size[1], shape.size[0], spacing, b, label, out);
          break;
        case model::Shape::Kind::kBox:
          cover_box(shape, shape.size, spacing, b, label, out);
          break;
        case model::Shape::Kind::kMesh: {
          // The hull's bounding box in the shape frame, covered as a box: it holds the hull.
          if (shape.vertices.empty()) break;
          Eigen::Vector3d lo = shape.vertices.front(), hi = lo;
          for (const auto& v : shape.vertices) {
            lo = lo.cwiseMin(v);
            hi = hi.cwiseMax(v);
          }
          model::Shape box;
          box.origin = shape.origin * Eigen::Translation3d(0.5 * (lo + hi));
          cover_box(box, hi - lo, spacing, b, label, out);
          break;
        }
      }
    }
  }
  return out;
}

}  // namespace arm::task
