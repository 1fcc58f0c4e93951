// Cloth sequences simulated with Bullet soft bodies: a square sheet, random pins, wind gusts and
// rigid obstacles on a ground box (tumbling), or a sheet moved by two kinematic grips (held). See demea/data/generators.hpp for the contract.
#include <BulletSoftBody/btDefaultSoftBodySolver.h>
#include <BulletSoftBody/btSoftBodyHelpers.h>
#include <BulletSoftBody/btSoftBodyRigidBodyCollisionConfiguration.h>
#include <BulletSoftBody/btSoftRigidDynamicsWorld.h>
#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <optional>
#include <random>
#include <sstream>

#include "demea/core/error.hpp"
#include "demea/data/generators.hpp"

namespace demea {

namespace {

constexpr double kMillimetresPerMetre = 1000.0;

// Uniform doubles from a 64-bit engine without std distributions, whose output may differ
// between standard libraries.
class Random {
 public:
  explicit Random(uint64_t stream_seed) : engine_(stream_seed) {}
  double uniform(double lo = 0, double hi = 1) {
    return lo + (hi - lo) * static_cast<double>(engine_() >> 11) * 0x1.0p-53;
  }
  int index(int n) { return std::min(n - 1, static_cast<int>(uniform() * n)); }
  btVector3 unit_vector() {
    const double z = uniform(-1, 1), phi = uniform(0, 2 * M_PI), r = std::sqrt(1 - z * z);
    return btVector3(btScalar(r * std::cos(phi)), btScalar(r * std::sin(phi)), btScalar(z));
  }

 private:
  std::mt19937_64 engine_;
};

uint64_t sequence_seed(uint64_t run_seed, int sequence) {
  // splitmix64 of the pair, so neighbouring sequences get unrelated streams.
  uint64_t z = run_seed * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(sequence) + 1;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Owns one Bullet world; members are destroyed in reverse order, world first.
struct ClothWorld {
  btSoftBodyRigidBodyCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher{&configuration};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDefaultSoftBodySolver soft_solver;
  btSoftRigidDynamicsWorld world{&dispatcher, &broadphase, &solver, &configuration, &soft_solver};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btDefaultMotionState>> motion_states;
  std::vector<std::unique_ptr<btRigidBody>> bodies;
  std::unique_ptr<btSoftBody> cloth;

  ClothWorld() {
    const btVector3 gravity(0, btScalar(-9.81), 0);
    world.setGravity(gravity);
    btSoftBodyWorldInfo& info = world.getWorldInfo();
    info.m_gravity = gravity;
    info.air_density = btScalar(1.2);
    info.water_density = 0;
    info.m_broadphase = &broadphase;
    info.m_dispatcher = &dispatcher;
    info.m_sparsesdf.setDefaultVoxelsz(btScalar(0.01));
    info.m_sparsesdf.Initialize();
  }
  ~ClothWorld() {
    if (cloth) world.removeSoftBody(cloth.get());
    for (auto& body : bodies) world.removeRigidBody(body.get());
  }

  void add_static(std::unique_ptr<btCollisionShape> shape, const btTransform& where) {
    shape->setMargin(btScalar(0.002));
    motion_states.push_back(std::make_unique<btDefaultMotionState>(where));
    btRigidBody::btRigidBodyConstructionInfo info(0, motion_states.back().get(), shape.get());
    info.m_friction = btScalar(0.6);
    bodies.push_back(std::make_unique<btRigidBody>(info));
    world.addRigidBody(bodies.back().get());
    shapes.push_back(std::move(shape));
  }
};

// One to three spheres or boxes below the sheet, resting on the ground or raised on a pedestal.
std::string add_obstacles(ClothWorld& w, Random& rng) {
  w.add_static(std::make_unique<btBoxShape>(btVector3(3, btScalar(0.5), 3)),
               btTransform(btQuaternion::getIdentity(), btVector3(0, btScalar(-0.5), 0)));
  std::string names;
  const int count = 1 + rng.index(3);
  for (int i = 0; i < count; ++i) {
    const btVector3 at(btScalar(rng.uniform(-0.18, 0.18)), 0, btScalar(rng.uniform(-0.18, 0.18)));
    const double lift = rng.uniform() < 0.4 ? rng.uniform(0.05, 0.2) : 0.0;
    if (rng.uniform() < 0.5) {
      const double radius = rng.uniform(0.04, 0.14);
      w.add_static(std::make_unique<btSphereShape>(btScalar(radius)),
                   btTransform(btQuaternion::getIdentity(),
                               at + btVector3(0, btScalar(radius + lift), 0)));
      names += names.empty() ? "sphere" : ",sphere";
    } else {
      const btVector3 half(btScalar(rng.uniform(0.03, 0.14)), btScalar(rng.uniform(0.03, 0.12)),
                           btScalar(rng.uniform(0.03, 0.14)));
      const btQuaternion yaw(btVector3(0, 1, 0), btScalar(rng.uniform(0, M_PI)));
      w.add_static(std::make_unique<btBoxShape>(half),
                   btTransform(yaw, at + btVector3(0, half.y() + btScalar(lift), 0)));
      names += names.empty() ? "box" : ",box";
    }
  }
  return names;
}

// Template coordinates (ix, iy) -> world position of the sheet's rest state.
struct SheetFrame {
  btVector3 origin, u, v;  // position of (0, 0) and the steps along ix and iy
  btVector3 at(double ix, double iy) const {
    return origin + u * btScalar(ix) + v * btScalar(iy);
  }
};

SheetFrame random_sheet_frame(const ClothOptions& options, Random& rng, bool hanging) {
  const double side = options.side_m;
  const double step = side / (options.resolution - 1);
  const btQuaternion yaw(btVector3(0, 1, 0), btScalar(rng.uniform(0, 2 * M_PI)));
  const double tilt_angle = hanging ? rng.uniform(0, 0.6) : rng.uniform(0, 0.5);
  const btQuaternion tilt(rng.unit_vector().cross(btVector3(0, 1, 0)).normalized(),
                          btScalar(tilt_angle));
  const btQuaternion rotation = yaw * tilt;
  const btVector3 centre(0, btScalar(rng.uniform(0.3, 0.7) + (hanging ? 0.25 : 0.0)), 0);
  SheetFrame frame;
  frame.u = quatRotate(rotation, btVector3(btScalar(step), 0, 0));
  frame.v = quatRotate(rotation, btVector3(0, 0, btScalar(step)));
  const double half = (options.resolution - 1) / 2.0;
  frame.origin = centre - frame.u * btScalar(half) - frame.v * btScalar(half);
  return frame;
}

// Bullet node index -> template index, found from the rest positions so that any node order
// CreatePatch uses is mapped onto the template's (ix, iy) order.
std::vector<int> node_to_template(const btSoftBody& cloth, const SheetFrame& frame, int resolution) {
  const int n = resolution * resolution;
  if (cloth.m_nodes.size() != n) throw Error("cloth: Bullet patch has an unexpected node count");
  std::vector<int> remap(static_cast<size_t>(n), -1);
  std::vector<bool> taken(static_cast<size_t>(n), false);
  const btScalar uu = frame.u.length2(), vv = frame.v.length2();
  for (int i = 0; i < n; ++i) {
    const btVector3 d = cloth.m_nodes[i].m_x - frame.origin;
    const long ix = std::lround(d.dot(frame.u) / uu), iy = std::lround(d.dot(frame.v) / vv);
    const long t = iy * resolution + ix;
    if (ix < 0 || iy < 0 || ix >= resolution || iy >= resolution || taken[static_cast<size_t>(t)])
      throw Error("cloth: Bullet patch nodes do not form the template grid");
    taken[static_cast<size_t>(t)] = true;
    remap[static_cast<size_t>(i)] = static_cast<int>(t);
  }
  return remap;
}

struct PinChoice {
  std::vector<int> pinned;  // template indices
  std::string name;
};

PinChoice random_pins(int resolution, Random& rng) {
  const int last = resolution - 1;
  const auto id = [resolution](int ix, int iy) { return iy * resolution + ix; };
  const int corners[4] = {id(0, 0), id(last, 0), id(last, last), id(0, last)};
  const double pick = rng.uniform();
  const int c = rng.index(4);
  if (pick < 0.3) return {{}, "free"};
  if (pick < 0.5) return {{corners[c]}, "corner"};
  if (pick < 0.7) return {{corners[c], corners[(c + 1) % 4]}, "adjacent-corners"};
  if (pick < 0.8) return {{corners[c], corners[(c + 2) % 4]}, "opposite-corners"};
  PinChoice edge{{}, "edge"};
  for (int k = 0; k <= last; ++k) {
    const int along[4] = {id(k, 0), id(last, k), id(k, last), id(0, k)};
    edge.pinned.push_back(along[c]);
  }
  std::sort(edge.pinned.begin(), edge.pinned.end());
  return edge;
}

// Held mode: the sheet hangs in front of the camera (+z), its iy = 0 row on top, turned by at most
// 15 degrees, so global rotation stays small.
SheetFrame hanging_sheet_frame(const ClothOptions& options, Random& rng) {
  const double step = options.side_m / (options.resolution - 1);
  const btQuaternion rotation = btQuaternion(btVector3(0, 1, 0), btScalar(rng.uniform(-0.26, 0.26))) *
                                btQuaternion(btVector3(1, 0, 0), btScalar(rng.uniform(-0.15, 0.15)));
  SheetFrame frame;
  frame.u = quatRotate(rotation, btVector3(btScalar(step), 0, 0));
  frame.v = quatRotate(rotation, btVector3(0, btScalar(-step), 0));
  const double half = (options.resolution - 1) / 2.0;
  frame.origin = btVector3(0, btScalar(1.2), 0) - frame.u * btScalar(half) - frame.v * btScalar(half);
  return frame;
}

// Two grips, each a few template nodes held together like a pinch or a fist.
struct Grips {
  std::string name;
  std::array<std::vector<int>, 2> nodes;  // template indices
};

Grips random_grips(int resolution, Random& rng) {
  const int last = resolution - 1;
  const auto id = [resolution](int ix, int iy) { return iy * resolution + ix; };
  const auto pinch = [&](int ix, int iy, int dx, int dy) {  // a corner and its two grid neighbours
    return std::vector<int>{id(ix, iy), id(ix + dx, iy), id(ix, iy + dy)};
  };
  const double pick = rng.uniform();
  if (pick < 0.4) return {"top-corners", {pinch(0, 0, 1, 1), pinch(last, 0, -1, 1)}};
  if (pick < 0.75) {
    Grips g{"top-edge", {}};
    const int width = std::max(2, resolution / 5);  // each hand holds a fifth of the top edge
    for (int k = 0; k < width; ++k) {
      g.nodes[0].push_back(id(k, 0));
      g.nodes[1].push_back(id(last - k, 0));
    }
    return g;
  }
  return {"opposite-corners", {pinch(0, 0, 1, 1), pinch(last, last, -1, -1)}};
}

// Where the grips are over time: keyframes every 0.6 s blended with smoothstep. Each key holds a
// shared offset, the grips' spread (a share of their rest distance: below 1 pushes the sheet into
// folds, 1 pulls it taut) and a turn of the pair about the vertical (yaw) and the view axis (roll).
// The first key is the rest state, so the motion starts where the sheet was made.
struct GripPath {
  struct Key {
    btVector3 offset{0, 0, 0};
    double spread = 1, yaw = 0, roll = 0;
  };
  std::vector<Key> keys;
  double period = 0.6;

  Key at(double t) const {
    const double s = t / period;
    const size_t k = std::min(keys.size() - 2, static_cast<size_t>(s));
    const double a = std::clamp(s - static_cast<double>(k), 0.0, 1.0), w = a * a * (3 - 2 * a);
    const Key &p = keys[k], &q = keys[k + 1];
    return {p.offset * btScalar(1 - w) + q.offset * btScalar(w), p.spread + w * (q.spread - p.spread),
            p.yaw + w * (q.yaw - p.yaw), p.roll + w * (q.roll - p.roll)};
  }
};

GripPath random_grip_path(double seconds, Random& rng) {
  GripPath path;
  path.keys.emplace_back();
  const size_t keys = static_cast<size_t>(seconds / path.period) + 2;
  while (path.keys.size() < keys) {
    GripPath::Key key;
    key.offset = btVector3(btScalar(rng.uniform(-0.06, 0.06)), btScalar(rng.uniform(-0.05, 0.05)),
                           btScalar(rng.uniform(-0.08, 0.08)));
    key.spread = rng.uniform(0.45, 1.0);
    key.yaw = rng.uniform(-0.3, 0.3);
    key.roll = rng.uniform(-0.2, 0.2);
    path.keys.push_back(key);
  }
  return path;
}

// Moves the grips' nodes rigidly with their grip to the path's state at time t. Their mass is 0,
// so Bullet does not integrate them; the links pull the rest of the sheet after them.
class GripDriver {
 public:
  GripDriver(const Grips& grips, const std::vector<int>& template_to_node, const btSoftBody& cloth) {
    for (size_t g = 0; g < 2; ++g) {
      btVector3 sum(0, 0, 0);
      for (int t : grips.nodes[g]) {
        const int node = template_to_node[static_cast<size_t>(t)];
        nodes_[g].push_back(node);
        rest_[g].push_back(cloth.m_nodes[node].m_x);
        sum += cloth.m_nodes[node].m_x;
      }
      anchor_[g] = sum / btScalar(grips.nodes[g].size());
    }
    centre_ = (anchor_[0] + anchor_[1]) * btScalar(0.5);
  }

  void place(btSoftBody& cloth, const GripPath::Key& key) const {
    const btQuaternion turn = btQuaternion(btVector3(0, 1, 0), btScalar(key.yaw)) *
                              btQuaternion(btVector3(0, 0, 1), btScalar(key.roll));
    for (size_t g = 0; g < 2; ++g) {
      const btVector3 grip = centre_ + key.offset + quatRotate(turn, (anchor_[g] - centre_) * btScalar(key.spread));
      for (size_t i = 0; i < nodes_[g].size(); ++i) {
        btSoftBody::Node& node = cloth.m_nodes[nodes_[g][i]];
        node.m_x = grip + quatRotate(turn, rest_[g][i] - anchor_[g]);
        node.m_v = btVector3(0, 0, 0);
      }
    }
  }

 private:
  std::array<std::vector<int>, 2> nodes_;
  std::array<std::vector<btVector3>, 2> rest_;
  std::array<btVector3, 2> anchor_;
  btVector3 centre_;
};

std::unique_ptr<btSoftBody> make_cloth(ClothWorld& w, const ClothOptions& options,
                                       const SheetFrame& frame, Random& rng) {
  const int last = options.resolution - 1;
  std::unique_ptr<btSoftBody> cloth(btSoftBodyHelpers::CreatePatch(
      w.world.getWorldInfo(), frame.at(0, 0), frame.at(last, 0), frame.at(0, last),
      frame.at(last, last), options.resolution, options.resolution, 0, true));
  btSoftBody::Material* stretch = cloth->m_materials[0];
  stretch->m_kLST = 1;
  stretch->m_kAST = 1;
  // Distance-2 links resist bending; their softness sets how sharp the folds get.
  btSoftBody::Material* bend = cloth->appendMaterial();
  bend->m_kLST = btScalar(rng.uniform(0.05, 0.4));
  bend->m_kAST = 1;
  cloth->generateBendingConstraints(2, bend);
  cloth->m_cfg.piterations = 20;
  cloth->m_cfg.kDP = btScalar(0.01);
  cloth->m_cfg.kDF = btScalar(0.5);
  cloth->m_cfg.kDG = btScalar(rng.uniform(0.02, 0.08));
  cloth->m_cfg.kLF = btScalar(rng.uniform(0.01, 0.05));
  cloth->m_cfg.aeromodel = btSoftBody::eAeroModel::V_TwoSidedLiftDrag;
  cloth->m_cfg.collisions = btSoftBody::fCollision::SDF_RS;
  cloth->getCollisionShape()->setMargin(btScalar(0.004));
  cloth->setTotalMass(btScalar(0.1));
  return cloth;
}

// Wind that changes every half second, blended linearly between gust vectors.
struct Wind {
  std::vector<btVector3> gusts;
  double period = 0.5;
  btVector3 at(double t) const {
    const double s = t / period;
    const size_t k = std::min(gusts.size() - 2, static_cast<size_t>(s));
    const btScalar a = btScalar(std::min(1.0, s - static_cast<double>(k)));
    return gusts[k] * (1 - a) + gusts[k + 1] * a;
  }
};

Wind random_wind(double seconds, Random& rng) {
  Wind wind;
  const double strength = rng.uniform() < 0.25 ? 0.0 : rng.uniform(0.5, 4.0);
  const double heading = rng.uniform(0, 2 * M_PI);
  const size_t gusts = static_cast<size_t>(seconds / wind.period) + 2;
  for (size_t k = 0; k < gusts; ++k) {
    const double h = heading + rng.uniform(-0.6, 0.6);
    const double speed = strength * rng.uniform(0.3, 1.0);
    wind.gusts.emplace_back(btScalar(speed * std::cos(h)), btScalar(rng.uniform(-0.3, 0.3) * speed),
                            btScalar(speed * std::sin(h)));
  }
  return wind;
}

double max_relative_stretch(const Vertices& V, const Eigen::Matrix<int, Eigen::Dynamic, 2,
                                                                  Eigen::RowMajor>& edges,
                            const Eigen::VectorXd& rest_lengths) {
  double worst = 0;
  for (Eigen::Index e = 0; e < edges.rows(); ++e) {
    const double l = (V.row(edges(e, 0)) - V.row(edges(e, 1))).norm();
    worst = std::max(worst, std::abs(l - rest_lengths[e]) / rest_lengths[e]);
  }
  return worst;
}

void check_options(const ClothOptions& o) {
  if (o.resolution < 2) throw Error("cloth: resolution must be at least 2");
  if (!(o.side_m > 0)) throw Error("cloth: side must be positive");
  if (!(o.seconds > 0.25)) throw Error("cloth: sequences must last longer than 0.25 s");
  if (o.steps_per_second < 30 || o.substeps < 1) throw Error("cloth: time step too coarse");
  if (o.frames_per_sequence < 1) throw Error("cloth: frames per sequence must be positive");
}

}  // namespace

const char* to_string(ClothMode mode) { return mode == ClothMode::held ? "held" : "tumbling"; }

ClothMode cloth_mode_from_string(const std::string& name) {
  if (name == "tumbling") return ClothMode::tumbling;
  if (name == "held") return ClothMode::held;
  throw Error("cloth mode '" + name + "' is not one of tumbling, held");
}

TriMesh cloth_template(int resolution, double side_mm) {
  TriMesh mesh;
  const int r = resolution;
  mesh.V.resize(r * r, 3);
  for (int iy = 0; iy < r; ++iy)
    for (int ix = 0; ix < r; ++ix)
      mesh.V.row(iy * r + ix) << (ix / double(r - 1) - 0.5) * side_mm,
          (iy / double(r - 1) - 0.5) * side_mm, 0.0;
  mesh.F.resize(2 * (r - 1) * (r - 1), 3);
  int f = 0;
  for (int iy = 0; iy + 1 < r; ++iy)
    for (int ix = 0; ix + 1 < r; ++ix) {
      const int a = iy * r + ix, b = a + 1, c = a + r, d = c + 1;
      mesh.F.row(f++) << a, b, d;
      mesh.F.row(f++) << a, d, c;
    }
  return mesh;
}

ClothSequence simulate_cloth_sequence(const ClothOptions& options, int sequence) {
  check_options(options);
  Random rng(sequence_seed(options.seed, sequence));
  const TriMesh flat = cloth_template(options.resolution, options.side_m * kMillimetresPerMetre);
  const auto edges = unique_edges(flat.F);
  Eigen::VectorXd rest_lengths(edges.rows());
  for (Eigen::Index e = 0; e < edges.rows(); ++e)
    rest_lengths[e] = (flat.V.row(edges(e, 0)) - flat.V.row(edges(e, 1))).norm();

  ClothWorld w;
  ClothSequence result;
  const bool held = options.mode == ClothMode::held;
  PinChoice pins;
  Grips grips;
  if (held) {
    grips = random_grips(options.resolution, rng);
    for (const auto& grip : grips.nodes) pins.pinned.insert(pins.pinned.end(), grip.begin(), grip.end());
    std::sort(pins.pinned.begin(), pins.pinned.end());
  } else {
    pins = random_pins(options.resolution, rng);
  }
  const SheetFrame frame = held ? hanging_sheet_frame(options, rng) : random_sheet_frame(options, rng, !pins.pinned.empty());
  const std::string obstacles = held ? std::string() : add_obstacles(w, rng);
  w.cloth = make_cloth(w, options, frame, rng);
  const std::vector<int> remap = node_to_template(*w.cloth, frame, options.resolution);
  std::vector<int> template_to_node(remap.size());
  for (size_t i = 0; i < remap.size(); ++i) template_to_node[static_cast<size_t>(remap[i])] = static_cast<int>(i);
  for (int t : pins.pinned) w.cloth->setMass(template_to_node[static_cast<size_t>(t)], 0);
  w.world.addSoftBody(w.cloth.get());
  Wind wind = random_wind(options.seconds, rng);
  if (held)  // a draught at most: the grips move the sheet
    for (auto& gust : wind.gusts) gust *= btScalar(0.25);
  std::optional<GripDriver> driver;
  GripPath path;
  if (held) {
    driver.emplace(grips, template_to_node, *w.cloth);
    path = random_grip_path(options.seconds, rng);
  }

  std::ostringstream setup;
  setup.precision(3);
  if (held) setup << "grips=" << grips.name << " wind=" << wind.gusts[0].length() << "m/s";
  else setup << "pins=" << pins.name << " wind=" << wind.gusts[0].length() << "m/s obstacles=" << obstacles;
  result.setup = setup.str();
  result.pinned = pins.pinned;

  const double dt = 1.0 / (options.steps_per_second * options.substeps);
  const long long steps = std::llround(options.seconds * options.steps_per_second) * options.substeps;
  const long long warmup = std::llround(0.25 * options.steps_per_second) * options.substeps;
  const int n_frames = options.frames_per_sequence;
  std::vector<long long> sample_steps;
  for (int k = 1; k <= n_frames; ++k)
    sample_steps.push_back(warmup + (steps - warmup) * k / n_frames);

  size_t next = 0;
  for (long long s = 1; s <= steps && next < sample_steps.size(); ++s) {
    w.cloth->setWindVelocity(wind.at(static_cast<double>(s) * dt));
    if (driver) driver->place(*w.cloth, path.at(static_cast<double>(s) * dt));
    // maxSubSteps 0: exactly one step of dt, no time accumulator.
    w.world.stepSimulation(btScalar(dt), 0, btScalar(dt));
    if (s != sample_steps[next]) continue;
    ++next;
    Vertices V(static_cast<Eigen::Index>(remap.size()), 3);
    for (size_t i = 0; i < remap.size(); ++i) {
      const btVector3& x = w.cloth->m_nodes[static_cast<int>(i)].m_x;
      V.row(remap[i]) << x.x(), x.y(), x.z();
    }
    V *= kMillimetresPerMetre;
    V.rowwise() -= V.colwise().mean();
    result.max_edge_stretch.push_back(max_relative_stretch(V, edges, rest_lengths));
    result.frames.push_back(std::move(V));
  }
  return result;
}

}  // namespace demea
