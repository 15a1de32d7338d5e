#include "render/settings.h"

#include <algorithm>

namespace raymarch::render {

const char* debugViewName(DebugView view) {
  switch (view) {
    case DebugView::Shaded: return "shaded";
    case DebugView::Normals: return "normals";
    case DebugView::Depth: return "depth";
    case DebugView::Steps: return "steps";
    case DebugView::ObjectId: return "object-id";
    case DebugView::Shadow: return "shadow";
    case DebugView::Cost: return "cost";
    case DebugView::Refine: return "refine";
  }
  return "shaded";
}

std::optional<DebugView> parseDebugView(std::string_view name) {
  for (DebugView view : kDebugViews)
    if (name == debugViewName(view)) return view;
  return std::nullopt;
}

int heatmapFullScale(const RenderSettings& settings, DebugView view) {
  const int steps =
      std::max(1, settings.heatmapMaxSteps > 0 ? settings.heatmapMaxSteps : settings.maxSteps);
  if (view == DebugView::Steps) return steps;
  if (view == DebugView::Cost) return steps * kCostEvaluationsPerStep;
  return 0;
}

glm::vec3 refineViewGrey(glm::vec3 shaded) {
  return glm::vec3(kRefineViewGrey * glm::dot(shaded, glm::vec3(0.2126f, 0.7152f, 0.0722f)));
}

glm::vec3 heatmapColor(float x) {
  static constexpr glm::vec3 kStops[5] = {{0, 0, 1}, {0, 1, 1}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}};
  // NOTE: written so that NaN gives the first stop, not an undefined float-to-int conversion.
  const float position = !(x > 0.0f) ? 0.0f : std::min(x, 1.0f) * 4.0f;
  const int segment = std::min(static_cast<int>(position), 3);
  return glm::mix(kStops[segment], kStops[segment + 1], position - static_cast<float>(segment));
}

glm::vec3 objectIdColor(std::uint32_t nodeIndex) {
  // lowbias32 (Chris Wellons): consecutive indices get unrelated colours.
  std::uint32_t h = nodeIndex;
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  h *= 0x846ca68bu;
  h ^= h >> 16;
  const glm::vec3 bytes(static_cast<float>(h & 0xffu), static_cast<float>((h >> 8) & 0xffu),
                        static_cast<float>((h >> 16) & 0xffu));
  return 0.25f + 0.75f * bytes / 255.0f;
}

}  // namespace raymarch::render
