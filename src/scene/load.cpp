// Scene file -> Scene. Every error names file:line:column and what was expected.
#include <algorithm>
#include <cerrno>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>

#include "scene/camera_io.h"
#include "scene/scene.h"
#include "util/strings.h"

namespace raymarch::scene {
namespace {

using json::SourcePos;
using util::nearestName;
using json::Value;

struct FieldSpec {
  const char* key;
  int count;                       // 1, 2 or 3 numbers
  std::array<float, 3> fallback;   // used when the key is absent and not required
  bool required;
  float minimum;                   // constants must be >= minimum ...
  bool strictlyPositive;           // ... or > 0
};

struct TypeSpec {
  NodeType type;
  const char* name;
  std::vector<FieldSpec> fields;
  int minChildren;
  int maxChildren;  // 0 for primitives
};

constexpr float kNoMin = -std::numeric_limits<float>::infinity();

// Letters, digits and _, not starting with a digit: a name expressions and GLSL accept.
bool isIdentifier(const std::string& name) {
  if (name.empty() || std::isdigit(static_cast<unsigned char>(name[0]))) return false;
  for (char c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return false;
  return true;
}

const std::vector<TypeSpec>& typeSpecs() {
  static const std::vector<TypeSpec> specs = {
      {NodeType::Sphere, "sphere", {{"radius", 1, {1, 0, 0}, true, 0, true}}, 0, 0},
      {NodeType::Box, "box", {{"halfSize", 3, {1, 1, 1}, true, 0, false}}, 0, 0},
      {NodeType::Plane,
       "plane",
       {{"normal", 3, {0, 1, 0}, false, kNoMin, false}, {"offset", 1, {0, 0, 0}, false, kNoMin, false}},
       0,
       0},
      {NodeType::Torus,
       "torus",
       {{"majorRadius", 1, {1, 0, 0}, true, 0, false},
        {"minorRadius", 1, {0.25f, 0, 0}, true, 0, true}},
       0,
       0},
      {NodeType::Capsule,
       "capsule",
       {{"a", 3, {0, 0, 0}, true, kNoMin, false},
        {"b", 3, {0, 1, 0}, true, kNoMin, false},
        {"radius", 1, {1, 0, 0}, true, 0, true}},
       0,
       0},
      {NodeType::RoundedBox,
       "roundedBox",
       {{"halfSize", 3, {1, 1, 1}, true, 0, false}, {"radius", 1, {0.1f, 0, 0}, true, 0, false}},
       0,
       0},
      {NodeType::BoxFrame,
       "boxFrame",
       {{"halfSize", 3, {1, 1, 1}, true, 0, false},
        {"thickness", 1, {0.1f, 0, 0}, true, 0, true}},
       0,
       0},
      {NodeType::CappedTorus,
       "cappedTorus",
       {{"angleDegrees", 1, {90, 0, 0}, true, 0, true},
        {"majorRadius", 1, {1, 0, 0}, true, 0, false},
        {"minorRadius", 1, {0.25f, 0, 0}, true, 0, true}},
       0,
       0},
      {NodeType::Link,
       "link",
       {{"length", 1, {1, 0, 0}, true, 0, false},
        {"majorRadius", 1, {1, 0, 0}, true, 0, false},
        {"minorRadius", 1, {0.25f, 0, 0}, true, 0, true}},
       0,
       0},
      {NodeType::Cylinder, "cylinder", {{"radius", 1, {1, 0, 0}, true, 0, true}}, 0, 0},
      {NodeType::CappedCylinder,
       "cappedCylinder",
       {{"height", 1, {1, 0, 0}, true, 0, true}, {"radius", 1, {1, 0, 0}, true, 0, true}},
       0,
       0},
      {NodeType::RoundedCylinder,
       "roundedCylinder",
       {{"radius", 1, {1, 0, 0}, true, 0, true},
        {"rounding", 1, {0.1f, 0, 0}, true, 0, false},
        {"height", 1, {1, 0, 0}, true, 0, true}},
       0,
       0},
      {NodeType::CappedCone,
       "cappedCone",
       {{"height", 1, {1, 0, 0}, true, 0, true},
        {"radiusBottom", 1, {1, 0, 0}, true, 0, false},
        {"radiusTop", 1, {0.5f, 0, 0}, true, 0, false}},
       0,
       0},
      {NodeType::RoundCone,
       "roundCone",
       {{"radiusBottom", 1, {1, 0, 0}, true, 0, false},
        {"radiusTop", 1, {0.5f, 0, 0}, true, 0, false},
        {"height", 1, {1, 0, 0}, true, 0, true}},
       0,
       0},
      {NodeType::Ellipsoid, "ellipsoid", {{"radii", 3, {1, 1, 1}, true, 0, true}}, 0, 0},
      {NodeType::Octahedron, "octahedron", {{"size", 1, {1, 0, 0}, true, 0, true}}, 0, 0},
      {NodeType::Pyramid, "pyramid", {{"height", 1, {1, 0, 0}, true, 0, true}}, 0, 0},
      {NodeType::TriangularPrism,
       "triangularPrism",
       {{"halfSize", 2, {1, 1, 0}, true, 0, true}},
       0,
       0},
      {NodeType::HexagonalPrism,
       "hexagonalPrism",
       {{"halfSize", 2, {1, 1, 0}, true, 0, true}},
       0,
       0},
      {NodeType::Triangle,
       "triangle",
       {{"a", 3, {0, 0, 0}, true, kNoMin, false},
        {"b", 3, {1, 0, 0}, true, kNoMin, false},
        {"c", 3, {0, 1, 0}, true, kNoMin, false}},
       0,
       0},
      {NodeType::Quad,
       "quad",
       {{"a", 3, {0, 0, 0}, true, kNoMin, false},
        {"b", 3, {1, 0, 0}, true, kNoMin, false},
        {"c", 3, {1, 1, 0}, true, kNoMin, false},
        {"d", 3, {0, 1, 0}, true, kNoMin, false}},
       0,
       0},
      {NodeType::Segment,
       "segment",
       {{"a", 3, {0, 0, 0}, true, kNoMin, false}, {"b", 3, {0, 1, 0}, true, kNoMin, false}},
       0,
       0},
      {NodeType::Mandelbulb,
       "mandelbulb",
       {{"power", 1, {8, 0, 0}, false, 2, false}, {"iterations", 1, {8, 0, 0}, false, 1, false}},
       0,
       0},
      {NodeType::Union, "union", {}, 1, std::numeric_limits<int>::max()},
      {NodeType::Morph, "morph", {{"factor", 1, {0.5f, 0, 0}, true, kNoMin, false}}, 2, 2},
      {NodeType::Intersection, "intersection", {}, 1, std::numeric_limits<int>::max()},
      {NodeType::Subtraction, "subtraction", {}, 2, 2},
      {NodeType::SmoothUnion,
       "smoothUnion",
       {{"radius", 1, {0, 0, 0}, true, 0, false}},
       1,
       std::numeric_limits<int>::max()},
      {NodeType::SmoothIntersection,
       "smoothIntersection",
       {{"radius", 1, {0, 0, 0}, true, 0, false}},
       1,
       std::numeric_limits<int>::max()},
      {NodeType::SmoothSubtraction,
       "smoothSubtraction",
       {{"radius", 1, {0, 0, 0}, true, 0, false}},
       2,
       2},
      {NodeType::ChamferUnion, "chamferUnion", {{"radius", 1, {0, 0, 0}, true, 0, false}}, 1,
       std::numeric_limits<int>::max()},
      {NodeType::ChamferIntersection, "chamferIntersection", {{"radius", 1, {0, 0, 0}, true, 0, false}}, 1,
       std::numeric_limits<int>::max()},
      {NodeType::ChamferSubtraction, "chamferSubtraction", {{"radius", 1, {0, 0, 0}, true, 0, false}}, 2, 2},
      {NodeType::RoundUnion, "roundUnion", {{"radius", 1, {0, 0, 0}, true, 0, false}}, 1,
       std::numeric_limits<int>::max()},
      {NodeType::RoundIntersection, "roundIntersection", {{"radius", 1, {0, 0, 0}, true, 0, false}}, 1,
       std::numeric_limits<int>::max()},
      {NodeType::RoundSubtraction, "roundSubtraction", {{"radius", 1, {0, 0, 0}, true, 0, false}}, 2, 2},
      {NodeType::Onion, "onion", {{"thickness", 1, {0.1f, 0, 0}, true, 0, true}}, 1, 1},
      {NodeType::Round, "round", {{"radius", 1, {0, 0, 0}, true, 0, false}}, 1, 1},
      {NodeType::Elongate, "elongate", {{"amount", 3, {0, 0, 0}, true, 0, false}}, 1, 1},
      // limit: absent means infinite repetition (packed as -1).
      {NodeType::Repeat,
       "repeat",
       {{"period", 3, {0, 0, 0}, true, 0, false}, {"limit", 3, {-1, -1, -1}, false, 0, false}},
       1,
       1},
      {NodeType::Mirror,
       "mirror",
       {{"normal", 3, {1, 0, 0}, false, kNoMin, false}, {"offset", 1, {0, 0, 0}, false, kNoMin, false}},
       1,
       1},
      // axes: a string such as "xz", read by readNode into three 0/1 numbers.
      {NodeType::Symmetry, "symmetry", {}, 1, 1},
      {NodeType::Twist, "twist", {{"rate", 1, {0, 0, 0}, true, kNoMin, false}}, 1, 1},
      {NodeType::Bend, "bend", {{"rate", 1, {0, 0, 0}, true, kNoMin, false}}, 1, 1},
      // expression, lipschitz and maxAmount: read by readNode (an expression of x, y, z).
      {NodeType::Displace, "displace", {}, 1, 1},
  };
  return specs;
}

const TypeSpec& specOf(NodeType type) {
  for (const TypeSpec& spec : typeSpecs())
    if (spec.type == type) return spec;
  throw std::logic_error("unknown node type");
}

std::string joinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& name : names) out += (out.empty() ? "" : ", ") + name;
  return out;
}

// "sphere, box, ...": every primitive's name, in table order.
std::string primitiveNames() {
  std::vector<std::string> names;
  for (const TypeSpec& spec : typeSpecs())
    if (spec.maxChildren == 0) names.push_back(spec.name);
  return joinNames(names);
}

// "union, morph, ...": every operator's name, in table order.
std::string operatorNames() {
  std::vector<std::string> names;
  for (const TypeSpec& spec : typeSpecs())
    if (spec.maxChildren > 0) names.push_back(spec.name);
  return joinNames(names);
}

class Reader {
 public:
  Reader(Scene& scene) : scene_(scene) {}

  [[noreturn]] void fail(SourcePos pos, const std::string& message) const {
    throw SceneError(scene_.file, pos, message);
  }

  void checkKeys(const Value& object, const std::vector<std::string>& allowed,
                 const std::string& context) const {
    for (const Value::Member& member : object.members) {
      bool known = false;
      for (const std::string& key : allowed) known = known || key == member.key;
      if (known) continue;
      std::string message = "unknown key '" + member.key + "' in " + context;
      const std::string nearest = nearestName(member.key, allowed);
      if (!nearest.empty()) message += " (did you mean '" + nearest + "'?)";
      message += "; expected one of: " + joinNames(allowed);
      fail(member.keyPos, message);
    }
  }

  const Value& expectObject(const Value& value, const std::string& what) const {
    if (!value.isObject()) fail(value.pos, expected(what, "an object", value));
    return value;
  }

  float number(const Value& value, const std::string& what) const {
    if (!value.isNumber()) fail(value.pos, expected(what, "a number", value));
    if (!std::isfinite(value.number)) fail(value.pos, what + " must be finite");
    return static_cast<float>(value.number);
  }

  float numberInRange(const Value& value, const std::string& what, double lo, double hi) const {
    const float x = number(value, what);
    if (x < lo || x > hi)
      fail(value.pos, what + " must be in [" + formatNumber(lo) + ", " + formatNumber(hi) +
                          "], got " + formatNumber(x));
    return x;
  }

  int integer(const Value& value, const std::string& what, int lo, int hi) const {
    const float x = numberInRange(value, what, lo, hi);
    if (std::floor(x) != x) fail(value.pos, what + " must be a whole number");
    return static_cast<int>(x);
  }

  bool boolean(const Value& value, const std::string& what) const {
    if (!value.isBool()) fail(value.pos, expected(what, "true or false", value));
    return value.boolean;
  }

  const std::string& string(const Value& value, const std::string& what) const {
    if (!value.isString()) fail(value.pos, expected(what, "a string", value));
    return value.string;
  }

  glm::vec3 vec3(const Value& value, const std::string& what) const {
    if (!value.isArray()) fail(value.pos, expected(what, "an array of 3 numbers", value));
    if (value.items.size() != 3)
      fail(value.pos, what + " must be an array of 3 numbers, got an array of " +
                          std::to_string(value.items.size()));
    return {number(value.items[0], what + "[0]"), number(value.items[1], what + "[1]"),
            number(value.items[2], what + "[2]")};
  }

  glm::vec3 color(const Value& value, const std::string& what) const {
    glm::vec3 c = vec3(value, what);
    for (int i = 0; i < 3; ++i)
      if (c[i] < 0.0f) fail(value.items[static_cast<size_t>(i)].pos, what + " must not be negative");
    return c;
  }

  // A number or a string holding an expression of t.
  Number scalar(const Value& value, const std::string& what) const {
    if (value.isNumber()) return {number(value, what), -1};
    if (!value.isString()) fail(value.pos, expected(what, "a number or an expression string", value));
    try {
      std::vector<std::string> variables = {"t"};
      for (const Parameter& p : scene_.parameters) variables.push_back(p.name);
      expr::Expression e = expr::Expression::parse(value.string, variables);
      if (e.isConstant()) return {static_cast<float>(e.eval({})), -1};
      scene_.expressions.push_back(std::move(e));
      const int index = static_cast<int>(scene_.expressions.size()) - 1;
      return {scene_.evaluate({0.0f, index}, 0.0), index};
    } catch (const expr::ExprError& error) {
      // Columns inside the string: +1 for the opening quote.
      fail({value.pos.line, value.pos.column + 1 + error.offset},
           "in expression for " + what + ": " + error.message);
    }
  }

  static std::string formatNumber(double x) {
    std::ostringstream out;
    out << x;
    return out.str();
  }

 private:
  static std::string expected(const std::string& what, const std::string& kind, const Value& got) {
    return what + " must be " + kind + ", got " + Value::kindName(got.kind);
  }

  Scene& scene_;
};

class SceneLoader {
 public:
  SceneLoader(Scene& scene) : scene_(scene), read_(scene) {}

  void load(const Value& top) {
    read_.expectObject(top, "the scene file");
    // "$schema" lets an editor find docs/scene.schema.json; the loader only checks its type.
    read_.checkKeys(top, {"scene", "parameters", "functions", "materials", "lights", "camera", "sky", "render", "$schema"},
                    "the top level");
    if (const Value* v = top.find("$schema")) read_.string(*v, "$schema");
    scene_.materials.push_back(Material{"default"});
    // Parameters first: expressions anywhere in the file may name them.
    if (const Value* v = top.find("parameters")) readParameters(*v);
    if (const Value* v = top.find("functions")) readFunctions(*v);
    if (const Value* v = top.find("materials")) readMaterials(*v);
    if (const Value* v = top.find("lights")) readLights(*v);
    if (const Value* v = top.find("camera")) readCamera(*v);
    if (const Value* v = top.find("sky")) readSky(*v);
    if (const Value* v = top.find("render")) readRender(*v);
    const Value* root = top.find("scene");
    if (root == nullptr)
      read_.fail(top.pos, "missing key 'scene': the SDF tree to render, e.g. "
                          "\"scene\": {\"type\": \"sphere\", \"radius\": 1}");
    scene_.root = readNode(*root);
  }

  void camera(const Value& value) { readCamera(value); }

 private:
  void readFunctions(const Value& value) {
    read_.expectObject(value, "'functions'");
    for (const Value::Member& member : value.members) {
      const std::string what = "function '" + member.key + "'";
      if (!isIdentifier(member.key) || member.key.rfind("gl_", 0) == 0)
        read_.fail(member.keyPos, "function names must be GLSL identifiers (letters, digits, _), got '" +
                                      member.key + "'");
      for (const TypeSpec& spec : typeSpecs())
        if (member.key == spec.name)
          read_.fail(member.keyPos, "function '" + member.key + "' has the name of a built-in node type");
      const Value& f = read_.expectObject(member.value, what);
      read_.checkKeys(f, {"glsl", "file", "parameters", "lipschitz", "bounds"}, what);
      CustomFunction function;
      function.name = member.key;
      function.pos = member.keyPos;
      const Value* glsl = f.find("glsl");
      const Value* file = f.find("file");
      if ((glsl == nullptr) == (file == nullptr))
        read_.fail(f.pos, what + " needs either \"glsl\" (the code: a string or an array of lines) or "
                                 "\"file\" (a .glsl file next to the scene)");
      if (glsl != nullptr) {
        function.sourceName = scene_.file;
        if (glsl->isArray()) {
          for (const Value& line : glsl->items)
            function.lines.push_back({line.pos.line, read_.string(line, "a line of glsl")});
        } else {
          function.lines.push_back({glsl->pos.line, read_.string(*glsl, "glsl")});
        }
      } else {
        const std::filesystem::path path =
            std::filesystem::path(scene_.file).parent_path() / read_.string(*file, "file");
        std::ifstream in(path);
        if (!in) read_.fail(file->pos, "cannot open '" + path.string() + "': " + std::strerror(errno));
        function.sourceName = path.string();
        int number = 0;
        for (std::string line; std::getline(in, line);) function.lines.push_back({++number, line});
      }
      std::string code;
      for (const auto& line : function.lines) code += line.second + "\n";
      if (code.find("float " + function.name + "(") == std::string::npos)
        read_.fail((glsl ? glsl : file)->pos, what + " must define float " + function.name +
                                                   "(vec3 p, ...) in its code");
      if (const Value* v = f.find("parameters")) {
        read_.expectObject(*v, what + " parameters");
        for (const Value::Member& p : v->members) {
          function.parameters.push_back(p.key);
          function.defaults.push_back(read_.number(p.value, what + " parameter '" + p.key + "' default"));
        }
        if (function.parameters.size() > 8)
          read_.fail(v->pos, what + " takes at most 8 parameters, got " + std::to_string(function.parameters.size()));
      }
      if (const Value* v = f.find("lipschitz")) function.lipschitz = read_.numberInRange(*v, what + " lipschitz", 1e-3, 1e6);
      if (const Value* v = f.find("bounds")) {
        function.bounds = read_.vec3(*v, what + " bounds");
        if (glm::any(glm::lessThanEqual(function.bounds, glm::vec3(0.0f))))
          read_.fail(v->pos, what + " bounds (the half-size of a box about the origin) must be > 0");
      }
      scene_.functions.push_back(std::move(function));
    }
  }

  void readMaterials(const Value& value) {
    read_.expectObject(value, "'materials'");
    for (const Value::Member& member : value.members) {
      const Value& m = read_.expectObject(member.value, "material '" + member.key + "'");
      read_.checkKeys(m, {"color", "reflective", "reflectivity", "specular", "shininess", "pattern"},
                      "material '" + member.key + "'");
      Material material;
      material.name = member.key;
      if (const Value* v = m.find("color")) material.color = read_.color(*v, "color");
      const Value* reflective = m.find("reflective");
      const Value* reflectivity = m.find("reflectivity");
      if (reflective && reflectivity)
        read_.fail(reflectivity->pos, "give either 'reflective' (true: reflectivity 1) or 'reflectivity', not both");
      if (reflective) material.reflectivity = read_.boolean(*reflective, "reflective") ? 1.0f : 0.0f;
      if (reflectivity) material.reflectivity = read_.numberInRange(*reflectivity, "reflectivity", 0, 1);
      if (const Value* v = m.find("specular")) material.specular = read_.numberInRange(*v, "specular", 0, 1e6);
      if (const Value* v = m.find("shininess")) material.shininess = read_.numberInRange(*v, "shininess", 0, 1e6);
      if (const Value* v = m.find("pattern")) readPattern(*v, material);
      scene_.materials.push_back(material);
    }
  }

  void readParameters(const Value& value) {
    read_.expectObject(value, "'parameters'");
    // x, y, z: the point in displacement expressions.
    static const std::vector<std::string> reserved = {"t", "pi", "tau", "e", "x", "y", "z"};
    for (const Value::Member& member : value.members) {
      const std::string what = "parameter '" + member.key + "'";
      if (!isIdentifier(member.key))
        read_.fail(member.keyPos, "parameter names must be identifiers (letters, digits, _), got '" +
                                      member.key + "'");
      for (const std::string& name : reserved)
        if (member.key == name)
          read_.fail(member.keyPos, "'" + name + "' is reserved in expressions; choose another parameter name");
      const Value& p = read_.expectObject(member.value, what);
      read_.checkKeys(p, {"default", "min", "max"}, what);
      const Value* def = p.find("default");
      const Value* lo = p.find("min");
      const Value* hi = p.find("max");
      if (!def || !lo || !hi)
        read_.fail(p.pos, what + " needs \"default\", \"min\" and \"max\" (the slider's range)");
      Parameter parameter;
      parameter.name = member.key;
      parameter.pos = member.keyPos;
      parameter.minimum = read_.number(*lo, what + " min");
      parameter.maximum = read_.number(*hi, what + " max");
      if (parameter.minimum > parameter.maximum)
        read_.fail(hi->pos, what + " max must be >= min");
      parameter.defaultValue = read_.numberInRange(*def, what + " default", parameter.minimum,
                                                   parameter.maximum);
      parameter.value = parameter.defaultValue;
      scene_.parameters.push_back(parameter);
    }
  }

  void readPattern(const Value& value, Material& material) {
    read_.expectObject(value, "'pattern'");
    read_.checkKeys(value, {"type", "size", "colors", "axis"}, "'pattern'");
    static const std::vector<std::string> names = {"checker", "stripes", "rings", "noise"};
    const Value* type = value.find("type");
    if (type == nullptr)
      read_.fail(value.pos, "pattern needs a \"type\" (one of: " + joinNames(names) + ")");
    const std::string& name = read_.string(*type, "pattern type");
    size_t index = 0;
    while (index < names.size() && names[index] != name) ++index;
    if (index == names.size()) {
      std::string message = "unknown pattern '" + name + "'";
      const std::string nearest = nearestName(name, names);
      if (!nearest.empty()) message += " (did you mean '" + nearest + "'?)";
      read_.fail(type->pos, message + "; expected one of: " + joinNames(names));
    }
    material.pattern = static_cast<PatternType>(index + 1);
    if (const Value* v = value.find("axis")) {
      if (material.pattern != PatternType::Stripes)
        read_.fail(value.findMember("axis")->keyPos, "only stripes take an 'axis'");
      const std::string& axis = read_.string(*v, "pattern axis");
      if (axis != "x" && axis != "y" && axis != "z")
        read_.fail(v->pos, "pattern axis must be \"x\", \"y\" or \"z\", got \"" + axis + "\"");
      material.patternAxis = axis[0] - 'x';
    }
    if (const Value* v = value.find("size")) {
      material.patternSize = read_.number(*v, "pattern size");
      if (material.patternSize <= 0.0f) read_.fail(v->pos, "pattern size must be > 0");
    }
    if (const Value* v = value.find("colors")) {
      if (!v->isArray() || v->items.size() != 2)
        read_.fail(v->pos, "pattern colors must be an array of 2 colours");
      material.color = read_.color(v->items[0], "colors[0]");
      material.patternColor = read_.color(v->items[1], "colors[1]");
    }
  }

  void readLights(const Value& value) {
    if (!value.isArray()) read_.fail(value.pos, "'lights' must be an array of lights");
    for (const Value& l : value.items) {
      read_.expectObject(l, "a light");
      PointLight light;
      if (const Value* type = l.find("type")) {
        const std::string& name = read_.string(*type, "light type");
        if (name != "point" && name != "directional") {
          std::string message = "unknown light type '" + name + "'";
          const std::string nearest = nearestName(name, {"point", "directional"});
          if (!nearest.empty()) message += " (did you mean '" + nearest + "'?)";
          read_.fail(type->pos, message + "; expected one of: point, directional");
        }
        light.directional = name == "directional";
      }
      if (light.directional) {
        read_.checkKeys(l, {"type", "direction", "color", "intensity", "diffuse", "ambient", "specular", "shininess"},
                        "a directional light");
        if (directionalSeen_) read_.fail(l.pos, "a scene has at most one directional light");
        directionalSeen_ = true;
        const Value* v = l.find("direction");
        if (v == nullptr)
          read_.fail(l.pos, "a directional light needs \"direction\": the direction towards the light");
        const glm::vec3 d = read_.vec3(*v, "direction");
        if (glm::length(d) < 1e-6f) read_.fail(v->pos, "the light direction has zero length");
        light.direction = glm::normalize(d);
        light.attenuation = glm::vec3(1.0f, 0.0f, 0.0f);
      } else {
        read_.checkKeys(l, {"type", "position", "color", "intensity", "diffuse", "ambient", "specular",
                            "shininess", "attenuation"},
                        "a light");
      }
      if (const Value* v = l.find("intensity")) light.intensity = read_.numberInRange(*v, "intensity", 0, 1e9);
      if (const Value* v = l.find("position")) light.position = read_.vec3(*v, "position");
      if (const Value* v = l.find("color")) light.color = read_.color(*v, "color");
      if (const Value* v = l.find("diffuse")) light.diffuse = read_.numberInRange(*v, "diffuse", 0, 1e6);
      if (const Value* v = l.find("ambient")) light.ambient = read_.color(*v, "ambient");
      if (const Value* v = l.find("specular"))
        light.specular = read_.numberInRange(*v, "specular", 0, 1e6);
      if (const Value* v = l.find("shininess"))
        light.shininess = read_.numberInRange(*v, "shininess", 0, 1e6);
      if (const Value* v = l.find("attenuation")) {
        light.attenuation = read_.vec3(*v, "attenuation");
        if (light.attenuation.x <= 0 || light.attenuation.y < 0 || light.attenuation.z < 0)
          read_.fail(v->pos, "attenuation [constant, linear, quadratic] needs constant > 0 and "
                             "the others >= 0");
      }
      scene_.lights.push_back(light);
    }
  }

  void readCamera(const Value& value) {
    read_.expectObject(value, "'camera'");
    read_.checkKeys(value, {"position", "lookAt", "forward", "up", "focalLength", "fovDegrees"},
                    "'camera'");
    Camera& camera = scene_.camera;
    if (const Value* v = value.find("position")) camera.position = read_.vec3(*v, "position");
    const Value* lookAt = value.find("lookAt");
    const Value* forward = value.find("forward");
    if (lookAt && forward) read_.fail(forward->pos, "give either 'lookAt' or 'forward', not both");
    glm::vec3 dir = camera.forward;
    if (lookAt) dir = read_.vec3(*lookAt, "lookAt") - camera.position;
    if (forward) dir = read_.vec3(*forward, "forward");
    if (glm::length(dir) < 1e-6f)
      read_.fail((lookAt ? lookAt : forward)->pos, "the camera direction has zero length");
    camera.forward = glm::normalize(dir);
    if (const Value* v = value.find("up")) camera.up = read_.vec3(*v, "up");
    if (glm::length(glm::cross(camera.forward, camera.up)) < 1e-6f)
      read_.fail(value.pos, "camera 'up' must not be parallel to its viewing direction");
    const Value* focal = value.find("focalLength");
    const Value* fov = value.find("fovDegrees");
    if (focal && fov) read_.fail(fov->pos, "give either 'focalLength' or 'fovDegrees', not both");
    if (focal) camera.focalLength = read_.numberInRange(*focal, "focalLength", 1e-3, 1e3);
    if (fov) {
      const float degrees = read_.numberInRange(*fov, "fovDegrees", 1, 179);
      camera.focalLength = 1.0f / std::tan(glm::radians(degrees) * 0.5f);
    }
  }

  void readSky(const Value& value) {
    read_.expectObject(value, "'sky'");
    read_.checkKeys(value, {"color", "gradient"}, "'sky'");
    if (const Value* v = value.find("color")) scene_.sky.color = read_.color(*v, "sky color");
    if (const Value* v = value.find("gradient")) scene_.sky.gradient = read_.vec3(*v, "sky gradient");
  }

  void readRender(const Value& value) {
    read_.expectObject(value, "'render'");
    read_.checkKeys(value,
                    {"maxSteps", "hitEpsilon", "hitFootprint", "maxDistance", "reflectionMaxSteps",
                     "reflectionMaxDistance", "shadows", "shadowK", "shadowMaxSteps",
                     "shadowOffset", "umbra", "normalEpsilon", "aa", "bounces", "gamma"},
                    "'render'");
    render::RenderSettings& s = scene_.settings;
    if (const Value* v = value.find("maxSteps")) s.maxSteps = read_.integer(*v, "maxSteps", 1, 100000);
    if (const Value* v = value.find("hitEpsilon")) s.hitEpsilon = read_.numberInRange(*v, "hitEpsilon", 0, 1);
    if (const Value* v = value.find("hitFootprint")) s.hitFootprint = read_.numberInRange(*v, "hitFootprint", 0, 2);
    if (const Value* v = value.find("maxDistance")) s.maxDistance = read_.numberInRange(*v, "maxDistance", 1e-3, 1e9);
    if (const Value* v = value.find("reflectionMaxSteps"))
      s.reflectionMaxSteps = read_.integer(*v, "reflectionMaxSteps", 1, 100000);
    if (const Value* v = value.find("reflectionMaxDistance"))
      s.reflectionMaxDistance = read_.numberInRange(*v, "reflectionMaxDistance", 1e-3, 1e9);
    if (const Value* v = value.find("shadows")) {
      const std::string& mode = read_.string(*v, "shadows");
      if (mode == "soft") s.shadows = render::ShadowMode::Soft;
      else if (mode == "hard") s.shadows = render::ShadowMode::Hard;
      else read_.fail(v->pos, "shadows must be \"soft\" or \"hard\", got \"" + mode + "\"");
    }
    if (const Value* v = value.find("shadowK")) s.shadowK = read_.numberInRange(*v, "shadowK", 1e-3, 1e6);
    if (const Value* v = value.find("shadowMaxSteps"))
      s.shadowMaxSteps = read_.integer(*v, "shadowMaxSteps", 1, 100000);
    if (const Value* v = value.find("shadowOffset")) s.shadowOffset = read_.numberInRange(*v, "shadowOffset", 0, 10);
    if (const Value* v = value.find("umbra")) s.umbra = read_.numberInRange(*v, "umbra", 0, 1);
    if (const Value* v = value.find("normalEpsilon"))
      s.normalEpsilon = read_.numberInRange(*v, "normalEpsilon", 1e-7, 1);
    if (const Value* v = value.find("aa")) s.supersample = read_.boolean(*v, "aa");
    if (const Value* v = value.find("bounces")) s.bounces = read_.integer(*v, "bounces", 0, render::kMaxBounces);
    if (const Value* v = value.find("gamma")) s.gamma = read_.numberInRange(*v, "gamma", 0.1, 10);
  }

  const TypeSpec& typeOf(const Value& node) {
    const Value* type = node.find("type");
    if (type == nullptr)
      read_.fail(node.pos, "a node needs a \"type\": a primitive (" + primitiveNames() +
                               ") or an operator (" + operatorNames() + ")");
    const std::string& name = read_.string(*type, "type");
    std::vector<std::string> names;
    for (const TypeSpec& spec : typeSpecs()) {
      if (name == spec.name) return spec;
      names.push_back(spec.name);
    }
    for (const CustomFunction& f : scene_.functions) {
      if (f.name == name) return customSpec_;
      names.push_back(f.name);
    }
    std::string message = "unknown primitive or operator '" + name + "'";
    const std::string nearest = nearestName(name, names);
    if (!nearest.empty()) message += " (did you mean '" + nearest + "'?)";
    read_.fail(type->pos, message + "; known: " + joinNames(names));
  }

  // A node of a custom function: its declared parameters as fields, with their defaults.
  Node readCustomNode(const Value& value) {
    const std::string& name = value.find("type")->string;
    int index = 0;
    while (scene_.functions[static_cast<size_t>(index)].name != name) ++index;
    const CustomFunction& f = scene_.functions[static_cast<size_t>(index)];
    Node node;
    node.type = NodeType::Custom;
    node.function = index;
    node.pos = value.pos;
    std::vector<std::string> allowed = {"type", "name", "material", "translate", "rotate", "scale"};
    allowed.insert(allowed.end(), f.parameters.begin(), f.parameters.end());
    read_.checkKeys(value, allowed, name);
    if (const Value* v = value.find("name")) node.name = read_.string(*v, "name");
    for (size_t i = 0; i < f.parameters.size(); ++i) {
      const Value* v = value.find(f.parameters[i]);
      node.params.push_back(v ? read_.scalar(*v, name + " " + f.parameters[i]) : Number{f.defaults[i], -1});
    }
    readTransform(value, node.transform);
    if (const Value* v = value.find("material")) node.material = materialIndex(*v);
    return node;
  }

  Node readNode(const Value& value) {
    read_.expectObject(value, "a scene node");
    const TypeSpec& spec = typeOf(value);
    if (&spec == &customSpec_) return readCustomNode(value);
    Node node;
    node.type = spec.type;
    node.pos = value.pos;
    const std::string what = std::string(spec.name);

    std::vector<std::string> allowed = {"type", "name", "material", "translate", "rotate", "scale"};
    for (const FieldSpec& field : spec.fields) allowed.push_back(field.key);
    if (spec.type == NodeType::Symmetry) allowed.push_back("axes");
    if (spec.type == NodeType::Displace)
      allowed.insert(allowed.end(), {"expression", "lipschitz", "maxAmount"});
    if (spec.maxChildren > 0) allowed.push_back("children");
    read_.checkKeys(value, allowed, what);

    if (const Value* v = value.find("name")) node.name = read_.string(*v, "name");
    for (const FieldSpec& field : spec.fields) readField(value, field, what, node.params);
    if (spec.type == NodeType::Symmetry) readAxes(value, node);
    if (spec.type == NodeType::Displace) readDisplacement(value, node);
    readTransform(value, node.transform);
    if (const Value* v = value.find("material")) node.material = materialIndex(*v);

    if (spec.maxChildren > 0) {
      const Value* children = value.find("children");
      if (children == nullptr || !children->isArray())
        read_.fail(children ? children->pos : value.pos,
                   what + " needs \"children\": an array of nodes");
      const int count = static_cast<int>(children->items.size());
      if (count < spec.minChildren || count > spec.maxChildren) {
        const std::string wanted = spec.minChildren == spec.maxChildren
                                       ? "exactly " + std::to_string(spec.minChildren)
                                       : "at least " + std::to_string(spec.minChildren);
        read_.fail(children->pos,
                   what + " takes " + wanted + (spec.minChildren == 1 ? " child" : " children") +
                       ", got " + std::to_string(count));
      }
      for (const Value& child : children->items) node.children.push_back(readNode(child));
    }
    return node;
  }

  // "axes": "xz" -> params (1, 0, 1).
  void readAxes(const Value& object, Node& node) {
    const Value* v = object.find("axes");
    if (v == nullptr)
      read_.fail(object.pos, "symmetry needs \"axes\": the axes to mirror, e.g. \"x\" or \"xz\"");
    const std::string& axes = read_.string(*v, "symmetry axes");
    std::array<float, 3> mask{0, 0, 0};
    for (size_t i = 0; i < axes.size(); ++i) {
      const char c = axes[i];
      if (c < 'x' || c > 'z' || mask[static_cast<size_t>(c - 'x')] != 0.0f)
        read_.fail({v->pos.line, v->pos.column + 1 + static_cast<int>(i)},
                   "symmetry axes must be distinct letters of x, y, z, got \"" + axes + "\"");
      mask[static_cast<size_t>(c - 'x')] = 1.0f;
    }
    if (axes.empty()) read_.fail(v->pos, "symmetry axes must name at least one of x, y, z");
    for (float m : mask) node.params.push_back({m, -1});
  }

  void readDisplacement(const Value& object, Node& node) {
    const Value* text = object.find("expression");
    const Value* lipschitz = object.find("lipschitz");
    const Value* maxAmount = object.find("maxAmount");
    if (!text || !lipschitz || !maxAmount)
      read_.fail(object.pos,
                 "displace needs \"expression\" (of x, y, z, t and parameters), \"lipschitz\" (a bound "
                 "of its gradient's length) and \"maxAmount\" (a bound of its absolute value)");
    Displacement d;
    std::vector<std::string> variables = {"t"};
    for (const Parameter& p : scene_.parameters) variables.push_back(p.name);
    variables.insert(variables.end(), {"x", "y", "z"});
    const std::string& source = read_.string(*text, "displace expression");
    try {
      d.expression = expr::Expression::parse(source, variables);
    } catch (const expr::ExprError& error) {
      read_.fail({text->pos.line, text->pos.column + 1 + error.offset},
                 "in displace expression: " + error.message);
    }
    d.lipschitz = read_.numberInRange(*lipschitz, "displace lipschitz", 0, 1e6);
    d.maxAmount = read_.numberInRange(*maxAmount, "displace maxAmount", 0, 1e6);
    scene_.displacements.push_back(std::move(d));
    node.displacement = static_cast<int>(scene_.displacements.size()) - 1;
  }

  void readField(const Value& object, const FieldSpec& field, const std::string& owner,
                 std::vector<Number>& out) {
    const Value* v = object.find(field.key);
    const std::string what = owner + " " + field.key;
    if (v == nullptr) {
      if (field.required)
        read_.fail(object.pos, owner + " needs \"" + field.key + "\" (" +
                                   (field.count == 1 ? std::string("a number")
                                                     : std::to_string(field.count) + " numbers") +
                                   ")");
      for (int i = 0; i < field.count; ++i) out.push_back({field.fallback[static_cast<size_t>(i)], -1});
      return;
    }
    auto check = [&](const Value& item, const Number& n) {
      if (n.expression >= 0) return;
      if (field.strictlyPositive && n.value <= 0.0f)
        read_.fail(item.pos, what + " must be > 0, got " + Reader::formatNumber(n.value));
      if (n.value < field.minimum)
        read_.fail(item.pos, what + " must be >= " + Reader::formatNumber(field.minimum) +
                                 ", got " + Reader::formatNumber(n.value));
    };
    if (field.count == 1) {
      Number n = read_.scalar(*v, what);
      check(*v, n);
      out.push_back(n);
      return;
    }
    if (!v->isArray() || static_cast<int>(v->items.size()) != field.count)
      read_.fail(v->pos, what + " must be an array of " + std::to_string(field.count) + " numbers");
    for (const Value& item : v->items) {
      Number n = read_.scalar(item, what);
      check(item, n);
      out.push_back(n);
    }
  }

  void readTransform(const Value& object, Transform& transform) {
    auto triple = [&](const char* key, std::array<Number, 3>& out) {
      const Value* v = object.find(key);
      if (v == nullptr) return;
      if (!v->isArray() || v->items.size() != 3)
        read_.fail(v->pos, std::string(key) + " must be an array of 3 numbers");
      for (size_t i = 0; i < 3; ++i) out[i] = read_.scalar(v->items[i], key);
    };
    triple("translate", transform.translate);
    const Value* rotate = object.find("rotate");
    if (rotate != nullptr && rotate->isObject()) {  // {"axis": [x, y, z], "degrees": a}
      read_.checkKeys(*rotate, {"axis", "degrees"}, "rotate");
      const Value* axis = rotate->find("axis");
      const Value* degrees = rotate->find("degrees");
      if (!axis || !degrees)
        read_.fail(rotate->pos, "rotate as an object needs \"axis\" ([x, y, z]) and \"degrees\"");
      const glm::vec3 a = read_.vec3(*axis, "rotate axis");
      if (glm::length(a) < 1e-6f) read_.fail(axis->pos, "the rotation axis has zero length");
      transform.axisAngle = true;
      for (int i = 0; i < 3; ++i) transform.axis[static_cast<size_t>(i)] = {a[i], -1};
      transform.angleDegrees = read_.scalar(*degrees, "rotate degrees");
    } else {
      triple("rotate", transform.rotateDegrees);
    }
    if (const Value* v = object.find("scale")) {
      transform.scale = read_.scalar(*v, "scale");
      if (transform.scale.expression < 0 && transform.scale.value <= 0.0f)
        read_.fail(v->pos, "scale must be > 0");
    }
  }

  int materialIndex(const Value& value) {
    const std::string& name = read_.string(value, "material");
    std::vector<std::string> names;
    for (size_t i = 0; i < scene_.materials.size(); ++i) {
      if (scene_.materials[i].name == name) return static_cast<int>(i);
      names.push_back(scene_.materials[i].name);
    }
    std::string message = "undefined material '" + name + "'";
    const std::string nearest = nearestName(name, names);
    if (!nearest.empty()) message += " (did you mean '" + nearest + "'?)";
    read_.fail(value.pos, message + "; defined: " + joinNames(names));
  }

  Scene& scene_;
  Reader read_;
  bool directionalSeen_ = false;
  const TypeSpec customSpec_{NodeType::Custom, "custom function", {}, 0, 0};
};

}  // namespace

bool isPrimitive(NodeType type) {
  return static_cast<int>(type) < static_cast<int>(NodeType::Union);
}

int primitiveCount(const Node& node, int cap) {
  int count = 0;
  auto visit = [&](auto& self, const Node& n) -> void {
    if (isPrimitive(n.type)) {
      ++count;
      return;
    }
    for (const Node& child : n.children) {
      if (count >= cap) return;
      self(self, child);
    }
  };
  visit(visit, node);
  return std::min(count, cap);
}

const char* nodeTypeName(NodeType type) {
  return type == NodeType::Custom ? "custom function" : specOf(type).name;
}

SceneError::SceneError(const std::string& file_, json::SourcePos pos_, const std::string& message_)
    : std::runtime_error(file_ + ":" + std::to_string(pos_.line) + ":" +
                         std::to_string(pos_.column) + ": " + message_),
      file(file_),
      pos(pos_),
      message(message_) {}

float Scene::evaluateExpression(const Number& number, double timeSeconds) const {
  // NOTE: one scratch list a thread (the flattening evaluates on several).
  thread_local std::vector<double> variables;
  variables.resize(1 + parameters.size());
  variables[0] = timeSeconds;
  for (size_t i = 0; i < parameters.size(); ++i) variables[i + 1] = parameters[i].value;
  return static_cast<float>(expressions[static_cast<size_t>(number.expression)].eval(variables));
}

int Scene::findParameter(const std::string& name) const {
  for (size_t i = 0; i < parameters.size(); ++i)
    if (parameters[i].name == name) return static_cast<int>(i);
  return -1;
}

bool Scene::isAnimated() const {
  for (const expr::Expression& e : expressions)
    if (e.usesVariable(0)) return true;
  for (const Displacement& d : displacements)
    if (d.expression.usesVariable(0)) return true;
  return false;
}

Scene parseScene(const std::string& text, const std::string& fileName) {
  Scene scene;
  scene.file = fileName;
  json::Value top;
  try {
    top = json::parse(text);
  } catch (const json::ParseError& error) {
    throw SceneError(fileName, error.pos, error.message);
  }
  SceneLoader(scene).load(top);
  return scene;
}

Camera parseCamera(const std::string& json, const Camera& base, const std::string& sourceName) {
  Scene scene;
  scene.file = sourceName;
  scene.camera = base;
  json::Value value;
  try {
    value = json::parse(json);
  } catch (const json::ParseError& error) {
    throw SceneError(sourceName, error.pos, error.message);
  }
  SceneLoader(scene).camera(value);
  return scene.camera;
}

Scene loadScene(const std::string& path) {
  if (std::filesystem::is_directory(path))
    throw std::runtime_error("cannot open scene file '" + path + "': it is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open scene file '" + path + "': " + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw std::runtime_error("cannot read scene file '" + path + "'");
  return parseScene(text.str(), path);
}

}  // namespace raymarch::scene
