#version 450 core
// Shows the compute shader's image (already gamma-encoded) on the full-screen quad.
layout(location = 0) in vec2 vUv;
layout(location = 0) out vec4 fragColor;
layout(binding = 0) uniform sampler2D uImage;

void main() { fragColor = vec4(texture(uImage, vUv).rgb, 1.0); }
