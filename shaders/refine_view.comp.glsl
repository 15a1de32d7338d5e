#version 450 core
// The Refine view (render::DebugView::Refine) over rows [uRowsOrigin.y, uRowsEnd.y) of columns
// [uRowsOrigin.x, uRowsEnd.x): after the frame's passes (the shaded frame's), a pixel that
// adaptive AA's refine pass wrote (alpha uRefinedAlpha = 2) keeps its colour, every other pixel
// turns grey: its luminance (Rec. 709) times 0.4 (render::kRefineViewGrey). Alpha 1 for both.
// NOTE: a frame in bands runs this over each band's decided rows (the renderer's uTestOrigin
// to uTestEnd), so each row once, after the last refine pass that can write it.
layout(local_size_x = 8, local_size_y = 8) in;
layout(rgba32f, binding = 0) uniform image2D uColor;
uniform ivec2 uRowsOrigin;
uniform ivec2 uRowsEnd;

void main() {
  ivec2 pixel = ivec2(gl_GlobalInvocationID.xy) + uRowsOrigin;
  if (pixel.x >= uRowsEnd.x || pixel.y >= uRowsEnd.y) return;
  vec4 c = imageLoad(uColor, pixel);
  vec3 shown = c.a > 1.5 ? c.rgb : vec3(0.4 * dot(c.rgb, vec3(0.2126, 0.7152, 0.0722)));
  imageStore(uColor, pixel, vec4(shown, 1.0));
}
