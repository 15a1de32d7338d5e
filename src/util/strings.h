/*
 * String helpers shared by the scene loader, mainly for "did you mean ...?" diagnostics.
 *
 *   std::vector<std::string> kinds = {"sphere", "box", "torus"};
 *   std::string hint = raymarch::util::nearestName("sphre", kinds);  // "sphere"
 *   int d = raymarch::util::levenshtein("kitten", "sitting");        // 3
 */
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace raymarch::util {

// Edit distance (insertions, deletions, substitutions), counted in bytes, case-sensitive.
int levenshtein(std::string_view a, std::string_view b);

// The candidate closest to `name` with distance <= maxDistance, or "" if there is none.
// Ties go to the one closer when a swap of adjacent letters counts as one edit ("tua" -> "tau"),
// then to the earliest. A candidate sharing nothing with `name` (distance equal to the longer
// length, e.g. "x" vs "t") is never suggested, since such a hint only confuses.
std::string nearestName(std::string_view name, const std::vector<std::string>& candidates,
                        int maxDistance = 2);

}  // namespace raymarch::util
