#version 300 es
#extension GL_OES_EGL_image_external_essl3 : require
// A camera frame imported as DMABUF (EGL_EXT_image_dma_buf_import) into one
// layer of the ring (the framebuffer's attachment): the GPU's twin of
// GlesRenderer::push(), with no CPU copy. The driver converts YUV to RGB when
// sampling the external image (BT.601, narrow range: the hints the importer
// passes, as libswscale's default on the copy path). Each output pixel reads
// its own texel at its centre with nearest filtering, so RGB frames arrive
// exactly; the ring stores bytes (RGBA8UI), alpha 255 as push() writes it.
precision highp float;

uniform samplerExternalOES u_frame;
uniform vec2 u_size;  // the frame's width and height
uniform int u_grey;   // 1: an R8 image (GREY camera), its one channel is the grey level

out uvec4 o_texel;

void main() {
  vec4 colour = texture(u_frame, gl_FragCoord.xy / u_size);
  vec3 rgb = u_grey == 1 ? colour.rrr : colour.rgb;
  o_texel = uvec4(uvec3(clamp(rgb, 0.0, 1.0) * 255.0 + 0.5), 255u);
}
