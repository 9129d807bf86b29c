// A model::Shape as a Bullet collision shape: the one conversion for every user of Bullet (the
// planner's collision checker; the plant). Link arm_bullet_shape; it defines
// BT_USE_DOUBLE_PRECISION for its users, as the Debian -float64 Bullet libraries need.
#pragma once

#include <LinearMath/btTransform.h>

#include <Eigen/Geometry>
#include <memory>

#include "arm/model/model.hpp"

class btCollisionShape;

namespace arm::model {

/// Bullet's convex margin may not be 0 for boxes, cylinders and hulls; with an inflation below
/// this the shapes keep this much rounding [m].
inline constexpr double kMinBulletMargin = 1e-4;

/// A convex Bullet shape holding `shape` (in its own frame, Shape::origin not applied) inflated
/// by `inflate` [m] >= 0: the Minkowski sum with a sphere of that radius, through Bullet's convex
/// margin. Exact for inflate >= kMinBulletMargin; below it a box and a cylinder keep their size
/// with edges rounded by kMinBulletMargin, and a hull grows by kMinBulletMargin.
///   sphere    btSphereShape(radius + inflate)
///   box       btBoxShape(half extents + inflate), margin max(inflate, kMinBulletMargin)
///   cylinder  btCylinderShapeZ(radius + inflate, half length + inflate), margin as the box's
///   mesh      btConvexHullShape over Shape::vertices (the loader's hull vertices), margin
///             max(inflate, kMinBulletMargin)
/// Throws std::invalid_argument for a mesh without vertices or a negative or non-finite inflate.
std::unique_ptr<btCollisionShape> make_bullet_shape(const Shape& shape, double inflate);

/// How far make_bullet_shape(shape, inflate) reaches beyond `shape` [m]: `inflate`, and for a
/// mesh max(inflate, kMinBulletMargin). bounding_radius(shape) + this bounds the Bullet shape.
double bullet_inflation(const Shape& shape, double inflate);

/// A rigid transform as Bullet's (rotation matrix and translation, element by element).
btTransform to_bullet(const Eigen::Isometry3d& pose);

}  // namespace arm::model
