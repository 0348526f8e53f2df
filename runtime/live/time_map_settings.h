// The time-map effect's settings ([scene.time_map], docs/config.md),
// declared by the effect's module; control/config.h composes them.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "core/enum_names.h"

namespace stfx {

enum class MapGenerator { Horizontal, Vertical, Radial, Noise, SlitScan };
inline constexpr std::array<EnumName<MapGenerator>, 5> kMapGenerators{{{MapGenerator::Horizontal, "horizontal"},
                                                                       {MapGenerator::Vertical, "vertical"},
                                                                       {MapGenerator::Radial, "radial"},
                                                                       {MapGenerator::Noise, "noise"},
                                                                       {MapGenerator::SlitScan, "slit-scan"}}};

// Which grey level is the oldest: black (TouchDesigner), white, or 128 = no
// shift (After Effects' Time Displacement).
enum class MapPolarity { BlackOldest, WhiteOldest, GreyNow };
inline constexpr std::array<EnumName<MapPolarity>, 3> kMapPolarities{{{MapPolarity::BlackOldest, "black-oldest"},
                                                                      {MapPolarity::WhiteOldest, "white-oldest"},
                                                                      {MapPolarity::GreyNow, "grey-now"}}};

// A map whose size differs from the frame's: stretched over it, or centred.
enum class MapFit { Stretch, Centre };
inline constexpr std::array<EnumName<MapFit>, 2> kMapFits{{{MapFit::Stretch, "stretch"}, {MapFit::Centre, "centre"}}};

struct TimeMapConfig {
  std::string image;  // a map image (8/16-bit or float); empty: the generator
  // Where the config names the image ("FILE:LINE:COLUMN: scene[0].time_map.image"),
  // for check_config_files(); not a setting (not dumped).
  std::string image_place;
  MapGenerator generator = MapGenerator::Horizontal;
  MapPolarity polarity = MapPolarity::BlackOldest;
  double depth = -1.0;  // frames a full-scale value delays; < 0: the buffer's capacity - 1
  double gain = 1.0;    // delay = gain * mapped + offset, in frames
  double offset = 0.0;
  bool invert = false;
  MapFit fit = MapFit::Stretch;
  int shutter = 1;           // temporal box filter over this many frames, 1..64
  double noise_scale = 0.1;  // noise: feature size as a fraction of the width, 0.001..1
  std::uint32_t seed = 1;    // noise
  int slit_width = 4;        // slit-scan: pixels per one-frame step, 1..4096
};

}  // namespace stfx
