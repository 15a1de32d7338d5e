// The viewer's ImGui panel and help overlay.
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "scene/camera_io.h"
#include "viewer/viewer_state.h"

namespace raymarch::viewer {
namespace {

struct KeyHelp {
  const char* keys;
  const char* action;
};

// NOTE: the README's controls table mirrors this list.
constexpr KeyHelp kKeys[] = {
    {"W A S D", "fly forward / left / back / right (fly mode)"},
    {"right mouse (hold)", "look around (fly mode; the cursor is captured while held)"},
    {"left drag", "orbit the target (orbit mode)"},
    {"scroll", "zoom toward the target (orbit mode)"},
    {"double-click", "make the surface under the cursor the orbit target"},
    {"O", "switch fly / orbit camera"},
    {"UP / DOWN", "reflection bounces +1 / -1"},
    {"F1", "supersampling on / off"},
    {"Space", "pause / resume time"},
    {"Tab", "show / hide the panel"},
    {"F12", "screenshot of the current frame (PNG in the working directory)"},
    {"H", "this help"},
    {"ESC", "quit"},
};

float averageOf(const std::deque<float>& values) {
  if (values.empty()) return 0.0f;
  double sum = 0.0;
  for (float v : values) sum += v;
  return static_cast<float>(sum / values.size());
}

void plotHistory(const char* label, const std::deque<float>& history) {
  std::vector<float> values(history.begin(), history.end());
  const float maxValue = values.empty() ? 1.0f : *std::max_element(values.begin(), values.end());
  char overlay[64];
  std::snprintf(overlay, sizeof overlay, "avg %.2f ms, max %.2f", averageOf(history), maxValue);
  ImGui::PlotLines(label, values.data(), static_cast<int>(values.size()), 0, overlay, 0.0f,
                   std::max(maxValue * 1.1f, 1e-3f), ImVec2(0, 50));
}

// The colour key of the current debug view, drawn under the view selector.
void drawLegend(const render::RenderSettings& settings) {
  using render::DebugView;
  switch (settings.view) {
    case DebugView::Shaded: return;
    case DebugView::Normals: ImGui::TextDisabled("rgb = world normal * 0.5 + 0.5; sky black"); return;
    case DebugView::Depth: ImGui::TextDisabled("white at t=0 to black at max distance (log); sky black"); return;
    case DebugView::ObjectId: ImGui::TextDisabled("one colour per primitive; sky black"); return;
    case DebugView::Shadow: ImGui::TextDisabled("first light's shadow factor: white lit, dark umbra"); return;
    case DebugView::Refine: ImGui::TextDisabled("in colour: pixels adaptive AA gave the 2x2 grid; grey: one ray"); return;
    case DebugView::Steps:
    case DebugView::Cost: break;
  }
  const int fullScale = render::heatmapFullScale(settings, settings.view);
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const ImVec2 start = ImGui::GetCursorScreenPos();
  const float width = ImGui::GetContentRegionAvail().x, height = ImGui::GetTextLineHeight();
  constexpr int kSegments = 32;
  for (int i = 0; i < kSegments; ++i) {
    const glm::vec3 a = render::heatmapColor(static_cast<float>(i) / kSegments);
    const glm::vec3 b = render::heatmapColor(static_cast<float>(i + 1) / kSegments);
    const float x0 = start.x + width * i / kSegments, x1 = start.x + width * (i + 1) / kSegments;
    draw->AddRectFilledMultiColor(ImVec2(x0, start.y), ImVec2(x1, start.y + height),
                                  ImColor(a.r, a.g, a.b), ImColor(b.r, b.g, b.b),
                                  ImColor(b.r, b.g, b.b), ImColor(a.r, a.g, a.b));
  }
  ImGui::Dummy(ImVec2(width, height));
  const char* unit = settings.view == DebugView::Steps ? "steps per camera ray" : "SDF evaluations per pixel";
  ImGui::Text("0");
  ImGui::SameLine(width * 0.5f - 20.0f);
  ImGui::Text("%d", fullScale / 2);
  ImGui::SameLine(std::max(width - 40.0f, 0.0f));
  ImGui::Text("%d", fullScale);
  ImGui::TextDisabled("%s (red: %d or more)", unit, fullScale);
}

}  // namespace

bool Viewer::State::writeCameraToScene() {
  try {
    std::ifstream in(scenePath, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    const std::string edited = scene::replaceCamera(text.str(), scenePath, camera());
    const std::string temp = scenePath + ".tmp-camera";
    {
      std::ofstream out(temp, std::ios::binary);
      out << edited;
      if (!out) throw std::runtime_error("cannot write " + temp);
    }
    std::filesystem::rename(temp, scenePath);
    statusLine = "camera written to " + scenePath;
    return true;
  } catch (const std::exception& e) {
    statusLine = std::string("camera not written: ") + e.what();
    return false;
  }
}

void Viewer::State::drawHelp() {
  ImGui::SetNextWindowPos(ImVec2(ImGui::GetIO().DisplaySize.x * 0.5f, ImGui::GetIO().DisplaySize.y * 0.5f),
                          ImGuiCond_Always, ImVec2(0.5f, 0.5f));
  ImGui::Begin("Keys (H to close)", &showHelp, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoCollapse);
  if (ImGui::BeginTable("keys", 2, ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerV)) {
    for (const KeyHelp& k : kKeys) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(k.keys);
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(k.action);
    }
    ImGui::EndTable();
  }
  ImGui::End();
}

void Viewer::State::drawPanel() {
  ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(360, 0), ImGuiCond_FirstUseEver);
  ImGui::Begin("raymarch");
  ImGui::TextUnformatted(scenePath.c_str());
  if (!error.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.35f, 0.3f, 1.0f));
    ImGui::TextWrapped("%s", error.c_str());
    ImGui::TextUnformatted("(still showing the last good scene)");
    ImGui::PopStyleColor();
  }
  if (!statusLine.empty()) ImGui::TextWrapped("%s", statusLine.c_str());
  ImGui::Text("%s", context->info().renderer.c_str());

  if (ImGui::CollapsingHeader("Performance", ImGuiTreeNodeFlags_DefaultOpen)) {
    plotHistory("GPU ms", gpuMs);
    plotHistory("CPU ms", cpuMs);
    ImGui::Text("%dx%d compute image", renderer->width(), renderer->height());
    ImGui::Text("steps / pixel %.1f, SDF evaluations / pixel %.1f", stats.meanStepsPerPixel,
                stats.meanEvaluationsPerPixel);
    ImGui::Text("primitive evaluations / pixel %.1f", stats.meanPrimitivesPerPixel);
    // NOTE: llvmpipe's timer queries skip compute dispatches (about 0 ms): shown where they read.
    if (passes.conePrePass + passes.image + passes.refine > 0.001)
      ImGui::Text("GPU ms: cone pre-pass %.2f, image %.2f (camera pass %.2f), refine %.2f (list %.2f)",
                  passes.conePrePass, passes.image, passes.camera, passes.refine, passes.refineList);
  }

  render::RenderSettings& r = settings;
  if (ImGui::CollapsingHeader("Render", ImGuiTreeNodeFlags_DefaultOpen)) {
    ImGui::SliderFloat("resolution scale", &options.resolutionScale, 0.1f, 2.0f, "%.2f");
    int view = static_cast<int>(r.view);
    std::string names;
    for (render::DebugView v : render::kDebugViews) names += std::string(render::debugViewName(v)) + '\0';
    if (ImGui::Combo("view", &view, names.c_str())) r.view = static_cast<render::DebugView>(view);
    if (r.view == render::DebugView::Steps || r.view == render::DebugView::Cost) {
      // The heat maps' red, in steps (0: the scene's maxSteps).
      int red = render::heatmapFullScale(r, render::DebugView::Steps);
      if (ImGui::SliderInt("red at steps", &red, 1, std::max(r.maxSteps, 1), "%d", ImGuiSliderFlags_Logarithmic))
        r.heatmapMaxSteps = red;
    }
    drawLegend(r);
    ImGui::Checkbox("2x2 supersampling", &r.supersample);
    ImGui::SameLine();
    ImGui::Checkbox("vsync", &options.vsync);
    // Accelerated: guards, cone start, edge-adaptive AA, and the opt-in tile culling (each
    // can be switched alone under "parts", to see what it does in the steps and cost views);
    // naive: the whole tree at every step.
    bool accelerated = renderer->accelerated();
    if (ImGui::Checkbox("accelerated (off: naive)", &accelerated)) {
      renderer->setAccelerated(accelerated);
      uploadNeeded = true;  // the guards are part of the uploaded records
    }
    if (ImGui::TreeNode("parts")) {
      render::Acceleration parts = renderer->acceleration();
      bool changed = ImGui::Checkbox("guards and BVH", &parts.guards);
      const bool guardsChanged = changed;
      changed |= ImGui::Checkbox("cone start", &parts.coneStart);
      changed |= ImGui::Checkbox("tile culling (needs guards; opt-in)", &parts.tileCulling);
      changed |= ImGui::Checkbox("adaptive AA", &parts.adaptiveAA);
      changed |= ImGui::Checkbox("umbra exit (soft shadows)", &parts.umbraExit);
      // The queues cost time on a GPU and are off there (RAYMARCH_BOUNCE_QUEUE=on, RAYMARCH_PIXEL_QUEUE=on).
      ImGui::BeginDisabled(!renderer->bounceQueueAvailable());
      changed |= ImGui::Checkbox(renderer->bounceQueueAvailable() ? "bounce queue (reflections in a pass of their own)"
                                                                  : "bounce queue (off on a GPU: RAYMARCH_BOUNCE_QUEUE=on)",
                                 &parts.bounceQueue);
      ImGui::EndDisabled();
      ImGui::BeginDisabled(!renderer->pixelQueueAvailable());
      changed |= ImGui::Checkbox(renderer->pixelQueueAvailable() ? "pixel queue (the next pixel as soon as a chain ends)"
                                                                 : "pixel queue (off on a GPU: RAYMARCH_PIXEL_QUEUE=on)",
                                 &parts.pixelQueue);
      ImGui::EndDisabled();
      changed |= ImGui::Checkbox("plane march (a ground plane's steps in closed form)", &parts.planeMarch);
      // On a GPU the light exit is left out where the walk's records are in the uniform block
      // (render::DriverDefaults::lightExitWithBlock; RAYMARCH_LIGHT_EXIT=on takes it there too).
      const bool exitLeftOut = renderer->walkRecordsUniform() && !renderer->lightExitWithBlock();
      ImGui::BeginDisabled(exitLeftOut);
      changed |= ImGui::Checkbox(exitLeftOut ? "light exit (off for this small scene on a GPU: RAYMARCH_LIGHT_EXIT=on)"
                                             : "light exit (a shadow ray ends once nothing is near its way)",
                                 &parts.lightExit);
      ImGui::EndDisabled();
      changed |= ImGui::Checkbox("footprint hit (a hit within its share of the pixel)", &parts.footprintHit);
      changed |= ImGui::Checkbox("source skip (a reflection marches without the convex shape it leaves)", &parts.sourceSkip);
      // Where the pixel queue runs (llvmpipe's default) the camera pass does not.
      changed |= ImGui::Checkbox("camera pass (camera rays marched in a pass of their own)", &parts.cameraPass);
      const bool walkChanged = ImGui::Checkbox("compiled walk (small scenes)", &parts.compiledWalk);
      changed |= walkChanged;
      bool gridChanged = ImGui::Checkbox("members' grid (the default's sizes)", &parts.gridLarge);
      gridChanged |= ImGui::Checkbox("members' grid (any size)", &parts.grid);
      changed |= gridChanged;
      if (changed) renderer->setAcceleration(parts);
      uploadNeeded = uploadNeeded || guardsChanged || walkChanged || gridChanged;
      // What the scene's upload took: which walk, and whether the plane march has a plane.
      const char* walk = renderer->walkCompiled() ? "compiled walk" : (renderer->grid().usable() ? "members' grid" : "tree walk");
      ImGui::TextDisabled("this scene: %s, %s", walk, renderer->groundPlane().found ? "a ground plane" : "no ground plane");
      ImGui::TreePop();
    }
    ImGui::SliderInt("bounces", &r.bounces, 0, render::kMaxBounces);
    int shadows = r.shadows == render::ShadowMode::Soft ? 0 : 1;
    if (ImGui::Combo("shadows", &shadows, "soft\0hard\0")) r.shadows = shadows == 0 ? render::ShadowMode::Soft : render::ShadowMode::Hard;
    ImGui::SliderFloat("shadow k", &r.shadowK, 1.0f, 128.0f, "%.1f", ImGuiSliderFlags_Logarithmic);
    ImGui::SliderFloat("umbra", &r.umbra, 0.0f, 1.0f);
    if (ImGui::TreeNode("step limits and epsilons")) {
    ImGui::SliderInt("max steps", &r.maxSteps, 16, 4096, "%d", ImGuiSliderFlags_Logarithmic);
    ImGui::SliderFloat("max distance", &r.maxDistance, 1.0f, 5000.0f, "%.0f", ImGuiSliderFlags_Logarithmic);
    ImGui::SliderInt("reflection steps", &r.reflectionMaxSteps, 16, 4096, "%d", ImGuiSliderFlags_Logarithmic);
    ImGui::SliderFloat("reflection distance", &r.reflectionMaxDistance, 1.0f, 5000.0f, "%.0f", ImGuiSliderFlags_Logarithmic);
    ImGui::SliderInt("shadow steps", &r.shadowMaxSteps, 1, 1024, "%d", ImGuiSliderFlags_Logarithmic);
    ImGui::SliderFloat("hit epsilon", &r.hitEpsilon, 1e-7f, 1e-2f, "%.1e", ImGuiSliderFlags_Logarithmic);
    ImGui::SliderFloat("hit footprint (share of a sample)", &r.hitFootprint, 0.0f, 2.0f, "%.2f");
    ImGui::SliderFloat("normal epsilon", &r.normalEpsilon, 1e-5f, 1e-1f, "%.1e", ImGuiSliderFlags_Logarithmic);
      ImGui::TreePop();
    }
    if (ImGui::Button("reset to the scene's settings")) r = scene.settings;
  }

  if (ImGui::CollapsingHeader("Time")) {
    ImGui::Checkbox("paused (Space)", &paused);
    float t = static_cast<float>(timeSeconds);
    if (ImGui::SliderFloat("t", &t, 0.0f, 60.0f, "%.2f s")) {
      timeSeconds = t;
      uploadNeeded = true;
    }
  }

  if (ImGui::CollapsingHeader("Camera", ImGuiTreeNodeFlags_DefaultOpen)) {
    int m = mode == CameraMode::Fly ? 0 : 1;
    ImGui::RadioButton("fly", &m, 0);
    ImGui::SameLine();
    ImGui::RadioButton("orbit (O)", &m, 1);
    const CameraMode wanted = m == 0 ? CameraMode::Fly : CameraMode::Orbit;
    if (wanted != mode) {
      const scene::Camera c = camera();
      mode = wanted;
      setCamera(c);
    }
    scene::Camera c = camera();
    bool changed = ImGui::DragFloat3("position", &c.position.x, 0.1f);
    float fovDegrees = glm::degrees(2.0f * std::atan(1.0f / c.focalLength));
    if (ImGui::SliderFloat("field of view", &fovDegrees, 10.0f, 150.0f, "%.1f deg")) {
      c.focalLength = 1.0f / std::tan(glm::radians(fovDegrees) * 0.5f);
      changed = true;
    }
    if (mode == CameraMode::Fly) {
      float angles[2] = {fly.yawDegrees(), fly.pitchDegrees()};
      if (ImGui::DragFloat2("yaw, pitch", angles, 0.5f, -360.0f, 360.0f, "%.1f deg"))
        fly.setAngles(angles[0], angles[1]);
      ImGui::SliderFloat("speed", &fly.speedUnitsPerSecond, 0.1f, 200.0f, "%.1f units/s", ImGuiSliderFlags_Logarithmic);
    } else {
      glm::vec3 target = orbit.target();
      ImGui::Text("distance %.2f", orbit.distance());
      if (ImGui::DragFloat3("target", &target.x, 0.1f)) orbit.setTarget(target);
    }
    if (changed) {
      const float speed = fly.speedUnitsPerSecond;
      const glm::vec3 target = orbit.target();
      setCamera(c);
      fly.speedUnitsPerSecond = speed;
      if (mode == CameraMode::Orbit) orbit.setTarget(target);
    }
    if (ImGui::Button("copy as JSON")) {
      ImGui::SetClipboardText(scene::cameraToJson(camera()).c_str());
      statusLine = "camera copied to the clipboard";
    }
    ImGui::SameLine();
    if (ImGui::Button("write into scene file")) writeCameraToScene();
    ImGui::SameLine();
    if (ImGui::Button("reset")) setCamera(scene.camera);
  }

  if (!scene.lights.empty() && ImGui::CollapsingHeader("Lights")) {
    for (size_t i = 0; i < scene.lights.size(); ++i) {
      scene::PointLight& l = scene.lights[i];
      ImGui::PushID(static_cast<int>(i));
      if (l.directional) {
        ImGui::Text("directional light %zu", i);
        if (ImGui::SliderFloat3("direction", &l.direction.x, -1.0f, 1.0f) && glm::length(l.direction) > 1e-3f) {
          l.direction = glm::normalize(l.direction);
          uploadNeeded = true;
        }
      } else {
        ImGui::Text("point light %zu", i);
        uploadNeeded |= ImGui::DragFloat3("position", &l.position.x, 0.1f);
      }
      uploadNeeded |= ImGui::ColorEdit3("colour", &l.color.x);
      uploadNeeded |= ImGui::SliderFloat("intensity", &l.intensity, 0.0f, 10.0f);
      uploadNeeded |= ImGui::SliderFloat("diffuse", &l.diffuse, 0.0f, 4.0f);
      uploadNeeded |= ImGui::SliderFloat("specular", &l.specular, 0.0f, 4.0f);
      uploadNeeded |= ImGui::SliderFloat("shininess", &l.shininess, 1.0f, 256.0f, "%.0f", ImGuiSliderFlags_Logarithmic);
      uploadNeeded |= ImGui::ColorEdit3("ambient", &l.ambient.x);
      ImGui::PopID();
    }
  }

  if (ImGui::CollapsingHeader("Parameters", ImGuiTreeNodeFlags_DefaultOpen)) {
    if (scene.parameters.empty()) ImGui::TextDisabled("the scene declares no \"parameters\"");
    for (scene::Parameter& p : scene.parameters) {
      // A slider only re-uploads the scene's buffers; the shader is never recompiled.
      uploadNeeded |= ImGui::SliderFloat(p.name.c_str(), &p.value, p.minimum, p.maximum);
      if (ImGui::IsItemClicked(ImGuiMouseButton_Right)) {
        p.value = p.defaultValue;
        uploadNeeded = true;
      }
    }
  }

  if (ImGui::CollapsingHeader("Output")) {
    if (ImGui::Button("screenshot (F12)")) takeScreenshot();
    ImGui::InputInt2("still size", stillSize);
    ImGui::Checkbox("still supersampling", &stillSupersample);
    if (!still) {
      if (ImGui::Button("render still")) startStill();
    } else {
      ImGui::ProgressBar(still->progress());
      if (ImGui::Button("cancel still")) {
        still.reset();
        statusLine = "still cancelled";
      }
    }
  }
  ImGui::Separator();
  ImGui::TextDisabled("H: keys   Tab: hide panel   ESC: quit");
  ImGui::End();
}

}  // namespace raymarch::viewer
