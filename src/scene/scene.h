// The scene model: what a scene file describes, independent of how it is rendered.
//
//   raymarch::scene::Scene scene = raymarch::scene::loadScene("scenes/thesis.json");
//   const raymarch::scene::Node& root = scene.root;       // the SDF tree
//   float f = scene.evaluate(root.children[2].params[0], /*timeSeconds=*/1.0);
//
// Every number of a node (shape parameters, operator parameters, transforms) is a Number:
// a constant or an expression of the time t and the scene's named parameters, evaluated
// on the CPU each frame. Changing a parameter's value never changes the tree's structure.
#pragma once

#include <glm/glm.hpp>

#include <array>
#include <string>
#include <vector>

#include "render/settings.h"
#include "scene/expr.h"
#include "scene/json.h"

namespace raymarch::scene {

// A scalar that is a constant or an expression of t and parameters (index into
// Scene::expressions).
struct Number {
  float value = 0.0f;
  int expression = -1;
};

enum class NodeType {
  // primitives
  Sphere,
  Box,
  Plane,
  Torus,
  Capsule,
  RoundedBox,
  BoxFrame,
  CappedTorus,
  Link,
  Cylinder,
  CappedCylinder,
  RoundedCylinder,
  CappedCone,
  RoundCone,
  Ellipsoid,
  Octahedron,
  Pyramid,
  TriangularPrism,
  HexagonalPrism,
  Triangle,
  Quad,
  Segment,
  Mandelbulb,  // a distance estimator, not exact
  Custom,      // a GLSL function the scene defines (Scene::functions)
  // operators
  Union,
  Morph,
  Intersection,
  Subtraction,
  SmoothUnion,
  SmoothIntersection,
  SmoothSubtraction,
  ChamferUnion,
  ChamferIntersection,
  ChamferSubtraction,
  RoundUnion,
  RoundIntersection,
  RoundSubtraction,
  Onion,
  Round,
  // domain operators: one child, evaluated at a changed point
  Elongate,
  Repeat,
  Mirror,
  Symmetry,
  Twist,
  Bend,
  Displace,
};

// Primitives come before Union in NodeType; everything from Union on is an operator.
bool isPrimitive(NodeType type);
const char* nodeTypeName(NodeType type);

struct Transform {
  std::array<Number, 3> translate{};
  std::array<Number, 3> rotateDegrees{};  // applied X, then Y, then Z
  bool axisAngle = false;                 // rotate by angleDegrees about axis instead
  std::array<Number, 3> axis{};
  Number angleDegrees{};
  Number scale{1.0f, -1};                 // uniform; the distance is scaled back
};

inline constexpr int kNoMaterial = -1;

struct Node {
  NodeType type = NodeType::Union;
  std::string name;                // optional, for messages
  std::vector<Number> params;      // meaning per type: see docs/scene-format.md
  std::vector<Node> children;      // operators only
  Transform transform;
  int material = kNoMaterial;      // index into Scene::materials; inherited by children
  int displacement = -1;           // Displace: index into Scene::displacements
  int function = -1;               // Custom: index into Scene::functions
  json::SourcePos pos;
};

// The primitives in `node`'s subtree, counted up to `cap`: min(count, cap), so that a caller
// comparing with a threshold reads no more of the tree than it needs.
int primitiveCount(const Node& node, int cap);

// A displacement: an expression of the node-space point x, y, z (and t and the parameters)
// added to the child's distance. Its GLSL is generated from the same expression.
struct Displacement {
  expr::Expression expression;  // variables: t, the parameters in order, then x, y, z
  float lipschitz = 1.0f;       // declared bound of |grad| of the expression
  float maxAmount = 0.0f;       // declared bound of |value|: grows the bounding box
};

// Colour patterns, evaluated at the world-space point: checker (cubes of `size`), stripes
// (slabs of `size` across an axis), rings (cylinders of `size` about the y axis) and noise
// (smooth 3D value noise of feature size `size`, blending the two colours).
enum class PatternType { None, Checker, Stripes, Rings, Noise };

struct Material {
  std::string name;
  glm::vec3 color{0.8f};
  float reflectivity = 0.0f;      // 0 matte; > 0 reflects, weighting the reflection chain
  float specular = 1.0f;          // scales each light's specular strength
  float shininess = -1.0f;        // the specular exponent; < 0: each light's own
  PatternType pattern = PatternType::None;
  float patternSize = 1.0f;
  int patternAxis = 0;            // stripes: 0 x, 1 y, 2 z
  glm::vec3 patternColor{0.2f};   // the pattern's second colour
  bool reflective() const { return reflectivity > 0.0f; }
};

// A point light (the reference design's), or the scene's one directional light (the sun:
// no position, no attenuation; its shadow rays run to render.maxDistance).
struct PointLight {
  bool directional = false;
  glm::vec3 position{0.0f};
  glm::vec3 direction{0.0f, 1.0f, 0.0f};  // directional: unit vector towards the light
  glm::vec3 color{1.0f};
  float intensity = 1.0f;                 // scales diffuse and specular
  float diffuse = 0.8f;
  glm::vec3 ambient{0.03f, 0.04f, 0.1f};
  float specular = 0.5f;
  float shininess = 32.0f;
  glm::vec3 attenuation{1.0f, 0.009f, 0.00032f};  // constant, linear, quadratic
};

struct Camera {
  glm::vec3 position{0.0f};
  glm::vec3 forward{0.0f, 0.0f, -1.0f};  // unit
  glm::vec3 up{0.0f, 1.0f, 0.0f};
  // Ray = normalize(uv.x*right + uv.y*up + forward*focalLength), uv in [-1,1] on the
  // shorter image axis. The reference design used radians(45).
  float focalLength = 0.785398163f;
};

struct Sky {
  glm::vec3 color{0.30f, 0.36f, 0.60f};
  glm::vec3 gradient{-0.2f};  // sky = color + gradient * dir.y
};

// A named number with a range: a slider in the viewer, a variable in expressions.
struct Parameter {
  std::string name;
  float value = 0.0f;
  float defaultValue = 0.0f;
  float minimum = 0.0f;
  float maximum = 1.0f;
  json::SourcePos pos;
};

// A shape given as GLSL: `float name(vec3 p, float a, ...)`, written inline in the scene
// file ("glsl": a string or an array of lines) or in a file it names. It runs only in the
// shader; the C++ evaluator cannot evaluate it.
struct CustomFunction {
  std::string name;
  std::vector<std::string> parameters;  // after p, in order (at most 8)
  std::vector<float> defaults;
  float lipschitz = 1.0f;               // declared; the shader divides the distance by it
  glm::vec3 bounds{-1.0f};              // declared half-size of an origin-centred box; < 0: none
  std::string sourceName;               // the scene file, or the .glsl file it names
  std::vector<std::pair<int, std::string>> lines;  // (line in sourceName, text)
  json::SourcePos pos;
};

struct Scene {
  std::string file;
  Node root;
  std::vector<Material> materials;  // [0] is the default material
  std::vector<PointLight> lights;
  Camera camera;
  Sky sky;
  render::RenderSettings settings;
  std::vector<Parameter> parameters;
  std::vector<expr::Expression> expressions;  // variables: t, then parameters in order
  std::vector<Displacement> displacements;
  std::vector<CustomFunction> functions;

  // Thread-safe (a scratch list of variable values a thread).
  float evaluate(const Number& number, double timeSeconds) const {
    return number.expression < 0 ? number.value : evaluateExpression(number, timeSeconds);  // constants inline
  }
  float evaluateExpression(const Number& number, double timeSeconds) const;
  // Index into `parameters`, or -1.
  int findParameter(const std::string& name) const;
  // True if some number depends on time: the viewer re-uploads every frame only then.
  bool isAnimated() const;
};

// An error in a scene file: what() is "file:line:column: message".
class SceneError : public std::runtime_error {
 public:
  SceneError(const std::string& file, json::SourcePos pos, const std::string& message);
  std::string file;
  json::SourcePos pos;
  std::string message;
};

// Reads and validates a scene file. Throws SceneError (bad content) or std::runtime_error
// (unreadable file).
Scene loadScene(const std::string& path);
Scene parseScene(const std::string& text, const std::string& fileName);

}  // namespace raymarch::scene
