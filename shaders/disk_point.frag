#version 450 core
// flat: the values are the disk's own, so llvmpipe evaluates no interpolation plane per
// 4x4 block for them.
flat in float radius_px;
flat in float size_px;
flat in vec4 disk_colour;
out vec4 frag;

void main()
{
    // gl_PointCoord spans the sprite 0..1 whichever way up; a disk is symmetric, so only the
    // distance from the centre matters.
    vec2 offset_px = (gl_PointCoord - 0.5) * size_px;
    // The same ramp as disk.frag: one pixel wide, centred on the exact rim, so the summed
    // coverage equals pi R^2.
    float coverage = clamp(radius_px - length(offset_px) + 0.5, 0.0, 1.0);
    // No discard outside the rim: alpha 0 blends to the destination unchanged, and without
    // the kill mask the blend stage is shorter (about 1 CPU ms a frame less on llvmpipe).
    frag = vec4(disk_colour.rgb, disk_colour.a * coverage);
}
