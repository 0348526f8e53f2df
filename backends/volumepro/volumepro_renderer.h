// The VolumePro-style renderer: the Renderer interface on the board model
// (board.h). The STV lives in the board's memory (a new frame updates one
// slice); volume views map the ViewSettings onto the board (the transfer
// function and thresholds become an 8- or 12-bit classification table, iso
// an opaque table with Phong shading, MIP / MinIP the board's extremum
// modes) and render by shear-warp; planes are resampled from the resident
// voxels with the CPU resampler's code, so their semantics are exactly those
// of the software renderer (the thin-slab limit of the board's cut plane;
// at the board's resolution when the volume was downsampled to fit).
// Per-pixel delays (time maps, Liquid Time) are not a board feature: they
// are sampled from the resident voxels with the software renderer's delay
// loop (live/delay_sampler.h), refused when the board holds the volume
// downsampled.
#pragma once

#include <memory>
#include <string_view>

#include "core/result.h"
#include "render/renderer.h"
#include "volumepro/board.h"

namespace stfx {

std::unique_ptr<Renderer> make_volumepro_renderer(const volumepro::BoardConfig& config = {});
// `options`: the part after '?' of "volumepro?capacity=256x256x256&downsample=1".
Result<std::unique_ptr<Renderer>> open_volumepro_renderer(std::string_view options);

namespace volumepro {

// The classification a view asks for (composite, iso), with a table of
// `lut_bits` bits.
Classification classification_for(const ViewSettings& settings, int channels, int lut_bits);

}  // namespace volumepro

}  // namespace stfx
