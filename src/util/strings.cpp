#include "util/strings.h"

#include <algorithm>
#include <cstddef>

namespace raymarch::util {

int levenshtein(std::string_view a, std::string_view b) {
  // Keep the shorter string in the row so the scratch buffer stays small.
  if (a.size() < b.size()) std::swap(a, b);
  std::vector<int> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = static_cast<int>(j);
  for (std::size_t i = 1; i <= a.size(); ++i) {
    int diagonal = row[0];  // row[i-1][j-1]
    row[0] = static_cast<int>(i);
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const int above = row[j];
      const int substitute = diagonal + (a[i - 1] == b[j - 1] ? 0 : 1);
      row[j] = std::min({above + 1, row[j - 1] + 1, substitute});
      diagonal = above;
    }
  }
  return row[b.size()];
}

namespace {

// Levenshtein plus adjacent transpositions at cost 1 (optimal string alignment); used only to
// break ties, because a swapped pair ("tua" for "tau") is a likelier typo than two edits.
int transpositionDistance(std::string_view a, std::string_view b) {
  const std::size_t w = b.size() + 1;
  std::vector<int> d((a.size() + 1) * w);
  for (std::size_t i = 0; i <= a.size(); ++i) d[i * w] = static_cast<int>(i);
  for (std::size_t j = 0; j <= b.size(); ++j) d[j] = static_cast<int>(j);
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const int cost = a[i - 1] == b[j - 1] ? 0 : 1;
      int best = std::min({d[(i - 1) * w + j] + 1, d[i * w + j - 1] + 1,
                           d[(i - 1) * w + j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        best = std::min(best, d[(i - 2) * w + j - 2] + 1);
      }
      d[i * w + j] = best;
    }
  }
  return d[a.size() * w + b.size()];
}

}  // namespace

std::string nearestName(std::string_view name, const std::vector<std::string>& candidates,
                        int maxDistance) {
  const std::string* best = nullptr;
  int bestDistance = 0;
  int bestTieBreak = 0;
  for (const std::string& candidate : candidates) {
    const int d = levenshtein(name, candidate);
    const int longer = static_cast<int>(std::max(name.size(), candidate.size()));
    if (d > maxDistance || d >= longer) continue;
    if (best != nullptr && d > bestDistance) continue;
    const int tieBreak = transpositionDistance(name, candidate);
    if (best == nullptr || d < bestDistance || tieBreak < bestTieBreak) {
      best = &candidate;
      bestDistance = d;
      bestTieBreak = tieBreak;
    }
  }
  return best ? *best : std::string();
}

}  // namespace raymarch::util
