#include "render/gpu_scene.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>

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
    case NodeType::Union: return kOpUnion;
    case NodeType::Morph: return kOpMorph;
  }
  return kOpUnion;
}

class Flattener {
 public:
  Flattener(const scene::Scene& scene, double t, GpuScene& out) : scene_(scene), t_(t), out_(out) {}

  // Emits `node` and returns nothing; tracks the stack depth the shader will need.
  void emit(const Node& node, const glm::mat4& worldFromParent, float parentScale,
            int inheritedMaterial) {
    float localScale = 1.0f;
    const glm::mat4 worldFromNode =
        worldFromParent * nodeTransform(scene_, node.transform, t_, localScale);
    const float scale = parentScale * localScale;
    const int material = node.material != scene::kNoMaterial ? node.material : inheritedMaterial;

    if (scene::isPrimitive(node.type)) {
      push();
      GpuNode record;
      record.header = glm::uvec4(opcodeOf(node.type), static_cast<std::uint32_t>(material), 0, 0);
      const glm::mat4 objectFromWorld = glm::inverse(worldFromNode);
      // GLM is column-major: row r of the affine part is (m[0][r], m[1][r], m[2][r], m[3][r]).
      for (int r = 0; r < 3; ++r)
        record.objectFromWorld[r] = glm::vec4(objectFromWorld[0][r], objectFromWorld[1][r],
                                              objectFromWorld[2][r], objectFromWorld[3][r]);
      record.extra.x = scale;
      fillParams(node, record);
      out_.nodes.push_back(record);
      return;
    }

    // Operators: the first child, then each further child followed by one binary op.
    for (size_t i = 0; i < node.children.size(); ++i) {
      emit(node.children[i], worldFromNode, scale, material);
      if (i == 0) continue;
      GpuNode op;
      op.header = glm::uvec4(opcodeOf(node.type),
                             node.material != scene::kNoMaterial
                                 ? static_cast<std::uint32_t>(node.material)
                                 : kGpuNoMaterial,
                             0, 0);
      if (node.type == NodeType::Morph)
        op.p0.x = std::clamp(value(node, 0), 0.0f, 1.0f);
      out_.nodes.push_back(op);
      --depth_;
    }
  }

 private:
  void push() {
    ++depth_;
    out_.maxStackDepth = std::max(out_.maxStackDepth, depth_);
  }

  float value(const Node& node, size_t i) const { return scene_.evaluate(node.params[i], t_); }

  void fillParams(const Node& node, GpuNode& record) const {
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
      default: break;
    }
  }

  const scene::Scene& scene_;
  double t_;
  GpuScene& out_;
  int depth_ = 0;
};

}  // namespace

glm::mat4 nodeTransform(const scene::Scene& scene, const scene::Transform& transform,
                        double timeSeconds, float& scaleOut) {
  const auto& tr = transform.translate;
  const auto& rot = transform.rotateDegrees;
  glm::mat4 m = glm::translate(glm::mat4(1.0f), glm::vec3(scene.evaluate(tr[0], timeSeconds),
                                                          scene.evaluate(tr[1], timeSeconds),
                                                          scene.evaluate(tr[2], timeSeconds)));
  // Applied to the object X first, then Y, then Z: worldFromObject = T * Rz * Ry * Rx * S.
  m = glm::rotate(m, glm::radians(scene.evaluate(rot[2], timeSeconds)), glm::vec3(0, 0, 1));
  m = glm::rotate(m, glm::radians(scene.evaluate(rot[1], timeSeconds)), glm::vec3(0, 1, 0));
  m = glm::rotate(m, glm::radians(scene.evaluate(rot[0], timeSeconds)), glm::vec3(1, 0, 0));
  scaleOut = std::max(scene.evaluate(transform.scale, timeSeconds), 1e-6f);
  return glm::scale(m, glm::vec3(scaleOut));
}

GpuScene flattenScene(const scene::Scene& scene, double timeSeconds) {
  GpuScene out;
  Flattener(scene, timeSeconds, out).emit(scene.root, glm::mat4(1.0f), 1.0f, 0);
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
    g.color = glm::vec4(m.color, m.reflective ? 1.0f : 0.0f);
    g.pattern = glm::vec4(m.pattern == scene::PatternType::Checker ? 1.0f : 0.0f, m.patternSize, 0, 0);
    g.colorB = glm::vec4(m.patternColor, 0.0f);
    out.materials.push_back(g);
  }
  for (const scene::PointLight& l : scene.lights) {
    GpuPointLight g;
    g.position = glm::vec4(l.position, 1.0f);
    g.color = glm::vec4(l.color, l.diffuse);
    g.ambient = glm::vec4(l.ambient, 0.0f);
    g.specular = glm::vec4(l.specular, l.shininess, 0, 0);
    g.attenuation = glm::vec4(l.attenuation, 0.0f);
    out.lights.push_back(g);
  }
  return out;
}

}  // namespace raymarch::render
