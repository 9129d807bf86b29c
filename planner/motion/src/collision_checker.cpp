// Bullet collision world of the arm's link shapes and the obstacles. Every shape is inflated by
// half the margin (a Minkowski sum with a sphere, through Bullet's own convex margin), so two
// inflated shapes intersect exactly when the real shapes are closer than the margin; this holds
// for link-obstacle and for link-link pairs alike, except box against box: Bullet's box-box
// detector takes each inflated box as a box of the inflated sides with sharp corners, which
// holds the rounded one, so such a pair is reported colliding early near edges and corners (at
// clearances up to sqrt(3) times the margin, corner against corner): conservative, never late. A
// mesh link shape is the convex hull the loader made of it (btConvexHullShape over the hull's
// vertices) and is inflated the same way. The Bullet shapes come from model::make_bullet_shape
// (model/bullet), which the plant shares.
#include "arm/planner/collision_checker.hpp"

#include <BulletCollision/btBulletCollisionCommon.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "arm/model/bullet_shape.hpp"
#include "arm/model/data.hpp"
#include "arm/model/kinematics.hpp"

namespace arm::planner {
namespace {

using model::to_bullet;

constexpr double kUnguardedStep = 0.005;  // [m] motion step when the margin is 0

// Index of the (a, b) cell of a groups x groups matrix stored row by row.
std::size_t cell(int a, int b, int groups) {
  return static_cast<std::size_t>(a) * static_cast<std::size_t>(groups) +
         static_cast<std::size_t>(b);
}

}  // namespace

// Each shape is a btCollisionObject; pairs to check are listed once (parent-child and
// always-touching link pairs left out) with their Bullet narrow-phase algorithm and manifold
// created up front. A check places the link shapes, skips pairs whose bounding spheres are
// apart, runs Bullet's algorithm (GJK/EPA, or the sphere-sphere and sphere-box special cases) on
// the rest and stops at the first penetration of the inflated shapes. No broad phase: with a
// few dozen shapes the sphere test is cheaper than maintaining Bullet's dynamic AABB tree.
struct CollisionChecker::Impl {
  struct Item {
    std::unique_ptr<btCollisionShape> shape;
    std::unique_ptr<btCollisionObject> object;
    int group = 0;  // 0 the base, k + 1 body k, -(j + 1) obstacle j
    int body = -1;  // body carrying a link shape (-1: base or obstacle)
    Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();  // shape frame in body frame
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();          // world, current
    double radius = 0.0;  // bounding sphere of the inflated shape [m]
  };
  struct Pair {
    int a = 0, b = 0;  // indices into links (a) and links or obstacles (b)
    bool obstacle = false;
    btCollisionAlgorithm* algorithm = nullptr;
    btPersistentManifold* manifold = nullptr;
  };

  btDefaultCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher{&configuration};
  btDispatcherInfo dispatch_info;
  std::vector<Item> links, obstacle_items;
  std::vector<Pair> self_pairs, obstacle_pairs;
  std::vector<char> check;  // groups x groups, 1: check the pair
  int groups = 0;
  std::vector<std::pair<int, int>> excluded;
  std::vector<std::string> excluded_reason;
  std::vector<task::Obstacle> obstacles;
  model::Data data;

  explicit Impl(const model::Model& model) : data(model) {}
  ~Impl() {
    release(self_pairs);
    release(obstacle_pairs);
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  Impl(Impl&&) = delete;
  Impl& operator=(Impl&&) = delete;

  void release(std::vector<Pair>& pairs) {
    for (auto& pair : pairs) {
      pair.algorithm->~btCollisionAlgorithm();
      dispatcher.freeCollisionAlgorithm(pair.algorithm);
      dispatcher.releaseManifold(pair.manifold);
    }
    pairs.clear();
  }

  static Item make_item(const model::Shape& shape, double inflate, int group, int body,
                        const Eigen::Isometry3d& offset) {
    Item item;
    item.shape = model::make_bullet_shape(shape, inflate);
    item.object = std::make_unique<btCollisionObject>();
    item.object->setCollisionShape(item.shape.get());
    item.object->setUserIndex(group);
    item.object->setWorldTransform(to_bullet(offset));
    item.group = group;
    item.body = body;
    item.offset = offset;
    item.centre = offset.translation();
    item.radius = model::bounding_radius(shape) + model::bullet_inflation(shape, inflate);
    return item;
  }

  Pair make_pair(int a, const Item& first, int b, const Item& second, bool obstacle) {
    Pair pair;
    pair.a = a;
    pair.b = b;
    pair.obstacle = obstacle;
    const btCollisionObjectWrapper w0(nullptr, first.shape.get(), first.object.get(),
                                      first.object->getWorldTransform(), -1, -1);
    const btCollisionObjectWrapper w1(nullptr, second.shape.get(), second.object.get(),
                                      second.object->getWorldTransform(), -1, -1);
    pair.manifold = dispatcher.getNewManifold(first.object.get(), second.object.get());
    pair.algorithm = dispatcher.findAlgorithm(&w0, &w1, pair.manifold, BT_CONTACT_POINT_ALGORITHMS);
    return pair;
  }

  void build_self_pairs(bool all) {
    release(self_pairs);
    for (std::size_t i = 0; i < links.size(); ++i) {
      for (std::size_t j = i + 1; j < links.size(); ++j) {
        const int ga = links[i].group, gb = links[j].group;
        if (ga == gb) continue;
        if (!all && check[cell(ga, gb, groups)] == 0) continue;
        if (links[i].body < 0 && links[j].body < 0) continue;  // the base against itself
        self_pairs.push_back(
            make_pair(static_cast<int>(i), links[i], static_cast<int>(j), links[j], false));
      }
    }
  }

  void build_obstacle_pairs() {
    release(obstacle_pairs);
    for (std::size_t i = 0; i < links.size(); ++i) {
      for (std::size_t j = 0; j < obstacle_items.size(); ++j) {
        obstacle_pairs.push_back(
            make_pair(static_cast<int>(i), links[i], static_cast<int>(j), obstacle_items[j], true));
      }
    }
  }

  void place(const model::Model& model, const Eigen::VectorXd& q) {
    const auto& world_T_body = model::forward_kinematics(model, data, q);
    for (auto& item : links) {
      if (item.body < 0) continue;  // the base never moves
      const Eigen::Isometry3d pose =
          world_T_body[static_cast<std::size_t>(item.body)] * item.offset;
      item.object->setWorldTransform(to_bullet(pose));
      item.centre = pose.translation();
    }
  }

  // True when the inflated shapes of the pair penetrate. The manifold is cleared afterwards, so
  // that no contact point survives into the next check: an answer depends on q alone.
  bool penetrates(const Pair& pair) {
    const Item& first = links[static_cast<std::size_t>(pair.a)];
    const Item& second = pair.obstacle ? obstacle_items[static_cast<std::size_t>(pair.b)]
                                       : links[static_cast<std::size_t>(pair.b)];
    const double reach = first.radius + second.radius;
    if ((first.centre - second.centre).squaredNorm() > reach * reach) return false;
    const btCollisionObjectWrapper w0(nullptr, first.shape.get(), first.object.get(),
                                      first.object->getWorldTransform(), -1, -1);
    const btCollisionObjectWrapper w1(nullptr, second.shape.get(), second.object.get(),
                                      second.object->getWorldTransform(), -1, -1);
    btManifoldResult result(&w0, &w1);
    result.setPersistentManifold(pair.manifold);
    pair.algorithm->processCollision(&w0, &w1, dispatch_info, &result);
    // Some algorithms (sphere-sphere) keep a manifold of their own and install it in the result.
    btPersistentManifold* manifold = result.getPersistentManifold();
    bool hit = false;
    for (int c = 0; c < manifold->getNumContacts(); ++c) {
      if (manifold->getContactPoint(c).getDistance() < 0.0) {
        hit = true;
        break;
      }
    }
    manifold->clearManifold();
    return hit;
  }

  // The first penetrating pair (obstacles first: they are the usual cause), or null.
  const Pair* detect() {
    for (const auto& pair : obstacle_pairs) {
      if (penetrates(pair)) return &pair;
    }
    for (const auto& pair : self_pairs) {
      if (penetrates(pair)) return &pair;
    }
    return nullptr;
  }
};

CollisionChecker::CollisionChecker(const model::Model& model, CollisionCheckerOptions options)
    : model_(model), options_(options), impl_(std::make_unique<Impl>(model_)) {
  if (!std::isfinite(options_.margin) || options_.margin < 0.0) {
    throw std::invalid_argument(
        fmt::format("collision margin must be finite and >= 0, got {}", options_.margin));
  }
  const double acm_margin = options_.acm_margin < 0.0 ? options_.margin : options_.acm_margin;
  const int n = model_.dof();
  const int groups = n + 1;
  const double inflate = options_.margin / 2;
  Impl& impl = *impl_;
  impl.groups = groups;
  auto build_links = [&](double inflation) {
    impl.release(impl.self_pairs);
    impl.release(impl.obstacle_pairs);
    impl.links.clear();
    for (const auto& shape : model_.base_collision) {
      impl.links.push_back(Impl::make_item(shape, inflation, 0, -1, shape.origin));
    }
    for (int b = 0; b < n; ++b) {
      for (const auto& shape : model_.bodies[static_cast<std::size_t>(b)].collision) {
        impl.links.push_back(Impl::make_item(shape, inflation, b + 1, b, shape.origin));
      }
    }
  };

  impl.check.assign(cell(groups, 0, groups), 1);
  auto exclude = [&](int a, int b, const std::string& why) {
    impl.check[cell(a + 1, b + 1, groups)] = 0;
    impl.check[cell(b + 1, a + 1, groups)] = 0;
    impl.excluded.emplace_back(a, b);
    impl.excluded_reason.push_back(why);
  };
  // Parent-child pairs share a joint; their shapes overlap there by construction.
  for (int b = 0; b < n; ++b) {
    exclude(model_.bodies[static_cast<std::size_t>(b)].parent, b, "adjacent");
  }

  // Pairs that touch (at the ACM margin) at every sampled configuration are never checked.
  build_links(acm_margin / 2);
  impl.build_self_pairs(true);
  std::vector<int> touching(cell(groups, 0, groups), 0);
  std::vector<char> seen(touching.size(), 0);
  std::mt19937 rng(options_.acm_seed);
  Eigen::VectorXd q(n);
  const int samples = std::max(options_.acm_samples, 0);
  for (int s = 0; s < samples; ++s) {
    for (int i = 0; i < n; ++i) {
      const auto& joint = model_.bodies[static_cast<std::size_t>(i)].joint;
      const double lo = std::isfinite(joint.lower) ? joint.lower : -M_PI;
      const double hi = std::isfinite(joint.upper) ? joint.upper : M_PI;
      q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
    }
    impl.place(model_, q);
    std::fill(seen.begin(), seen.end(), 0);
    for (const auto& pair : impl.self_pairs) {
      const int ga = impl.links[static_cast<std::size_t>(pair.a)].group;
      const int gb = impl.links[static_cast<std::size_t>(pair.b)].group;
      auto& mark = seen[cell(std::min(ga, gb), std::max(ga, gb), groups)];
      if (mark == 0 && impl.penetrates(pair)) mark = 1;
    }
    for (std::size_t k = 0; k < seen.size(); ++k) touching[k] += seen[k];
  }
  if (samples > 0) {
    for (int a = 0; a < groups; ++a) {
      for (int b = a + 1; b < groups; ++b) {
        if (impl.check[cell(a, b, groups)] != 0 && touching[cell(a, b, groups)] == samples) {
          exclude(a - 1, b - 1, fmt::format("touching in all {} samples", samples));
        }
      }
    }
  }
  build_links(inflate);
  impl.build_self_pairs(false);

  // Motion radii: r_i bounds the distance of every (inflated) shape point below joint i from
  // joint i's axis, over all configurations (triangle inequality along the chain).
  radii_ = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < n; ++j) {
    const auto& body_j = model_.bodies[static_cast<std::size_t>(j)];
    double reach = 0.0;
    for (const auto& shape : body_j.collision) {
      reach = std::max(reach, shape.origin.translation().norm() + model::bounding_radius(shape) +
                                  model::bullet_inflation(shape, inflate));
    }
    if (body_j.collision.empty()) continue;
    double chain = 0.0;
    for (int k = j; k >= 0; k = model_.bodies[static_cast<std::size_t>(k)].parent) {
      const auto& joint = model_.bodies[static_cast<std::size_t>(k)].joint;
      if (joint.type == model::JointType::kPrismatic) {
        radii_[k] = 1.0;  // a slide moves every point below it by |dq|
      } else {
        radii_[k] = std::max(radii_[k], chain + reach);
      }
      chain += joint.origin.translation().norm();
      if (joint.type == model::JointType::kPrismatic) {
        chain += std::max(std::abs(joint.lower), std::abs(joint.upper));
      }
    }
  }
  scratch_.resize(n);
}

CollisionChecker::~CollisionChecker() = default;
CollisionChecker::CollisionChecker(CollisionChecker&&) noexcept = default;
CollisionChecker& CollisionChecker::operator=(CollisionChecker&&) noexcept = default;

void CollisionChecker::set_obstacles(const std::vector<task::Obstacle>& obstacles) {
  for (const auto& obstacle : obstacles) {
    const bool finite = obstacle.dims.allFinite() && obstacle.pose.matrix().allFinite();
    const Eigen::Vector3d& d = obstacle.dims;
    bool positive = d.x() > 0.0;
    if (obstacle.shape == task::Obstacle::Shape::kBox)
      positive = positive && d.y() > 0.0 && d.z() > 0.0;
    if (obstacle.shape == task::Obstacle::Shape::kCylinder) positive = positive && d.y() > 0.0;
    if (!finite || !positive) {
      throw std::invalid_argument(
          fmt::format("obstacle {} '{}': sizes must be finite and > 0 and the pose finite",
                      obstacle.id, obstacle.name));
    }
  }
  Impl& impl = *impl_;
  impl.release(impl.obstacle_pairs);
  impl.obstacle_items.clear();
  impl.obstacles = obstacles;
  const double inflate = options_.margin / 2;
  for (std::size_t j = 0; j < obstacles.size(); ++j) {
    const auto& obstacle = obstacles[j];
    model::Shape shape;
    shape.kind = model::Shape::Kind::kSphere;
    if (obstacle.shape == task::Obstacle::Shape::kBox) shape.kind = model::Shape::Kind::kBox;
    if (obstacle.shape == task::Obstacle::Shape::kCylinder)
      shape.kind = model::Shape::Kind::kCylinder;
    shape.size = obstacle.dims;
    impl.obstacle_items.push_back(
        Impl::make_item(shape, inflate, -static_cast<int>(j) - 1, -1, obstacle.pose));
  }
  impl.build_obstacle_pairs();
}

const std::vector<task::Obstacle>& CollisionChecker::obstacles() const { return impl_->obstacles; }

bool CollisionChecker::in_collision(const Eigen::VectorXd& q) {
  ++num_checks_;
  impl_->place(model_, q);
  return impl_->detect() != nullptr;
}

std::optional<CollisionPair> CollisionChecker::first_collision(const Eigen::VectorXd& q) {
  ++num_checks_;
  impl_->place(model_, q);
  const Impl::Pair* hit = impl_->detect();
  if (hit == nullptr) return std::nullopt;
  auto name = [&](int group) -> std::string {
    if (group == 0) return model_.bodies.empty() ? "base" : "base (fixed shapes)";
    if (group > 0) return model_.bodies[static_cast<std::size_t>(group - 1)].name;
    const auto& obstacle = impl_->obstacles[static_cast<std::size_t>(-group - 1)];
    return fmt::format("obstacle {} '{}'", obstacle.id, obstacle.name);
  };
  const int first = impl_->links[static_cast<std::size_t>(hit->a)].group;
  const int second = hit->obstacle ? impl_->obstacle_items[static_cast<std::size_t>(hit->b)].group
                                   : impl_->links[static_cast<std::size_t>(hit->b)].group;
  return CollisionPair{name(first), name(second)};
}

std::optional<std::string> CollisionChecker::limit_violation(const Eigen::VectorXd& q,
                                                             double tolerance) const {
  if (q.size() != model_.dof()) {
    return fmt::format("{} joint values for {} joints", q.size(), model_.dof());
  }
  for (int i = 0; i < model_.dof(); ++i) {
    const auto& joint = model_.bodies[static_cast<std::size_t>(i)].joint;
    if (!std::isfinite(q[i])) return fmt::format("joint '{}' is not finite", joint.name);
    if (q[i] < joint.lower - tolerance || q[i] > joint.upper + tolerance) {
      return fmt::format("joint '{}' at {:.6g} is outside its limits [{:.6g}, {:.6g}]", joint.name,
                         q[i], joint.lower, joint.upper);
    }
  }
  return std::nullopt;
}

bool CollisionChecker::is_valid(const Eigen::VectorXd& q) {
  for (int i = 0; i < model_.dof(); ++i) {
    const auto& joint = model_.bodies[static_cast<std::size_t>(i)].joint;
    if (!(q[i] >= joint.lower && q[i] <= joint.upper)) return false;
  }
  return !in_collision(q);
}

double CollisionChecker::displacement_bound(const Eigen::VectorXd& q0,
                                            const Eigen::VectorXd& q1) const {
  return radii_.dot((q1 - q0).cwiseAbs());
}

double CollisionChecker::motion_step() const {
  // Between two checks a point moves at most one step relative to anything else (relative to
  // another link only the joints between the two count, and they are in the bound), so every
  // state is within half a step of a checked one: clearance >= margin - step / 2 = margin / 4.
  return options_.margin > 0.0 ? 1.5 * options_.margin : kUnguardedStep;
}

bool CollisionChecker::motion_valid(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1,
                                    double* last_valid) {
  if (!is_valid(q1)) {
    if (last_valid != nullptr) {
      // Find the first failure in order for the caller (planners that keep partial motions).
      const double steps = std::ceil(displacement_bound(q0, q1) / motion_step());
      const int count = std::max(1, static_cast<int>(steps));
      *last_valid = 0.0;
      for (int k = 1; k < count; ++k) {
        const double s = static_cast<double>(k) / count;
        scratch_ = q0 + s * (q1 - q0);
        if (!is_valid(scratch_)) return false;
        *last_valid = s;
      }
    }
    return false;
  }
  const double steps = std::ceil(displacement_bound(q0, q1) / motion_step());
  const int count = std::max(1, static_cast<int>(steps));
  // Interior states k = 1 .. count - 1, coarse to fine: odd multiples of each power-of-two
  // stride, so that a collision in the middle is found after few checks.
  int stride = 1;
  while (stride < count) stride *= 2;
  for (; stride >= 1; stride /= 2) {
    for (int k = stride; k < count; k += 2 * stride) {
      scratch_ = q0 + (static_cast<double>(k) / count) * (q1 - q0);
      if (!is_valid(scratch_)) {
        if (last_valid != nullptr) {
          *last_valid = 0.0;
          for (int j = 1; j < count; ++j) {
            const double s = static_cast<double>(j) / count;
            scratch_ = q0 + s * (q1 - q0);
            if (!is_valid(scratch_)) break;
            *last_valid = s;
          }
        }
        return false;
      }
    }
  }
  return true;
}

const std::vector<std::pair<int, int>>& CollisionChecker::excluded_pairs() const {
  return impl_->excluded;
}

std::vector<std::string> CollisionChecker::excluded_pair_descriptions() const {
  std::vector<std::string> out;
  auto name = [&](int body) {
    return body < 0 ? std::string("base") : model_.bodies[static_cast<std::size_t>(body)].name;
  };
  for (std::size_t k = 0; k < impl_->excluded.size(); ++k) {
    out.push_back(fmt::format("{}-{} ({})", name(impl_->excluded[k].first),
                              name(impl_->excluded[k].second), impl_->excluded_reason[k]));
  }
  return out;
}

}  // namespace arm::planner
