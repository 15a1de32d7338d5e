// Random scenes for performance work (bounding volumes, culling): N primitives of twelve
// closed types with random sizes, rotations and materials, spread over a region that grows
// with N^(1/3) so the density stays the same, grouped spatially into clusters of 8 to 16
// (some a smooth union, the rest a plain union) under a shallow union hierarchy, above a
// checker floor, with a camera that frames them all and one light above.
//
//   std::string text = raymarch::scene::generateScene(/*primitives=*/1000, /*seed=*/7);
//   raymarch::scene::Scene scene = raymarch::scene::parseScene(text, "generated.json");
//   // the same count and seed give the same text, byte for byte
#pragma once

#include <cstdint>
#include <string>

namespace raymarch::scene {

inline constexpr int kGenerateMinPrimitives = 10;
inline constexpr int kGenerateMaxPrimitives = 100000;
// Materials a generated scene names: six for the primitives (two reflective), the floor's.
inline constexpr int kGeneratedMaterials = 7;

// The scene file's text: JSON with a comment header saying how it was made. The floor plane
// is not counted in `primitives`. Throws std::invalid_argument if `primitives` is outside
// kGenerateMinPrimitives to kGenerateMaxPrimitives.
std::string generateScene(int primitives, std::uint64_t seed = 1);

}  // namespace raymarch::scene
