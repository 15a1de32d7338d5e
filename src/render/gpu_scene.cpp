#include "render/gpu_scene.h"

#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <limits>
#include <regex>
#include <sstream>
#include <string>
#include <utility>

#include "gpu/embedded_shaders.h"
#include "sdf/bounds.h"
#include "util/parallel.h"

namespace raymarch::render {
namespace {

using scene::Node;
using scene::NodeType;

GpuOp opcodeOf(NodeType type) {
  switch (type) {
    case NodeType::Sphere: return kOpSphere;
    case NodeType::Box: return kOpBox;
    case NodeType::Plane: return kOpPlane;
    case NodeType::Torus: return kOpTorus;
    case NodeType::Capsule: return kOpCapsule;
    case NodeType::RoundedBox: return kOpRoundedBox;
    case NodeType::BoxFrame: return kOpBoxFrame;
    case NodeType::CappedTorus: return kOpCappedTorus;
    case NodeType::Link: return kOpLink;
    case NodeType::Cylinder: return kOpCylinder;
    case NodeType::CappedCylinder: return kOpCappedCylinder;
    case NodeType::RoundedCylinder: return kOpRoundedCylinder;
    case NodeType::CappedCone: return kOpCappedCone;
    case NodeType::RoundCone: return kOpRoundCone;
    case NodeType::Ellipsoid: return kOpEllipsoid;
    case NodeType::Octahedron: return kOpOctahedron;
    case NodeType::Pyramid: return kOpPyramid;
    case NodeType::TriangularPrism: return kOpTriangularPrism;
    case NodeType::HexagonalPrism: return kOpHexagonalPrism;
    case NodeType::Triangle: return kOpTriangle;
    case NodeType::Quad: return kOpQuad;
    case NodeType::Segment: return kOpCapsule;
    case NodeType::Mandelbulb: return kOpMandelbulb;
    case NodeType::Custom: return kOpCustom;
    case NodeType::Union: return kOpUnion;
    case NodeType::Morph: return kOpMorph;
    case NodeType::Intersection: return kOpIntersection;
    case NodeType::Subtraction: return kOpSubtraction;
    case NodeType::SmoothUnion: return kOpSmoothUnion;
    case NodeType::SmoothIntersection: return kOpSmoothIntersection;
    case NodeType::SmoothSubtraction: return kOpSmoothSubtraction;
    case NodeType::ChamferUnion: return kOpChamferUnion;
    case NodeType::ChamferIntersection: return kOpChamferIntersection;
    case NodeType::ChamferSubtraction: return kOpChamferSubtraction;
    case NodeType::RoundUnion: return kOpRoundUnion;
    case NodeType::RoundIntersection: return kOpRoundIntersection;
    case NodeType::RoundSubtraction: return kOpRoundSubtraction;
    case NodeType::Onion: return kOpOnion;
    case NodeType::Round: return kOpRound;
    case NodeType::Elongate:
    case NodeType::Repeat:
    case NodeType::Mirror:
    case NodeType::Symmetry:
    case NodeType::Twist:
    case NodeType::Bend:
    case NodeType::Displace: return kOpDomainBegin;
  }
  return kOpUnion;
}

// GLM is column-major: row r of the affine part is (m[0][r], m[1][r], m[2][r], m[3][r]).
void setRows(GpuNode& record, const glm::mat4& objectFromWorld) {
  for (int r = 0; r < 3; ++r)
    record.objectFromWorld[r] = glm::vec4(objectFromWorld[0][r], objectFromWorld[1][r],
                                          objectFromWorld[2][r], objectFromWorld[3][r]);
}

// The rigid frame with `a` at the origin, b - a along +x and the plane of a, b, c as z = 0
// (frameFromObject). False if the three points are (nearly) collinear.
bool planarFrame(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::mat4& frameFromObject) {
  const glm::vec3 ab = b - a, ac = c - a;
  const glm::vec3 n = glm::cross(ab, ac);
  const float scale = glm::length(ab) * glm::length(ac);
  if (!(glm::length(n) > 1e-7f * scale) || !(scale > 0.0f)) return false;
  const glm::vec3 e1 = glm::normalize(ab), e3 = glm::normalize(n), e2 = glm::cross(e3, e1);
  glm::mat4 m(1.0f);
  for (int i = 0; i < 3; ++i) {  // rows e1, e2, e3
    m[i][0] = e1[i];
    m[i][1] = e2[i];
    m[i][2] = e3[i];
  }
  m[3] = glm::vec4(-glm::dot(e1, a), -glm::dot(e2, a), -glm::dot(e3, a), 1.0f);
  frameFromObject = m;
  return true;
}

// GpuMember::slack and stretch from the bounds walker's: GroundPlane::kFar (and 1) where
// there is no bound.
void memberSlack(const sdf::Slack& from, float& slack, float& stretch) {
  const bool known = from.known() && from.slack < GroundPlane::kFar && from.stretch < GroundPlane::kFar;
  slack = known ? from.slack : GroundPlane::kFar;
  stretch = known ? from.stretch : 1.0f;
}

class Flattener {
 public:
  Flattener(const scene::Scene& scene, double t, GpuScene& out, const FlattenOptions& options)
      : scene_(scene), t_(t), out_(out), options_(options) {}

  // Emits `node` and returns nothing; tracks the stack depth the shader will need.
  // `guardable`: a smaller value here can only lower the scene's distance (see kOpGuard).
  void emit(const Node& node, const glm::mat4& worldFromParent, float parentScale,
            int inheritedMaterial, bool guardable = false) {
    const size_t guard = out_.nodes.size();
    // NOTE: never the root: its box test would only add work.
    const bool guarded = options_.guards && guardable && &node != &scene_.root &&
                         !scene::isPrimitive(node.type) && hasPrimitives(node, options_.minPrimitives);
    if (guarded) {
      GpuNode record;
      record.header = glm::uvec4(kOpGuard, static_cast<std::uint32_t>(
                                               node.material != scene::kNoMaterial ? node.material : inheritedMaterial),
                                 0, 0);
      out_.nodes.push_back(record);
    }
    const bool chain = unionChain_;
    // A member of the top-level union (GpuScene::members); a hierarchy would reorder them.
    const bool member = chain && domains_ == 0 && node.type != NodeType::Union && options_.guards && !options_.hierarchy;
    blendMember_ = member && node.type == NodeType::SmoothUnion;
    // Below anything but a union, a member cannot be dropped: the chain to the root ends.
    unionChain_ = chain && node.type == NodeType::Union;
    emitNode(node, worldFromParent, parentScale, inheritedMaterial, guardable);
    unionChain_ = chain;
    if (guarded) closeGuard(guard, chain);
    if (member) {
      const sdf::Bounds& b = walker_.top();
      GpuMember m;
      m.begin = static_cast<std::uint32_t>(guard);
      m.end = static_cast<std::uint32_t>(out_.nodes.size());
      m.lo = b.lo;
      m.hi = b.hi;
      if (node.type == NodeType::SmoothUnion) m.blend = blend_;
      memberSlack(walker_.topSlack(), m.slack, m.stretch);
      out_.members.push_back(m);
    }
  }

 private:
  // Whether the subtree holds at least `count` primitives (this runs at every node, so the
  // count stops there).
  static bool hasPrimitives(const Node& node, int count) { return scene::primitiveCount(node, count) >= count; }

  // Whether child `index` of `node` keeps the guard condition of its parent.
  static bool childGuardable(const Node& node, size_t index) {
    if (opcodeOf(node.type) == kOpDomainBegin) return true;  // each keeps order (see kOpGuard)
    switch (node.type) {
      case NodeType::Union:
      case NodeType::Intersection:
      case NodeType::Morph:
      case NodeType::Round: return true;
      case NodeType::Subtraction: return index == 0;  // the second is negated
      default: return false;  // smooth, chamfer and round blends, onion
    }
  }

 public:
  void emitNode(const Node& node, const glm::mat4& worldFromParent, float parentScale,
                int inheritedMaterial, bool guardable) {
    float localScale = 1.0f;
    const glm::mat4 worldFromNode =
        worldFromParent * nodeTransform(scene_, node.transform, t_, localScale);
    const float scale = parentScale * localScale;
    const int material = node.material != scene::kNoMaterial ? node.material : inheritedMaterial;

    if (scene::isPrimitive(node.type)) {
      push();
      GpuNode record;
      record.header = glm::uvec4(opcodeOf(node.type), static_cast<std::uint32_t>(material), 0, 0);
      const glm::mat4 objectFromWorld = glm::affineInverse(worldFromNode);
      setRows(record, objectFromWorld);
      record.extra.x = scale;
      fillParams(node, record, objectFromWorld);
      // FlattenOptions::operandBounds: the ball's radius here, the operator's reach in append.
      if (operandBounds() && record.header.x != kOpCustom) record.extra.z = sdf::objectRadius(record);
      append(record);
      return;
    }

    if (opcodeOf(node.type) == kOpDomainBegin) {
      emitDomain(node, worldFromNode, scale, material, guardable);
      return;
    }

    if (options_.guards && options_.hierarchy && guardable && node.type == NodeType::Union &&
        node.children.size() >= static_cast<size_t>(kHierarchyMinChildren)) {
      emitUnionHierarchy(node, worldFromNode, scale, material);
      return;
    }

    // Operators: the first child, then each further child followed by one binary op.
    // A unary operator follows its only child and leaves the depth as it was.
    const bool unary = opcodeOf(node.type) == kOpOnion || opcodeOf(node.type) == kOpRound;
    // A smooth union member (emit): its one plane child and the others' box (GpuMember::blend).
    const bool blendMember = std::exchange(blendMember_, false);
    GpuMember::Blend blend;
    int planes = 0;
    bool othersBounded = true;
    glm::vec3 othersLo(std::numeric_limits<float>::infinity()), othersHi(-std::numeric_limits<float>::infinity());
    for (size_t i = 0; i < node.children.size(); ++i) {
      emit(node.children[i], worldFromNode, scale, material, guardable && childGuardable(node, i));
      if (blendMember && options_.guards) {
        const sdf::Bounds& b = walker_.top();
        if (node.children[i].type == NodeType::Plane) {
          ++planes;
          blend.plane = static_cast<std::uint32_t>(out_.nodes.size() - 1);  // a primitive: one record
        } else if (b.infinite() || !(b.lo.x <= b.hi.x && b.lo.y <= b.hi.y && b.lo.z <= b.hi.z)) {
          othersBounded = false;
        } else {
          othersLo = glm::min(othersLo, b.lo);
          othersHi = glm::max(othersHi, b.hi);
          float childSlack = 0.0f, childStretch = 1.0f;
          memberSlack(walker_.topSlack(), childSlack, childStretch);
          blend.slack = std::max(blend.slack, childSlack);
          blend.stretch = std::max(blend.stretch, childStretch);
        }
      }
      if (i == 0 && !unary) continue;
      append(operatorRecord(node, scale));
      if (!unary) --depth_;
    }
    blend_ = {};
    if (blendMember && planes == 1 && othersBounded && node.children.size() >= 2) {
      blend.found = true;
      blend.radius = operatorRecord(node, scale).p0.x;
      // Where each other child c is at least g + k, the member is at least g wherever the
      // plane is (each smooth minimum with the plane is then at least g): their box grown by
      // k is clear of the growth m g + s + (m - 1) k (outside a box grown by k, its
      // distance is at least k more).
      blend.slack = blend.slack >= GroundPlane::kFar ? GroundPlane::kFar
                                                     : blend.slack + (blend.stretch - 1.0f) * std::abs(blend.radius) * (1.0f + 1e-6f);
      blend.lo = othersLo;
      blend.hi = othersHi;
      blend_ = blend;
    }
  }

 private:
  // Begin record, the child in the domain's own frame, end record.
  void emitDomain(const Node& node, const glm::mat4& frameFromNode, float scale, int material,
                  bool guardable) {
    if (++domains_ > kGpuMaxDomains)
      fail(node, "domain operators nest too deeply: the shader saves " +
                     std::to_string(kGpuMaxDomains) + " points");
    GpuNode record;
    record.header = glm::uvec4(kOpDomainBegin, kGpuNoMaterial, domainKind(node.type), 0);
    setRows(record, glm::affineInverse(frameFromNode));
    record.extra.x = scale;
    switch (node.type) {
      case NodeType::Elongate: record.p0 = glm::vec4(glm::max(vec3At(node, 0), 0.0f), 0.0f); break;
      case NodeType::Repeat:
        for (int i = 0; i < 3; ++i) {
          const float period = std::max(value(node, static_cast<size_t>(i)), 0.0f);
          const float limit = value(node, static_cast<size_t>(3 + i));
          record.p0[i] = period > 0.0f ? period : 1.0f;
          record.p1[i] = period <= 0.0f ? 0.0f : limit < 0.0f ? kGpuUnlimited : std::round(limit);
        }
        break;
      case NodeType::Mirror: {
        const glm::vec3 n = vec3At(node, 0);
        const float length = glm::length(n);
        if (length < 1e-12f) fail(node, "mirror normal has zero length");
        record.p0 = glm::vec4(n / length, value(node, 3));
        break;
      }
      case NodeType::Symmetry: record.p0 = glm::vec4(vec3At(node, 0), 0.0f); break;
      case NodeType::Twist:
      case NodeType::Bend: record.p0.x = value(node, 0); break;
      default: {  // Displace
        const scene::Displacement& d = scene_.displacements[static_cast<size_t>(node.displacement)];
        record.header.w = static_cast<std::uint32_t>(node.displacement);
        record.p0 = glm::vec4(d.lipschitz, d.maxAmount, 0.0f, 0.0f);
        break;
      }
    }
    out_.nodes.push_back(record);
    const size_t childBegin = out_.nodes.size();
    emit(node.children[0], glm::mat4(1.0f), 1.0f, material, guardable);
    record.header.x = kOpDomainEnd;
    if (record.header.z == kDomainTwist || record.header.z == kDomainBend) boundWarp(record, childBegin);
    append(record);
    --domains_;
  }

  static std::uint32_t domainKind(NodeType type) {
    switch (type) {
      case NodeType::Elongate: return kDomainElongate;
      case NodeType::Repeat: return kDomainRepeat;
      case NodeType::Mirror: return kDomainMirror;
      case NodeType::Symmetry: return kDomainSymmetry;
      case NodeType::Twist: return kDomainTwist;
      case NodeType::Bend: return kDomainBend;
      default: return kDomainDisplace;
    }
  }

  // The accelerated walk regroups a wide union's children into a hierarchy of guarded
  // groups (a BVH built by median splits of their boxes' centres), since min is commutative:
  // the same distance, a few box tests instead of every child. Unbounded children (a floor)
  // stay outside it. Skipped where the hierarchy would overflow the shader's stack.
  static constexpr int kHierarchyMinChildren = 9;
  // emitInChunks: the chain cut into this many parts a thread.
  static constexpr size_t kPartsPerThread = 16;
  static constexpr size_t kHierarchyLeaf = 4;

  void emitUnionHierarchy(const Node& node, const glm::mat4& worldFromNode, float scale, int material) {
    // Each child is flattened once, into one scratch list (a range each), for its box; the
    // ranges are then spliced in hierarchy order. A child sits at most height + 1 values
    // above the current depth, so its own nested hierarchies see that depth for their stack
    // check.
    int height = 1;
    for (size_t n = node.children.size(); n > kHierarchyLeaf; n = (n + 1) / 2) ++height;
    if (depth_ + height + 2 > kGpuMaxStack) {  // flat, as the naive walk
      for (size_t i = 0; i < node.children.size(); ++i) emitUnionChild(node, i, i == 0, worldFromNode, scale, material);
      return;
    }
    Scratch scratch;
    scratch.children.resize(node.children.size());
    Flattener sub(scene_, t_, scratch.records, options_);
    const int base = depth_ + height + 1;
    sub.domains_ = domains_;
    sub.unionChain_ = unionChain_;
    std::vector<sdf::Bounds> boxes;
    std::vector<size_t> bounded, unbounded;
    for (size_t i = 0; i < node.children.size(); ++i) {
      Emitted& child = scratch.children[i];
      child.begin = scratch.records.nodes.size();
      sub.depth_ = base;
      scratch.records.maxStackDepth = base;
      sub.emit(node.children[i], worldFromNode, scale, material, true);
      child.end = scratch.records.nodes.size();
      child.depth = scratch.records.maxStackDepth - base;
      child.box = sub.walker_.top();
      child.lipschitz = sub.walker_.topLipschitz();
      sub.walker_.pop();
      boxes.push_back(child.box);
      (boxes.back().infinite() ? unbounded : bounded).push_back(i);
    }
    emitGroup(node, bounded, boxes, scratch, scale, material);
    for (size_t i : unbounded) spliceUnionChild(node, scratch, i, bounded.empty() && i == unbounded.front(), scale);
  }

 public:
  // The root's union chain (the unions reached from the root through unions, outside any
  // domain) flattened on a few threads, the same records as one thread's:
  // - the chain is cut where it has at least kPartsPerThread parts a thread: the members and
  //   the unions below the cut, each flattened whole (emit) by the thread that takes it next,
  //   into that thread's own records;
  // - this one then lays out the chain's guards and union records above the cut around them,
  //   as emit would (each part's box pushed on the walker, for the guards' boxes), and gives
  //   each part its place;
  // - the threads copy their parts' records there, moving their guards' jumps.
  // False where it stays on one thread (FlattenOptions::threads, the root is no union, a
  // hierarchy regroups unions, a chain of fewer parts): nothing is emitted then.
  bool emitInChunks(const Node& root) {
    const auto threads = static_cast<size_t>(util::threadsFor(options_.threads));
    if (threads < 2 || root.type != NodeType::Union || (options_.guards && options_.hierarchy)) return false;
    ChainPlan& plan = chainPlan();
    for (int levels = 0;; ++levels) {  // the cut: as shallow as gives the threads enough parts
      plan.steps.clear();
      plan.parts.clear();
      plan.frames.clear();
      plan.cut = false;
      planChain(root, glm::mat4(1.0f), 1.0f, 0, true, levels, plan);
      if (plan.parts.size() >= kPartsPerThread * threads || !plan.cut) break;
    }
    if (plan.parts.size() < 2 * threads) return false;
    plan.records.clear();
    plan.chunks.resize(threads);
    plan.taken.resize(threads);
    std::vector<std::exception_ptr> errors(threads);
    std::atomic<size_t> next{0};
    util::inParallel(static_cast<int>(threads), [&](int thread) {
      const auto c = static_cast<size_t>(thread);
      GpuScene& records = plan.chunks[c];
      std::vector<size_t>& taken = plan.taken[c];
      records.nodes.clear();
      records.members.clear();
      taken.clear();
      try {
        Flattener sub(scene_, t_, records, options_);
        GpuNode unionRecord;
        unionRecord.header.x = kOpUnion;
        for (size_t i; (i = next.fetch_add(1)) < plan.parts.size();) {
          ChainPart& part = plan.parts[i];
          taken.push_back(i);
          part.chunk = c;
          part.begin = records.nodes.size();
          part.memberBegin = records.members.size();
          records.maxStackDepth = 0;
          sub.depth_ = 0;
          sub.unionChain_ = true;
          sub.emit(*part.node, plan.frames[part.frame], part.scale, part.material, true);
          if (part.operand) sub.markOperand(unionRecord);  // the union record that follows it
          part.end = records.nodes.size();
          part.memberEnd = records.members.size();
          part.depth = records.maxStackDepth;
          if (options_.guards) {
            part.box = sub.walker_.top();
            part.lipschitz = sub.walker_.topLipschitz();
            part.slack = sub.walker_.topSlack();
            sub.walker_.pop();
          }
        }
      } catch (...) {
        errors[c] = std::current_exception();
      }
    });
    // The first part's error, as one thread's: a thread stops at its first, and takes its
    // parts in order.
    size_t failed = plan.parts.size();
    std::exception_ptr error;
    for (size_t c = 0; c < threads; ++c)
      if (errors[c] && plan.taken[c].back() < failed) {
        failed = plan.taken[c].back();
        error = errors[c];
      }
    if (error) std::rethrow_exception(error);
    size_t size = 0;  // NOTE: out_.nodes holds the last build's records, to overwrite
    layOutChain(plan, size);
    // NOTE: the records a rebuild of the same tree overwrites are not constructed again.
    out_.nodes.resize(size);
    util::inParallel(static_cast<int>(threads), [&](int thread) {
      const auto c = static_cast<size_t>(thread);
      const GpuScene& records = plan.chunks[c];
      for (const size_t i : plan.taken[c]) {
        const ChainPart& part = plan.parts[i];
        const auto shift = static_cast<std::uint32_t>(part.at - part.begin);  // modulo 2^32
        GpuNode* to = out_.nodes.data() + part.at;
        for (size_t k = part.begin; k < part.end; ++k, ++to) {
          *to = records.nodes[k];
          if (to->header.x == kOpGuard) to->header.z += shift;
        }
      }
    });
    for (const auto& [at, record] : plan.records) out_.nodes[at] = record;
    return true;
  }

 private:
  // emitInChunks' work, kept from rebuild to rebuild (the calling thread's, so that a rebuild
  // touches no fresh pages). A part of the chain: a member, or a union below the cut; what
  // emit takes for it (its parent's frame, scale and material), then where its records are.
  struct ChainPart {
    const Node* node = nullptr;
    size_t frame = 0;
    float scale = 1.0f;
    int material = 0;
    bool operand = false;  // not its union's first child: the union record follows it
    size_t chunk = 0, begin = 0, end = 0;  // its thread, and its records there
    size_t memberBegin = 0, memberEnd = 0;  // its GpuMembers (with guards) there
    size_t at = 0;  // its first record's place in the scene
    int depth = 0;  // the stack it needs above the depth where it starts
    sdf::Bounds box;
    float lipschitz = 1.0f;
    sdf::Slack slack;
  };
  // One step of the chain's emission above the cut (planChain): a union begins (its guard,
  // where it has one), a part, a union record, a union ends (its guard closes).
  struct ChainStep {
    enum Kind : std::uint8_t { kOpen, kMember, kCombine, kClose };
    Kind kind = kOpen;
    bool guarded = false;         // kOpen, kClose
    std::uint32_t material = 0;   // kOpen: the guard's
    size_t part = 0;              // kMember: its index in ChainPlan::parts
    const Node* node = nullptr;   // kCombine: the union
    float scale = 1.0f;           // kCombine: its world scale
  };
  struct ChainPlan {
    std::vector<ChainStep> steps;
    std::vector<ChainPart> parts;
    std::vector<glm::mat4> frames;                            // of the unions above the cut
    bool cut = false;                                         // a union below the cut
    std::vector<std::pair<size_t, GpuNode>> records;          // above the cut, and their places
    std::vector<GpuScene> chunks;                             // a thread's records
    std::vector<std::vector<size_t>> taken;                   // a thread's parts, in order
  };
  static ChainPlan& chainPlan() {
    thread_local ChainPlan plan;
    return plan;
  }

  // The chain below `node` in emit's order, down to `levels` unions below it: each union's
  // guard (where emit gives it one), its parts and union records, and each part with what
  // emit takes for it.
  void planChain(const Node& node, const glm::mat4& worldFromParent, float parentScale, int inheritedMaterial,
                 bool root, int levels, ChainPlan& plan) {
    float localScale = 1.0f;
    const size_t frame = plan.frames.size();
    plan.frames.push_back(worldFromParent * nodeTransform(scene_, node.transform, t_, localScale));
    const float scale = parentScale * localScale;
    const int material = node.material != scene::kNoMaterial ? node.material : inheritedMaterial;
    ChainStep open;
    open.kind = ChainStep::kOpen;
    open.guarded = options_.guards && !root && hasPrimitives(node, options_.minPrimitives);
    open.material = static_cast<std::uint32_t>(material);  // the guard's, as emit's
    plan.steps.push_back(open);
    for (size_t i = 0; i < node.children.size(); ++i) {
      const Node& child = node.children[i];
      if (child.type == NodeType::Union && levels > 0) {
        planChain(child, plan.frames[frame], scale, material, false, levels - 1, plan);
      } else {
        plan.cut = plan.cut || child.type == NodeType::Union;
        ChainPart part;
        part.node = &child;
        part.frame = frame;
        part.scale = scale;
        part.material = material;
        part.operand = i > 0;
        ChainStep step;
        step.kind = ChainStep::kMember;
        step.part = plan.parts.size();
        plan.steps.push_back(step);
        plan.parts.push_back(part);
      }
      if (i == 0) continue;
      ChainStep combine;
      combine.kind = ChainStep::kCombine;
      combine.node = &node;
      combine.scale = scale;
      plan.steps.push_back(combine);
    }
    ChainStep close;
    close.kind = ChainStep::kClose;
    close.guarded = open.guarded;
    plan.steps.push_back(close);
  }

  // The chain's steps laid out in a scene of `size` records: its guard and union records into
  // plan.records, each part's place and its GpuMembers (moved there) into out_, as emit would.
  void layOutChain(ChainPlan& plan, size_t& size) {
    std::vector<size_t> open;  // the guards not closed yet (their places in plan.records)
    for (const ChainStep& step : plan.steps) {
      switch (step.kind) {
        case ChainStep::kOpen:
          if (!step.guarded) break;
          open.push_back(plan.records.size());
          plan.records.emplace_back(size++, GpuNode{});
          plan.records.back().second.header = glm::uvec4(kOpGuard, step.material, 0, 0);
          break;
        case ChainStep::kMember: {
          ChainPart& part = plan.parts[step.part];
          part.at = size;
          size += part.end - part.begin;
          out_.maxStackDepth = std::max(out_.maxStackDepth, depth_ + part.depth);
          ++depth_;
          const auto shift = static_cast<std::uint32_t>(part.at - part.begin);  // modulo 2^32
          const GpuScene& records = plan.chunks[part.chunk];
          for (size_t k = part.memberBegin; k < part.memberEnd; ++k) {
            GpuMember member = records.members[k];
            member.begin += shift;
            member.end += shift;
            if (member.blend.found) member.blend.plane += shift;
            out_.members.push_back(member);
          }
          if (options_.guards) walker_.push(part.box, part.lipschitz, part.slack);
          break;
        }
        case ChainStep::kCombine: {
          const GpuNode op = operatorRecord(*step.node, step.scale);  // its operand marked by its thread
          plan.records.emplace_back(size++, op);
          if (options_.guards) walker_.add(op);
          --depth_;
          break;
        }
        case ChainStep::kClose:
          if (!step.guarded) break;
          fillGuard(plan.records[open.back()].second, static_cast<std::uint32_t>(size), true);
          open.pop_back();
          break;
      }
    }
  }

  // A child flattened on its own (its guards filled): its records' range in the scratch
  // list, the stack it needs above the depth where it starts, its box and Lipschitz bound.
  struct Emitted {
    size_t begin = 0, end = 0;
    int depth = 0;
    sdf::Bounds box;
    float lipschitz = 1.0f;
  };
  struct Scratch {
    GpuScene records;  // guard jumps relative to its start
    std::vector<Emitted> children;
  };

  void spliceUnionChild(const Node& node, Scratch& scratch, size_t i, bool first, float scale) {
    const Emitted& child = scratch.children[i];
    const auto begin = scratch.records.nodes.begin() + static_cast<long>(child.begin);
    const auto end = scratch.records.nodes.begin() + static_cast<long>(child.end);
    const auto shift = static_cast<std::uint32_t>(out_.nodes.size() - child.begin);  // modulo 2^32
    out_.maxStackDepth = std::max(out_.maxStackDepth, depth_ + child.depth);
    ++depth_;
    for (auto n = begin; n != end; ++n)
      if (n->header.x == kOpGuard) n->header.z += shift;
    out_.nodes.insert(out_.nodes.end(), begin, end);
    walker_.push(child.box, child.lipschitz);
    if (first) return;
    append(operatorRecord(node, scale));
    --depth_;
  }

  // Child `i` of a union, then (unless it is the first on the stack) the union record.
  void emitUnionChild(const Node& node, size_t i, bool first, const glm::mat4& worldFromNode, float scale,
                      int material) {
    emit(node.children[i], worldFromNode, scale, material, true);
    if (first) return;
    append(operatorRecord(node, scale));
    --depth_;
  }

  // `members` (indices into node.children) as one subtree on the stack.
  void emitGroup(const Node& node, std::vector<size_t> members, const std::vector<sdf::Bounds>& boxes,
                 Scratch& scratch, float scale, int material) {
    if (members.empty()) return;
    if (members.size() <= kHierarchyLeaf) {
      for (size_t k = 0; k < members.size(); ++k) spliceUnionChild(node, scratch, members[k], k == 0, scale);
      return;
    }
    glm::vec3 lo(sdf::kInfinity), hi(-sdf::kInfinity);
    for (size_t i : members) {
      const glm::vec3 c = (boxes[i].lo + boxes[i].hi) * 0.5f;
      lo = glm::min(lo, c);
      hi = glm::max(hi, c);
    }
    const glm::vec3 extent = hi - lo;
    const int axis = extent.x >= extent.y && extent.x >= extent.z ? 0 : extent.y >= extent.z ? 1 : 2;
    // Ties (children on a grid) keep the scene's order, so the records do not depend on the sort.
    std::sort(members.begin(), members.end(), [&](size_t a, size_t b) {
      const float ka = boxes[a].lo[axis] + boxes[a].hi[axis], kb = boxes[b].lo[axis] + boxes[b].hi[axis];
      return ka < kb || (ka == kb && a < b);
    });
    const size_t guard = out_.nodes.size();
    GpuNode record;
    record.header = glm::uvec4(kOpGuard, static_cast<std::uint32_t>(material), 0, 0);
    out_.nodes.push_back(record);
    const std::vector<size_t> left(members.begin(), members.begin() + static_cast<long>(members.size() / 2));
    const std::vector<size_t> right(members.begin() + static_cast<long>(members.size() / 2), members.end());
    emitGroup(node, left, boxes, scratch, scale, material);
    emitGroup(node, right, boxes, scratch, scale, material);
    append(operatorRecord(node, scale));
    --depth_;
    closeGuard(guard, unionChain_);
  }

  // The record before `record` (an operator's about to follow it) gets the operator's reach.
  void markOperand(const GpuNode& record) {
    const std::uint32_t op = record.header.x;
    if (operandBounds() && (op == kOpUnion || op == kOpSmoothUnion) && !out_.nodes.empty()) {
      GpuNode& operand = out_.nodes.back();
      if (operand.header.x < kOpUnion && operand.header.x != kOpCustom) {
        operand.extra.y = op == kOpUnion ? 0.0f : record.p0.x;
        operand.extra.w = 1.0f;
      }
    }
  }

  // FlattenOptions::operandBounds. In postfix order a primitive directly followed by a
  // binary operator is that operator's right operand (the value below it on the stack is the
  // left), so a union or smooth union record marks the primitive before it.
  bool operandBounds() const { return options_.guards && options_.operandBounds; }

  void append(const GpuNode& record) {
    markOperand(record);
    out_.nodes.push_back(record);
    if (options_.guards) walker_.add(record);
  }

  // The guard at `index` ends here: it gets the index past its subtree, the subtree's box
  // (the walker's top) and the margin within which the walk evaluates the subtree anyway
  // (so that rays cross into the box in steps that do not shrink towards its face).
  void closeGuard(size_t index, bool cullable) {
    fillGuard(out_.nodes[index], static_cast<std::uint32_t>(out_.nodes.size()), cullable);
  }
  // The guard that ends at record `end`, its subtree's box the walker's top.
  void fillGuard(GpuNode& guard, std::uint32_t end, bool cullable) const {
    guard.header.z = end;
    const sdf::Bounds& b = walker_.top();
    const bool usable = !b.infinite() && b.lo.x <= b.hi.x && b.lo.y <= b.hi.y && b.lo.z <= b.hi.z;
    guard.header.w = usable && cullable && domains_ == 0 ? kGuardCullable : 0u;
    guard.p0 = glm::vec4(usable ? b.lo : glm::vec3(0.0f), usable ? 0.0f : -1.0f);
    guard.p1 = glm::vec4(usable ? b.hi : glm::vec3(0.0f), usable ? 0.05f * glm::length(b.hi - b.lo) : 0.0f);
  }

  // Twist and bend end records get their child's extent (in the domain's frame) as a capped
  // cylinder about the warp's axis (p1 = radius, axial min, axial max): outside it the
  // distance to it is a far larger safe step than the Lipschitz-corrected one, which shrinks
  // like 1 / (k r).
  void boundWarp(GpuNode& end, size_t childBegin) const {
    constexpr float kHuge = 1e30f;
    sdf::BoundsWalker own;  // the naive walk keeps no boxes: the child's records once more
    if (!options_.guards)
      for (size_t i = childBegin; i < out_.nodes.size(); ++i) own.add(out_.nodes[i]);
    const sdf::Bounds child = options_.guards ? walker_.top() : own.empty() ? sdf::Bounds::everything() : own.top();
    const int u = 0, v = end.header.z == kDomainTwist ? 2 : 1, w = end.header.z == kDomainTwist ? 1 : 2;
    const float ru = std::max(std::abs(child.lo[u]), std::abs(child.hi[u]));
    const float rv = std::max(std::abs(child.lo[v]), std::abs(child.hi[v]));
    const float r = std::sqrt(ru * ru + rv * rv);
    end.p1 = std::isfinite(r) && std::isfinite(child.lo[w]) && std::isfinite(child.hi[w])
                 ? glm::vec4(r, child.lo[w], child.hi[w], 0.0f)
                 : glm::vec4(kHuge, -kHuge, kHuge, 0.0f);
  }

  void push() {
    ++depth_;
    out_.maxStackDepth = std::max(out_.maxStackDepth, depth_);
  }

  float value(const Node& node, size_t i) const { return scene_.evaluate(node.params[i], t_); }

  // `scale` is the node's world scale: the children's distances arrive in world units, so
  // lengths (radius, thickness) are scaled to match.
  GpuNode operatorRecord(const Node& node, float scale) const {
    GpuNode op;
    op.header = glm::uvec4(opcodeOf(node.type),
                           node.material != scene::kNoMaterial
                               ? static_cast<std::uint32_t>(node.material)
                               : kGpuNoMaterial,
                           0, 0);
    if (node.type == NodeType::Morph) op.p0.x = std::clamp(value(node, 0), 0.0f, 1.0f);
    else if (!node.params.empty()) op.p0.x = std::max(value(node, 0), 0.0f) * scale;
    return op;
  }

  glm::vec3 vec3At(const Node& node, size_t i) const {
    return glm::vec3(value(node, i), value(node, i + 1), value(node, i + 2));
  }

  [[noreturn]] void fail(const Node& node, const std::string& message) const {
    throw scene::SceneError(scene_.file, node.pos, message);
  }

  void fillParams(const Node& node, GpuNode& record, const glm::mat4& objectFromWorld) const {
    switch (node.type) {
      case NodeType::Sphere: record.p0.x = value(node, 0); break;
      case NodeType::Box: record.p0 = glm::vec4(value(node, 0), value(node, 1), value(node, 2), 0); break;
      case NodeType::Plane: {
        glm::vec3 n(value(node, 0), value(node, 1), value(node, 2));
        const float length = glm::length(n);
        if (length < 1e-12f)
          throw scene::SceneError(scene_.file, node.pos, "plane normal has zero length");
        record.p0 = glm::vec4(n / length, value(node, 3));
        break;
      }
      case NodeType::Torus: record.p0 = glm::vec4(value(node, 0), value(node, 1), 0, 0); break;
      case NodeType::Capsule:
        record.p0 = glm::vec4(value(node, 0), value(node, 1), value(node, 2), 0);
        record.p1 = glm::vec4(value(node, 3), value(node, 4), value(node, 5), value(node, 6));
        break;
      case NodeType::Segment:
        record.p0 = glm::vec4(vec3At(node, 0), 0.0f);
        record.p1 = glm::vec4(vec3At(node, 3), 0.0f);
        break;
      case NodeType::RoundedBox:
      case NodeType::BoxFrame: {
        // The rounding or the bar thickness cannot exceed the box; the frame's function
        // takes half the thickness.
        const glm::vec3 h = glm::max(vec3At(node, 0), 0.0f);
        const float limit = std::min(h.x, std::min(h.y, h.z));
        const float factor = node.type == NodeType::BoxFrame ? 0.5f : 1.0f;
        record.p0 = glm::vec4(h, factor * std::clamp(value(node, 3), 0.0f, limit));
        break;
      }
      case NodeType::CappedTorus: {
        const float half = glm::radians(std::clamp(value(node, 0), 0.0f, 180.0f));
        record.p0 = glm::vec4(std::sin(half), std::cos(half), value(node, 1), value(node, 2));
        break;
      }
      case NodeType::Link:
      case NodeType::CappedCone:
      case NodeType::RoundCone:
      case NodeType::Ellipsoid: record.p0 = glm::vec4(vec3At(node, 0), 0.0f); break;
      case NodeType::RoundedCylinder: {
        const float radius = value(node, 0), height = value(node, 2);
        const float rounding = std::clamp(value(node, 1), 0.0f, std::min(radius, height));
        record.p0 = glm::vec4(radius, rounding, height, 0.0f);
        break;
      }
      case NodeType::Custom: {
        const scene::CustomFunction& f = scene_.functions[static_cast<size_t>(node.function)];
        record.header.z = static_cast<std::uint32_t>(node.function);
        record.header.w = glm::floatBitsToUint(f.lipschitz);
        for (size_t i = 0; i < node.params.size(); ++i) (i < 4 ? record.p0 : record.p1)[static_cast<int>(i % 4)] = value(node, i);
        record.extra = glm::vec4(record.extra.x, f.bounds);
        break;
      }
      case NodeType::Mandelbulb:
        record.p0 = glm::vec4(std::clamp(value(node, 0), 2.0f, 32.0f),
                              std::round(std::clamp(value(node, 1), 1.0f, 64.0f)), 0, 0);
        break;
      case NodeType::Cylinder:
      case NodeType::Octahedron:
      case NodeType::Pyramid: record.p0.x = value(node, 0); break;
      case NodeType::CappedCylinder:
      case NodeType::TriangularPrism:
      case NodeType::HexagonalPrism: record.p0 = glm::vec4(value(node, 0), value(node, 1), 0, 0); break;
      case NodeType::Triangle: {
        const glm::vec3 a = vec3At(node, 0), b = vec3At(node, 3), c = vec3At(node, 6);
        glm::mat4 frame;
        if (!planarFrame(a, b, c, frame))
          fail(node, "triangle vertices a, b, c must not be collinear or coincide");
        const glm::vec3 bl = glm::vec3(frame * glm::vec4(b, 1.0f));
        const glm::vec3 cl = glm::vec3(frame * glm::vec4(c, 1.0f));
        setRows(record, frame * objectFromWorld);
        record.p0 = glm::vec4(bl.x, cl.x, cl.y, 0.0f);
        break;
      }
      case NodeType::Quad: {
        const glm::vec3 a = vec3At(node, 0), b = vec3At(node, 3), c = vec3At(node, 6),
                        d = vec3At(node, 9);
        glm::mat4 frame;
        if (!planarFrame(a, b, d, frame) || glm::length(c - b) == 0.0f ||
            glm::length(d - c) == 0.0f)
          fail(node, "quad vertices must be distinct and a, b, d not collinear");
        const glm::vec3 bl = glm::vec3(frame * glm::vec4(b, 1.0f));
        const glm::vec3 cl = glm::vec3(frame * glm::vec4(c, 1.0f));
        const glm::vec3 dl = glm::vec3(frame * glm::vec4(d, 1.0f));
        setRows(record, frame * objectFromWorld);
        record.p0 = glm::vec4(bl.x, dl.x, dl.y, cl.x);
        record.p1 = glm::vec4(cl.y, cl.z, 0.0f, 0.0f);
        break;
      }
      default: break;
    }
  }

  const scene::Scene& scene_;
  double t_;
  GpuScene& out_;
  FlattenOptions options_;
  sdf::BoundsWalker walker_;  // with guards: the box of every value on the shader's stack
  bool unionChain_ = true;    // the node emitted now reaches the root through unions alone
  bool blendMember_ = false;  // the node emitted now is a smooth union member (emit)
  GpuMember::Blend blend_;    // what emitNode found of that member's children
  int depth_ = 0;
  int domains_ = 0;
};

}  // namespace

glm::mat4 nodeTransform(const scene::Scene& scene, const scene::Transform& transform,
                        double timeSeconds, float& scaleOut) {
  const auto& tr = transform.translate;
  const auto& rot = transform.rotateDegrees;
  glm::mat4 m = glm::translate(glm::mat4(1.0f), glm::vec3(scene.evaluate(tr[0], timeSeconds),
                                                          scene.evaluate(tr[1], timeSeconds),
                                                          scene.evaluate(tr[2], timeSeconds)));
  if (transform.axisAngle) {
    const glm::vec3 axis(transform.axis[0].value, transform.axis[1].value, transform.axis[2].value);
    m = glm::rotate(m, glm::radians(scene.evaluate(transform.angleDegrees, timeSeconds)), glm::normalize(axis));
  } else {
    // Applied to the object X first, then Y, then Z: worldFromObject = T * Rz * Ry * Rx * S.
    // A zero angle is the identity: skipped, since most nodes turn about one axis or none.
    // NOTE: m * R about axis i changes only the two other columns, a and b (a, b, i in
    // cyclic order): m[a] c + m[b] s and m[b] c - m[a] s. A general glm::rotate builds the
    // whole matrix and multiplies it, a tenth of a 100 000-primitive rebuild.
    for (int i = 2; i >= 0; --i)
      if (const float degrees = scene.evaluate(rot[static_cast<size_t>(i)], timeSeconds); degrees != 0.0f) {
        const float radians = glm::radians(degrees), c = std::cos(radians), s = std::sin(radians);
        const int a = (i + 1) % 3, b = (i + 2) % 3;
        const glm::vec4 ma = m[a], mb = m[b];
        m[a] = ma * c + mb * s;
        m[b] = mb * c - ma * s;
      }
  }
  scaleOut = std::max(scene.evaluate(transform.scale, timeSeconds), 1e-6f);
  return glm::scale(m, glm::vec3(scaleOut));
}

std::string sceneShaderCode(const scene::Scene& scene) {
  std::string code =
      "// Generated from the scene file by render::sceneShaderCode: the scene's own GLSL (its\n"
      "// displacement expressions and custom functions). This file is the code of a scene with\n"
      "// none; the renderer compiles the scene's version in its place, and only when it changes\n"
      "// (a change of the tree's structure, never of a number). Included before sdf.lib.glsl.\n"
      "layout(std430, binding = 6) readonly buffer SceneVariables { float sceneVariables[]; };  // t, parameters\n"
      "float sceneDisplace(uint index, vec3 p) {\n";
  std::vector<std::string> names;
  for (size_t i = 0; i <= scene.parameters.size(); ++i)
    names.push_back("sceneVariables[" + std::to_string(i) + "]");
  names.insert(names.end(), {"p.x", "p.y", "p.z"});
  for (size_t i = 0; i < scene.displacements.size(); ++i)
    code += "  if (index == " + std::to_string(i) + "u) return " +
            scene.displacements[i].expression.toGlsl(names) + ";\n";
  code += "  return 0.0;\n}\n";
  if (!scene.functions.empty()) {
    for (size_t i = 0; i < scene.functions.size(); ++i) {
      const scene::CustomFunction& f = scene.functions[i];
      const std::string number = std::to_string(kCustomSourceString + static_cast<int>(i));
      code += "// begin \"" + f.sourceName + "\" as source string " + number + "\n";
      for (const auto& [line, text] : f.lines) code += "#line " + std::to_string(line) + " " + number + "\n" + text + "\n";
    }
    const std::string number = std::to_string(kGeneratedSourceString);
    code += "// begin \"generated scene code\" as source string " + number + "\n#line 1 " + number + "\n";
  }
  // Each custom distance is divided by its declared Lipschitz bound.
  code += "float sceneCustom(uint index, vec3 p, vec4 a, vec4 b) {\n";
  const char* slots[8] = {"a.x", "a.y", "a.z", "a.w", "b.x", "b.y", "b.z", "b.w"};
  for (size_t i = 0; i < scene.functions.size(); ++i) {
    const scene::CustomFunction& f = scene.functions[i];
    code += "  if (index == " + std::to_string(i) + "u) return " + f.name + "(p";
    for (size_t k = 0; k < f.parameters.size(); ++k) code += std::string(", ") + slots[k];
    code += ") / " + std::string(f.lipschitz == 1.0f ? "1.0" : std::to_string(f.lipschitz)) + ";\n";
  }
  return code + "  return 1e30;\n}\n";
}

std::string sceneCompileError(const scene::Scene& scene, const std::string& details) {
  // Mesa: "100:12(5): error: ...", NVIDIA: "100(12) : error C1008: ...".
  static const std::regex mesa(R"((\d+):(\d+)\(\d+\): (?:error|ERROR): ?(.*))");
  static const std::regex nvidia(R"((\d+)\((\d+)\) : (?:error|ERROR) ?(.*))");
  std::istringstream lines(details);
  for (std::string line; std::getline(lines, line);) {
    std::smatch m;
    if (!std::regex_search(line, m, mesa) && !std::regex_search(line, m, nvidia)) continue;
    const int index = std::stoi(m[1]) - kCustomSourceString;
    if (index < 0 || index >= static_cast<int>(scene.functions.size())) continue;
    const scene::CustomFunction& f = scene.functions[static_cast<size_t>(index)];
    return f.sourceName + ":" + std::string(m[2]) + ": in GLSL function '" + f.name + "': " +
           std::string(m[3]) + "\n" + details;
  }
  return details;
}

std::string programSourceWithSceneCode(const std::string& name, const std::string& sceneCode,
                                       const std::string& walkCode) {
  return gpu::expandIncludes(std::string(gpu::embeddedShader(name)), [&](const std::string& included) {
    if (included == "scene.lib.glsl") return sceneCode;
    if (included == "scene_walk.lib.glsl" && !walkCode.empty()) return walkCode;
    return std::string(gpu::embeddedShader(included));
  });
}

namespace {

// The world box of a member that is one infinite cylinder record (along its object y, radius
// p0.x): on the world axes that its axis has no part along, the cylinder's extent; on the
// others GroundPlane::kFar. False for any other member.
bool cylinderBox(const GpuNode& node, glm::vec3& lo, glm::vec3& hi) {
  if (node.header.x != kOpCylinder) return false;
  glm::mat3 worldFromObject;
  glm::vec3 centre;
  sdf::worldFromObject(node, worldFromObject, centre);
  const float radius = node.p0.x;
  for (int i = 0; i < 3; ++i) {
    // World axis i: worldFromObject's row i times q; q.y is unbounded.
    const float x = std::abs(worldFromObject[0][i]), y = std::abs(worldFromObject[1][i]), z = std::abs(worldFromObject[2][i]);
    if (y > 1e-6f * (x + y + z)) {
      lo[i] = -GroundPlane::kFar;
      hi[i] = GroundPlane::kFar;
      continue;
    }
    // NOTE: padded for the rounding of the inverse, as sdf::bounds pads its boxes.
    const float half = (x + z) * radius;
    const float pad = 1e-5f * (half + std::abs(centre[i])) + 1e-6f;
    lo[i] = centre[i] - half - pad;
    hi[i] = centre[i] + half + pad;
  }
  return true;
}

// A plane record's world distance dot(plane.xyz, p) + plane.w: extra.x (dot(q, n) - offset),
// q = objectFromWorld (p, 1).
glm::vec4 worldPlane(const GpuNode& node) {
  const glm::vec3 n(node.p0);
  const glm::vec4 world = n.x * node.objectFromWorld[0] + n.y * node.objectFromWorld[1] + n.z * node.objectFromWorld[2];
  return node.extra.x * glm::vec4(glm::vec3(world), world.w - node.p0.w);
}

// A wall beside the ground plane: a plane whose world normal runs along a world axis, its box
// the half-space behind it (where its distance is <= 0), kFar on the other axes. Outside
// that box grown by g along the axis the wall is more than g away (its distance's gradient
// is the unit normal). False for a plane at a slant.
bool wallBox(const GpuNode& node, glm::vec3& lo, glm::vec3& hi) {
  if (node.header.x != kOpPlane) return false;
  const glm::vec4 plane = worldPlane(node);
  const glm::vec3 a = glm::abs(glm::vec3(plane));
  const int axis = a.x >= a.y && a.x >= a.z ? 0 : (a.y >= a.z ? 1 : 2);
  if (a[(axis + 1) % 3] > 1e-6f * a[axis] || a[(axis + 2) % 3] > 1e-6f * a[axis] || !(a[axis] > 0.5f)) return false;
  // NOTE: the surface where plane[axis] x + w = 0, padded for rounding as sdf::bounds pads
  // its boxes (the normal's length is 1 within rounding).
  const float surface = -plane.w / plane[axis];
  const float pad = 1e-5f * std::abs(surface) + 1e-6f;
  lo = glm::vec3(-GroundPlane::kFar);
  hi = glm::vec3(GroundPlane::kFar);
  if (plane[axis] > 0.0f) hi[axis] = surface + pad;
  else lo[axis] = surface - pad;
  return true;
}

}  // namespace

GroundPlane findGroundPlane(const GpuScene& gpu) {
  // NOTE: between the members lie only the unions that combine them and the guards of union
  // subtrees, whose boxes are their members' (a guard's value is no nearer than its box): so
  // the flattening lists them (Grid.MembersAreTheTopLevelUnionsMembers). Not scanned for here:
  // at 100 000 primitives the scan of the records took 3 ms of a rebuild.
  constexpr int kMax = GroundPlane::kMaxBoxes;
  GroundPlane out;
  std::uint32_t planeRecord = 0;
  std::vector<std::uint32_t> planes;  // the one-record plane members
  // A smooth union member's other children: one more bounded box, grown by the blend radius.
  glm::vec3 blendLo(0.0f), blendHi(0.0f);
  float blendSlack = 0.0f, blendStretch = 1.0f;
  bool blended = false;
  glm::vec3 lo(std::numeric_limits<float>::infinity()), hi(-std::numeric_limits<float>::infinity());
  std::size_t bounded = 0;
  int reserved = 0;  // infinite cylinders: a box each, ahead of the bins
  for (const GpuMember& m : gpu.members) {
    glm::vec3 cylinderLo, cylinderHi;
    if (m.bounded()) {
      lo = glm::min(lo, glm::min(m.lo, m.hi));
      hi = glm::max(hi, glm::max(m.lo, m.hi));
      ++bounded;
    } else if (m.end == m.begin + 1 && cylinderBox(gpu.nodes[m.begin], cylinderLo, cylinderHi)) {
      if (reserved == kMax - 1) return {};  // too many to give each its box
      out.boxLo[reserved] = cylinderLo;
      out.boxHi[reserved] = cylinderHi;
      ++reserved;
    } else if (m.blend.found) {
      if (blended) return {};  // a second floor that shapes melt into
      planeRecord = m.blend.plane;
      blendLo = m.blend.lo - m.blend.radius;
      blendHi = m.blend.hi + m.blend.radius;
      blendSlack = m.blend.slack;
      blendStretch = m.blend.stretch;
      blended = true;
      lo = glm::min(lo, blendLo);
      hi = glm::max(hi, blendHi);
      ++bounded;
    } else if (m.end == m.begin + 1 && gpu.nodes[m.begin].header.x == kOpPlane) {
      planes.push_back(m.begin);
    } else {
      return {};  // an unbounded member that is not a plane
    }
  }
  // Of several planes (a room: floor, walls, ceiling) the ground is the one facing up the
  // most (+y), unless a smooth union member's is; each other one is a wall with a box of
  // its own, which a plane at a slant cannot have.
  if (!blended) {
    if (planes.empty()) return {};
    size_t best = 0;
    for (size_t k = 1; k < planes.size(); ++k)
      if (worldPlane(gpu.nodes[planes[k]]).y > worldPlane(gpu.nodes[planes[best]]).y) best = k;
    planeRecord = planes[best];
    planes.erase(planes.begin() + static_cast<long>(best));
  }
  for (const std::uint32_t wall : planes) {
    glm::vec3 wallLo, wallHi;
    if (reserved == kMax - 1 || !wallBox(gpu.nodes[wall], wallLo, wallHi)) return {};
    out.boxLo[reserved] = wallLo;
    out.boxHi[reserved] = wallHi;
    ++reserved;
  }
  if (bounded == 0 && reserved == 0) return {};
  // Each bounded box: the bounded members', then a smooth union member's other children's.
  auto forEachBox = [&](const auto& visit) {
    for (const GpuMember& m : gpu.members)
      if (m.bounded()) visit(glm::min(m.lo, m.hi), glm::max(m.lo, m.hi), m.slack, m.stretch);
    if (blended) visit(blendLo, blendHi, blendSlack, blendStretch);
  };
  const GpuNode& node = gpu.nodes[planeRecord];
  out.plane = worldPlane(node);
  out.word = node.header.y | ((planeRecord & 0xffffu) << 16);
  out.record = planeRecord;
  out.found = true;
  out.boxCount = reserved;
  out.lo = lo;
  out.hi = hi;
  for (int i = 0; i < reserved; ++i) {
    out.lo = glm::min(out.lo, out.boxLo[i]);
    out.hi = glm::max(out.hi, out.boxHi[i]);
  }
  const int slots = kMax - reserved;
  if (bounded <= static_cast<std::size_t>(slots)) {
    forEachBox([&](glm::vec3 boxLo, glm::vec3 boxHi, float slack, float stretch) {
      out.boxLo[out.boxCount] = boxLo;
      out.boxHi[out.boxCount] = boxHi;
      out.boxSlack[out.boxCount] = slack;
      out.boxStretch[out.boxCount] = stretch;
      ++out.boxCount;
    });
    return out;
  }
  // The bounded members' box [lo, hi] cut into as many cells as a power of two fits the free
  // slots, each halving given to the axis with the longest cell side.
  int cells = 1;
  while (cells * 2 <= slots) cells *= 2;
  glm::ivec3 cuts(1);
  const glm::vec3 extent = hi - lo;
  for (int halving = 1; halving < cells; halving *= 2) {
    const glm::vec3 side = extent / glm::vec3(cuts);
    const int axis = side.x >= side.y && side.x >= side.z ? 0 : (side.y >= side.z ? 1 : 2);
    cuts[axis] *= 2;
  }
  std::array<glm::vec3, kMax> binLo, binHi;
  std::array<float, kMax> binSlack, binStretch;
  binSlack.fill(0.0f);
  binStretch.fill(1.0f);
  binLo.fill(glm::vec3(std::numeric_limits<float>::infinity()));
  binHi.fill(glm::vec3(-std::numeric_limits<float>::infinity()));
  const glm::vec3 scale = glm::vec3(cuts) / glm::max(extent, glm::vec3(1e-30f));
  forEachBox([&](glm::vec3 mlo, glm::vec3 mhi, float slack, float stretch) {
    const glm::ivec3 c = glm::clamp(glm::ivec3((0.5f * (mlo + mhi) - lo) * scale), glm::ivec3(0), cuts - 1);
    const int bin = (c.z * cuts.y + c.y) * cuts.x + c.x;
    binSlack[bin] = std::max(binSlack[bin], slack);
    binStretch[bin] = std::max(binStretch[bin], stretch);
    binLo[bin] = glm::min(binLo[bin], mlo);
    binHi[bin] = glm::max(binHi[bin], mhi);
  });
  for (int bin = 0; bin < cells; ++bin) {
    if (!(binLo[bin].x <= binHi[bin].x)) continue;  // empty
    out.boxLo[out.boxCount] = binLo[bin];
    out.boxHi[out.boxCount] = binHi[bin];
    out.boxSlack[out.boxCount] = binSlack[bin];
    out.boxStretch[out.boxCount] = binStretch[bin];
    ++out.boxCount;
  }
  return out;
}

std::size_t primitiveRecords(const GpuScene& gpu) {
  return static_cast<std::size_t>(
      std::count_if(gpu.nodes.begin(), gpu.nodes.end(), [](const GpuNode& n) { return n.header.x < kOpUnion; }));
}

GpuScene flattenScene(const scene::Scene& scene, double timeSeconds, const FlattenOptions& options) {
  GpuScene out;
  flattenScene(scene, timeSeconds, options, out);
  return out;
}

void flattenScene(const scene::Scene& scene, double timeSeconds, const FlattenOptions& options, GpuScene& out) {
  std::vector<GpuNode> nodes = std::move(out.nodes);  // cleared below, or overwritten (emitInChunks)
  std::vector<GpuMember> members = std::move(out.members);
  members.clear();
  out = GpuScene{};
  out.nodes = std::move(nodes);
  out.members = std::move(members);
  out.shaderCode = sceneShaderCode(scene);
  out.variables.push_back(timeSeconds);
  for (const scene::Parameter& p : scene.parameters) out.variables.push_back(p.value);
  for (const scene::Displacement& d : scene.displacements) out.displacements.push_back(d.expression);
  for (const scene::CustomFunction& f : scene.functions)
    out.customFunctions.push_back(scene.file + ":" + std::to_string(f.pos.line) + ":" +
                                  std::to_string(f.pos.column) + ": function '" + f.name + "'");
  Flattener flattener(scene, timeSeconds, out, options);
  if (!flattener.emitInChunks(scene.root)) {
    out.nodes.clear();
    flattener.emit(scene.root, glm::mat4(1.0f), 1.0f, 0, true);
  }
  if (out.maxStackDepth > kGpuMaxStack)
    throw scene::SceneError(scene.file, scene.root.pos,
                            "the scene tree nests too deeply: the shader's stack holds " +
                                std::to_string(kGpuMaxStack) + " values, this tree needs " +
                                std::to_string(out.maxStackDepth));
  if (scene.materials.size() > kGpuMaxMaterials)
    throw scene::SceneError(scene.file, scene.root.pos,
                            "the scene has " + std::to_string(scene.materials.size()) +
                                " materials; the shader indexes at most " +
                                std::to_string(kGpuMaxMaterials));
  for (const scene::Material& m : scene.materials) {
    GpuMaterial g;
    g.color = glm::vec4(m.color, m.reflectivity);
    g.pattern = glm::vec4(static_cast<float>(m.pattern), m.patternSize, m.specular, m.shininess);
    g.colorB = glm::vec4(m.patternColor, static_cast<float>(m.patternAxis));
    out.materials.push_back(g);
  }
  for (const scene::PointLight& l : scene.lights) {
    GpuPointLight g;
    g.position = l.directional ? glm::vec4(l.direction, 0.0f) : glm::vec4(l.position, 1.0f);
    g.color = glm::vec4(l.color * l.intensity, l.diffuse);
    g.ambient = glm::vec4(l.ambient, 0.0f);
    g.specular = glm::vec4(l.specular, l.shininess, 0, 0);
    g.attenuation = glm::vec4(l.attenuation, 0.0f);
    out.lights.push_back(g);
  }
}

}  // namespace raymarch::render
