#version 450 core
// One point sprite per disk: llvmpipe sets up one vertex and one square instead of four
// vertices and two triangles, and the layer is still one draw call. Disks wider than the
// driver's largest point use the quad path (disk.vert) instead.
layout(location = 0) in vec2 centre; // [m]
layout(location = 1) in float radius; // [m]
layout(location = 2) in vec4 colour;

uniform vec4 view;       // x0, y0, 1/(x1-x0), 1/(y1-y0) [m, 1/m]
uniform float px_per_m;  // drawing scale, supersampling included

// flat: one value per disk (see disk_point.frag).
flat out float radius_px;
flat out float size_px;
flat out vec4 disk_colour;

void main()
{
    radius_px = radius * px_per_m;
    // The ramp ends half a pixel outside the rim, so a square of side 2R + 1 holds every
    // pixel centre with coverage (a quad-like 2R + 2 drew 15% more fragments for nothing).
    size_px = 2.0 * radius_px + 1.0;
    gl_PointSize = size_px;
    gl_Position = vec4((centre - view.xy) * view.zw * 2.0 - 1.0, 0.0, 1.0);
    disk_colour = colour;
}
