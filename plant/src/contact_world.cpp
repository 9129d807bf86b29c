#include "contact_world.hpp"

#include <BulletCollision/btBulletCollisionCommon.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <stdexcept>

#include "arm/model/bullet_shape.hpp"
#include "arm/model/kinematics.hpp"

namespace arm::plant::detail {

namespace {

using model::to_bullet;

// Seed of the allowed-collision sampling (fixed: the excluded pairs are a function of the model).
constexpr std::uint32_t kAcmSeed = 1;

Eigen::Vector3d from_bullet(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

struct ContactWorld::Impl {
  struct Item {
    std::unique_ptr<btCollisionShape> shape;
    std::unique_ptr<btCollisionObject> object;
    int body = -1;      // body carrying a link shape (-1: the base, or an obstacle)
    int obstacle = -1;  // index of the obstacle (-1: a shape of the arm)
    Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();  // in the body (or base) frame
    Eigen::Vector3d sphere_centre = Eigen::Vector3d::Zero();   // bounding sphere, shape frame
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();          // bounding sphere, base frame
    double radius = 0.0;                                       // [m]
  };
  struct Pair {
    int a = 0, b = 0;  // a: index into links; b: into links, or into obstacle_items
    bool obstacle = false;
    btCollisionAlgorithm* algorithm = nullptr;
    btPersistentManifold* manifold = nullptr;  // the algorithm's own (null until it made one)
  };

  btDefaultCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher{&configuration};
  btDispatcherInfo dispatch_info;
  std::vector<Item> links, obstacle_items;
  std::vector<Pair> self_pairs, obstacle_pairs;
  std::vector<std::string> excluded_self, excluded;  // excluded: the link pairs, then obstacles
  std::vector<ContactPoint> found;
  model::Model kinematics;  // the model's bodies and joints (the sampling of set_obstacles)
  model::Data data;
  double distance = 0.0;

  Impl(const model::Model& model, const ContactOptions& options)
      : kinematics(model), data(model), distance(options.distance) {
    // Several points per pair from one call (Bullet perturbs the shapes' relative orientation
    // and collects the points it finds), so that a face resting on a face is held by more than
    // one point; box-box pairs go through GJK/EPA like the others, so that they too report
    // points that are near but not yet touching (Bullet's box-box routine reports overlap only).
    configuration.setConvexConvexMultipointIterations(3, 3);
    dispatcher.registerCollisionCreateFunc(
        BOX_SHAPE_PROXYTYPE, BOX_SHAPE_PROXYTYPE,
        configuration.getCollisionAlgorithmCreateFunc(CONVEX_HULL_SHAPE_PROXYTYPE,
                                                      CONVEX_HULL_SHAPE_PROXYTYPE));
    // Every manifold keeps points up to Bullet's global breaking threshold (2 cm, not the
    // default's fraction of each shape's size); detect() keeps those within `distance`.
    dispatcher.setDispatcherFlags(0);
    for (const model::Shape& s : model.base_collision) links.push_back(make_item(s, -1, -1));
    for (int b = 0; b < model.dof(); ++b) {
      for (const model::Shape& s : model.bodies[static_cast<std::size_t>(b)].collision) {
        links.push_back(make_item(s, b, -1));
      }
    }
    if (options.self_collision) build_self_pairs(model);
    excluded_self = excluded;
    found.reserve(4 * links.size() * links.size() + 4);
  }

  ~Impl() {
    release(self_pairs);
    release(obstacle_pairs);
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  Impl(Impl&&) = delete;
  Impl& operator=(Impl&&) = delete;

  void release(std::vector<Pair>& pairs) {
    for (Pair& pair : pairs) {
      pair.algorithm->~btCollisionAlgorithm();  // releases the manifold it made
      dispatcher.freeCollisionAlgorithm(pair.algorithm);
    }
    pairs.clear();
  }

  static Item make_item(const model::Shape& shape, int body, int obstacle) {
    Item item;
    item.shape = model::make_bullet_shape(shape, 0.0);
    item.object = std::make_unique<btCollisionObject>();
    item.object->setCollisionShape(item.shape.get());
    item.object->setWorldTransform(to_bullet(shape.origin));
    item.body = body;
    item.obstacle = obstacle;
    item.offset = shape.origin;
    btVector3 c;
    btScalar r = 0.0;
    item.shape->getBoundingSphere(c, r);
    item.sphere_centre = from_bullet(c);
    item.radius = r;
    item.centre = shape.origin * item.sphere_centre;
    return item;
  }

  Pair new_pair(int a, int b, bool obstacle) {
    const Item& first = links[static_cast<std::size_t>(a)];
    const Item& second =
        obstacle ? obstacle_items[static_cast<std::size_t>(b)] : links[static_cast<std::size_t>(b)];
    Pair pair;
    pair.a = a;
    pair.b = b;
    pair.obstacle = obstacle;
    const btCollisionObjectWrapper w0(nullptr, first.shape.get(), first.object.get(),
                                      first.object->getWorldTransform(), -1, -1);
    const btCollisionObjectWrapper w1(nullptr, second.shape.get(), second.object.get(),
                                      second.object->getWorldTransform(), -1, -1);
    // No shared manifold: each algorithm makes its own, in the order of the bodies it expects
    // (a swapped one, such as box-sphere, puts the sphere first), and btManifoldResult then
    // stores every point relative to that manifold's body 0 and body 1. (A manifold handed in
    // with the other order would get the points of a swapped algorithm with A and B crossed.)
    pair.algorithm = dispatcher.findAlgorithm(&w0, &w1, nullptr, BT_CONTACT_POINT_ALGORITHMS);
    // One pass at the construction's poses makes the manifold (some algorithms make it in their
    // first processCollision), so that every pass after it uses the contact distance.
    btManifoldResult result(&w0, &w1);
    pair.algorithm->processCollision(&w0, &w1, dispatch_info, &result);
    pair.manifold = result.getPersistentManifold();
    if (pair.manifold != nullptr) {
      pair.manifold->setContactBreakingThreshold(distance);
      pair.manifold->clearManifold();
    }
    return pair;
  }

  [[nodiscard]] static std::string body_name(const model::Model& model, int body) {
    return body < 0 ? std::string("base") : model.bodies[static_cast<std::size_t>(body)].name;
  }

  // Link pairs of different bodies, parent-child pairs left out, then the pairs of bodies whose
  // shapes overlap in every sampled configuration.
  void build_self_pairs(const model::Model& model) {
    const int groups = model.dof() + 1;  // group 0: the base; body b: group b + 1
    auto group = [](const Item& item) { return item.body + 1; };
    auto adjacent = [&](int ga, int gb) {
      const int lo = std::min(ga, gb), hi = std::max(ga, gb);
      return hi > 0 && model.bodies[static_cast<std::size_t>(hi - 1)].parent + 1 == lo;
    };
    for (int ga = 0; ga < groups; ++ga) {
      for (int gb = ga + 1; gb < groups; ++gb) {
        if (adjacent(ga, gb)) {
          excluded.push_back(
              fmt::format("{}-{} (adjacent)", body_name(model, ga - 1), body_name(model, gb - 1)));
        }
      }
    }
    for (std::size_t i = 0; i < links.size(); ++i) {
      for (std::size_t j = i + 1; j < links.size(); ++j) {
        const int ga = group(links[i]), gb = group(links[j]);
        if (ga == gb || adjacent(ga, gb)) continue;
        self_pairs.push_back(new_pair(static_cast<int>(i), static_cast<int>(j), false));
      }
    }
    const auto width = static_cast<std::size_t>(groups);
    auto at = [&](int ga, int gb) {
      return static_cast<std::size_t>(std::min(ga, gb)) * width +
             static_cast<std::size_t>(std::max(ga, gb));
    };
    auto cell = [&](const Pair& p) {
      return at(group(links[static_cast<std::size_t>(p.a)]),
                group(links[static_cast<std::size_t>(p.b)]));
    };
    const std::vector<char> always =
        drop_always_overlapping(model, self_pairs, cell, width * width);
    for (int ga = 0; ga < groups; ++ga) {
      for (int gb = ga + 1; gb < groups; ++gb) {
        if (always[at(ga, gb)] != 0) {
          excluded.push_back(fmt::format("{}-{} (overlapping in all {} samples)",
                                         body_name(model, ga - 1), body_name(model, gb - 1),
                                         kAcmSamples));
        }
      }
    }
  }

  // Groups of pairs (cell(pair) < cells: a body pair, or a body and an obstacle) whose shapes
  // overlap in every one of kAcmSamples random configurations within the joint limits: those
  // pairs are released and removed from `pairs`; returns the flag per cell. A group is dropped
  // from the candidates at the first sample where none of its pairs overlaps, so the sampling
  // costs little beyond the groups that do overlap.
  template <class Cell>
  std::vector<char> drop_always_overlapping(const model::Model& model, std::vector<Pair>& pairs,
                                            const Cell& cell, std::size_t cells) {
    std::vector<char> always(cells, 0);
    for (const Pair& p : pairs) always[cell(p)] = 1;
    std::vector<char> overlap(cells, 0);
    std::mt19937 rng(kAcmSeed);
    Eigen::VectorXd q(model.dof());
    for (int s = 0; s < kAcmSamples && !pairs.empty(); ++s) {
      for (int i = 0; i < model.dof(); ++i) {
        const model::Joint& joint = model.bodies[static_cast<std::size_t>(i)].joint;
        const double lo = std::isfinite(joint.lower) ? joint.lower : -std::numbers::pi;
        const double hi = std::isfinite(joint.upper) ? joint.upper : std::numbers::pi;
        q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
      }
      place(model, q);
      std::fill(overlap.begin(), overlap.end(), 0);
      for (const Pair& p : pairs) {
        const std::size_t k = cell(p);
        if (always[k] == 0 || overlap[k] != 0) continue;
        if (penetrates(p)) overlap[k] = 1;
      }
      bool left = false;
      for (std::size_t k = 0; k < cells; ++k) {
        if (always[k] != 0 && overlap[k] == 0) always[k] = 0;
        left = left || always[k] != 0;
      }
      if (!left) break;
    }
    std::vector<Pair> kept;
    for (Pair& p : pairs) {
      if (always[cell(p)] != 0) {
        p.algorithm->~btCollisionAlgorithm();
        dispatcher.freeCollisionAlgorithm(p.algorithm);
      } else {
        kept.push_back(p);
      }
    }
    pairs = std::move(kept);
    return always;
  }

  void place(const model::Model& model, const Eigen::VectorXd& q) {
    const auto& world_T_body = model::forward_kinematics(model, data, q);
    for (Item& item : links) {
      if (item.body < 0) continue;  // the base never moves
      const Eigen::Isometry3d pose =
          world_T_body[static_cast<std::size_t>(item.body)] * item.offset;
      item.object->setWorldTransform(to_bullet(pose));
      item.centre = pose * item.sphere_centre;
    }
  }

  const Item& second_of(const Pair& pair) const {
    return pair.obstacle ? obstacle_items[static_cast<std::size_t>(pair.b)]
                         : links[static_cast<std::size_t>(pair.b)];
  }

  // Runs the pair's algorithm when the bounding spheres are within `reach_extra`; returns the
  // manifold holding the points (null when skipped). The caller clears it.
  btPersistentManifold* process(const Pair& pair, double reach_extra) {
    const Item& first = links[static_cast<std::size_t>(pair.a)];
    const Item& second = second_of(pair);
    const double reach = first.radius + second.radius + reach_extra;
    if ((first.centre - second.centre).squaredNorm() > reach * reach) return nullptr;
    const btCollisionObjectWrapper w0(nullptr, first.shape.get(), first.object.get(),
                                      first.object->getWorldTransform(), -1, -1);
    const btCollisionObjectWrapper w1(nullptr, second.shape.get(), second.object.get(),
                                      second.object->getWorldTransform(), -1, -1);
    btManifoldResult result(&w0, &w1);
    pair.algorithm->processCollision(&w0, &w1, dispatch_info, &result);
    // The algorithm installs its own manifold in the result (the one new_pair found).
    btPersistentManifold* manifold = result.getPersistentManifold();
    if (manifold != nullptr) manifold->setContactBreakingThreshold(distance);
    return manifold;
  }

  bool penetrates(const Pair& pair) {
    btPersistentManifold* manifold = process(pair, 0.0);
    if (manifold == nullptr) return false;
    bool hit = false;
    for (int c = 0; c < manifold->getNumContacts(); ++c) {
      hit = hit || manifold->getContactPoint(c).getDistance() < 0.0;
    }
    manifold->clearManifold();
    return hit;
  }

  void collect(const Pair& pair) {
    btPersistentManifold* manifold = process(pair, distance);
    if (manifold == nullptr) return;
    const Item& first = links[static_cast<std::size_t>(pair.a)];
    const Item& second = second_of(pair);
    // The manifold's points are relative to its body 0 and body 1 (positionWorldOnA on body 0,
    // the normal on body 1 pointing towards body 0); body 0 may be either side.
    const bool swapped = manifold->getBody0() != first.object.get();
    for (int c = 0; c < manifold->getNumContacts(); ++c) {
      const btManifoldPoint& pt = manifold->getContactPoint(c);
      const double d = pt.getDistance();
      if (!(d < distance)) continue;
      ContactPoint p;
      p.link = first.body;
      p.other_link = pair.obstacle ? -1 : second.body;
      p.obstacle = pair.obstacle ? second.obstacle : -1;
      p.on_link = from_bullet(swapped ? pt.getPositionWorldOnB() : pt.getPositionWorldOnA());
      p.on_other = from_bullet(swapped ? pt.getPositionWorldOnA() : pt.getPositionWorldOnB());
      p.normal = from_bullet(pt.m_normalWorldOnB);
      if (swapped) p.normal = -p.normal;
      p.distance = d;
      // Side A must be a link: the base's shapes come first in `links`, so a base-link pair
      // has the base as A; turn it round.
      if (p.link < 0) {
        std::swap(p.on_link, p.on_other);
        p.normal = -p.normal;
        p.link = second.body;
        p.other_link = -1;
      }
      const double norm = p.normal.norm();
      if (!(norm > 0.5) || !std::isfinite(norm)) continue;  // a degenerate point: no direction
      p.normal /= norm;
      if (found.size() < found.capacity()) found.push_back(p);
    }
    manifold->clearManifold();
  }
};

ContactWorld::ContactWorld(const model::Model& model, const ContactOptions& options)
    : impl_(std::make_unique<Impl>(model, options)) {}

ContactWorld::~ContactWorld() = default;

void ContactWorld::set_obstacles(const std::vector<ContactObstacle>& obstacles) {
  Impl& impl = *impl_;
  impl.release(impl.obstacle_pairs);
  impl.obstacle_items.clear();
  for (std::size_t j = 0; j < obstacles.size(); ++j) {
    impl.obstacle_items.push_back(Impl::make_item(obstacles[j].shape, -1, static_cast<int>(j)));
  }
  for (std::size_t i = 0; i < impl.links.size(); ++i) {
    if (impl.links[i].body < 0) continue;  // the base's shapes and the obstacles never move
    for (std::size_t j = 0; j < impl.obstacle_items.size(); ++j) {
      impl.obstacle_pairs.push_back(impl.new_pair(static_cast<int>(i), static_cast<int>(j), true));
    }
  }
  // A link that overlaps an obstacle in every configuration (an obstacle placed around a joint,
  // such as a sphere-world obstacle that stands for the arm's base) could never be pushed out:
  // the pair is left out, as always-overlapping link pairs are.
  const std::size_t count = obstacles.size();
  const auto dof = static_cast<std::size_t>(impl.kinematics.dof());
  auto cell = [&](const Impl::Pair& p) {
    return static_cast<std::size_t>(impl.links[static_cast<std::size_t>(p.a)].body) * count +
           static_cast<std::size_t>(p.b);
  };
  const std::vector<char> always =
      impl.drop_always_overlapping(impl.kinematics, impl.obstacle_pairs, cell, dof * count);
  impl.excluded = impl.excluded_self;
  for (std::size_t b = 0; b < dof; ++b) {
    for (std::size_t j = 0; j < count; ++j) {
      if (always[b * count + j] == 0) continue;
      impl.excluded.push_back(fmt::format("{}-obstacle {} '{}' (overlapping in all {} samples)",
                                          impl.kinematics.bodies[b].name, obstacles[j].id,
                                          obstacles[j].name, kAcmSamples));
    }
  }
  const std::size_t pairs = impl.obstacle_pairs.size() + impl.self_pairs.size();
  impl.found.reserve(4 * pairs + 4);
}

bool ContactWorld::empty() const {
  return impl_->self_pairs.empty() && impl_->obstacle_pairs.empty();
}

const std::vector<ContactPoint>& ContactWorld::detect(const model::Model& model,
                                                      const Eigen::VectorXd& q) {
  Impl& impl = *impl_;
  impl.found.clear();
  impl.place(model, q);
  for (const Impl::Pair& pair : impl.obstacle_pairs) impl.collect(pair);
  for (const Impl::Pair& pair : impl.self_pairs) impl.collect(pair);
  auto deeper = [](const ContactPoint& x, const ContactPoint& y) {
    if (x.distance != y.distance) return x.distance < y.distance;
    if (x.link != y.link) return x.link < y.link;
    return x.other_link != y.other_link ? x.other_link < y.other_link : x.obstacle < y.obstacle;
  };
  if (impl.found.size() > static_cast<std::size_t>(kMaxContacts)) {
    std::nth_element(impl.found.begin(), impl.found.begin() + kMaxContacts, impl.found.end(),
                     deeper);
    impl.found.resize(static_cast<std::size_t>(kMaxContacts));
  }
  std::sort(impl.found.begin(), impl.found.end(), deeper);
  return impl.found;
}

const model::Data& ContactWorld::data() const { return impl_->data; }

const std::vector<std::string>& ContactWorld::excluded_pairs() const { return impl_->excluded; }

}  // namespace arm::plant::detail
