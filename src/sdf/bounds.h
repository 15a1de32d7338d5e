// Conservative world-space axis-aligned boxes of primitives and operators, for culling.
//
//   raymarch::sdf::Bounds b = raymarch::sdf::primitiveBounds(gpu.nodes[i]);
//   if (!b.infinite() && !b.contains(p)) ...  // p is off this primitive's surface
//   raymarch::sdf::Bounds all = raymarch::sdf::nodeBounds(gpu).back();  // the whole scene
//
// Computed from a flattened record (its packed parameters and objectFromWorld), so they
// describe exactly what the shader evaluates. Planes and infinite cylinders are infinite.
// A node's box B promises: where its distance is <= r (any r >= 0), p lies in B grown by r
// on every side. Exact distances keep that promise (the zero set is r = 0), and so does
// every operator built on them, which is what lets round, onion and smooth union grow a box.
// NOTE: an intersection of disjoint boxes is kept inverted (lo > hi, contains nothing), so
// that growing it later gives the intersection of the grown boxes.
#pragma once

#include <glm/glm.hpp>

#include <limits>
#include <vector>

#include "render/gpu_scene.h"

namespace raymarch::sdf {

inline constexpr float kInfinity = std::numeric_limits<float>::infinity();

struct Bounds {
  glm::vec3 lo{-kInfinity};
  glm::vec3 hi{kInfinity};

  static Bounds everything() { return {}; }
  bool infinite() const;
  bool contains(glm::vec3 p, float slack = 0.0f) const;
};

// The box holding the primitive's surface and inside (operators: everything).
Bounds primitiveBounds(const render::GpuNode& node);

// The radius of a ball about the primitive record's object-space origin that holds its
// surface and inside, in object units (padded for rounding), or 0 where there is none to
// trust: unbounded shapes (a plane, an infinite cylinder) and the estimates whose value may
// lie below the distance to that ball (the Mandelbulb, custom functions). The ellipsoid's
// is its largest radius (its bound is never below that ball's).
// Exact distances obey d(p) >= (|q| - radius) * scale, q the object-space point: the
// operand bounds' promise (render::FlattenOptions::operandBounds).
float objectRadius(const render::GpuNode& node);

// A record's worldFromObject: the inverse of its stored 3x4 objectFromWorld rows, as the
// linear part and the world point of the object's origin.
void worldFromObject(const render::GpuNode& node, glm::mat3& linear, glm::vec3& origin);

// One box per record of gpu.nodes, in the same postfix order: primitives as primitiveBounds;
// union and morph the hull of their children's; intersection (hard or smooth) the
// intersection; subtraction (hard or smooth) the first child's; smooth union the hull grown by
// k/4 (the most the quadratic smooth min lies below min); onion and round the child's grown by
// the thickness or radius.
std::vector<Bounds> nodeBounds(const render::GpuScene& gpu);

// nodeBounds and lipschitzBounds one record at a time, for code that emits records (the
// flattener fills guard boxes as it goes). add() returns false for records that leave the
// stack as it was (domain begin, guard); top() is then the last value's box, unchanged.
// How far below the distance dist to its box a value f may be: f >= (dist - slack) /
// stretch wherever dist >= slack (render::GpuMember::slack and stretch; BoundsWalker::add has
// the rules). slack kInfinity: no such bound (an estimate).
struct Slack {
  float slack = 0.0f;
  float stretch = 1.0f;
  // A hard or smooth intersection's value (or a subtraction from one) is at least the
  // largest of its operands' down to the last that is not one: their largest slack and
  // stretch, so that a nest of intersections takes its sqrt(3) once.
  float nestSlack = 0.0f;
  float nestStretch = 1.0f;
  bool nest = false;
  static Slack unknown() { return {kInfinity, 1.0f}; }
  bool known() const { return slack < kInfinity; }
};

class BoundsWalker {
 public:
  bool add(const render::GpuNode& node);
  // A subtree whose box is known already (a child flattened on its own, spliced in).
  void push(Bounds bounds, float lipschitz, Slack slack = Slack::unknown());
  void pop() { stack_.pop_back(); }
  const Bounds& top() const { return stack_.back().bounds; }
  float topLipschitz() const { return stack_.back().lipschitz; }
  const Slack& topSlack() const { return stack_.back().slack; }
  bool empty() const { return stack_.empty(); }

 private:
  struct Entry {  // one value on the shader's stack
    Bounds bounds;
    float lipschitz;
    Slack slack;
  };
  std::vector<Entry> stack_;
};

// The Lipschitz bound of the raw distance of each record (same order as gpu.nodes) over
// its bounding box: 1 for exact primitives and operators, the declared bound for
// displacement (1 + L), 1 + |rate| r for twist and bend (r: the farthest the child's box
// reaches from the axis), the product along nested domains. The marcher never divides by
// it: each inexact node divides its own distance by its bound, evaluated at the point.
std::vector<float> lipschitzBounds(const render::GpuScene& gpu);

}  // namespace raymarch::sdf
