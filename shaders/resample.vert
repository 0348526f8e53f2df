#version 300 es
// One triangle whose corners (-1,-1), (3,-1), (-1,3) cover the whole viewport,
// generated from gl_VertexID so no vertex buffer is needed; one triangle
// instead of two avoids shading the diagonal seam twice.
void main() {
  vec2 corner = vec2(float((gl_VertexID & 1) << 2) - 1.0, float((gl_VertexID & 2) << 1) - 1.0);
  gl_Position = vec4(corner, 0.0, 1.0);
}
