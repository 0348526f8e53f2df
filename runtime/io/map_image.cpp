#include "io/map_image.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>

#include "io/readers_writers.h"

namespace stfx {

Result<GreyMap> load_map_image(const std::string& path, MemoryBudget& budget) {
  auto input = OIIO::ImageInput::open(path);
  if (!input) return bad_input(path + ": cannot read the time map (" + OIIO::geterror() + ")");
  const OIIO::ImageSpec& spec = input->spec();
  STFX_TRY(io::validate_frame_size(path, spec.width, spec.height));
  // Only the channels the luma needs, a strip of rows at a time: the map's
  // one float per pixel is all that is held at full size.
  const int channels = std::min(spec.nchannels, 3);
  const int strip_rows = std::min(spec.height, 64);
  const std::size_t width = static_cast<std::size_t>(spec.width);
  const std::size_t strip_values = width * static_cast<std::size_t>(strip_rows) * static_cast<std::size_t>(channels);
  const std::uint64_t bytes = (static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(spec.height) +
                               static_cast<std::uint64_t>(strip_values)) *
                              sizeof(float);
  STFX_TRY(budget.reserve(bytes, path));
  GreyMap map;
  map.width = spec.width;
  map.height = spec.height;
  map.values.resize(width * static_cast<std::size_t>(spec.height));
  std::vector<float> strip(strip_values);
  for (int y0 = 0; y0 < spec.height; y0 += strip_rows) {
    const int y1 = std::min(y0 + strip_rows, spec.height);
    if (!input->read_scanlines(0, 0, y0, y1, 0, 0, channels, OIIO::TypeDesc::FLOAT, strip.data())) {
      budget.release(bytes);
      return bad_input(path + ": cannot decode the time map (" + input->geterror() + ")");
    }
    float* row_values = map.values.data() + static_cast<std::size_t>(y0) * width;
    const std::size_t count = width * static_cast<std::size_t>(y1 - y0);
    for (std::size_t i = 0; i < count; ++i) {
      const float* p = strip.data() + i * static_cast<std::size_t>(channels);
      float v = channels >= 3 ? 0.299f * p[0] + 0.587f * p[1] + 0.114f * p[2] : p[0];
      if (!std::isfinite(v)) v = 0.0f;
      row_values[i] = std::clamp(v, 0.0f, 1.0f);
    }
  }
  budget.release(bytes);
  return map;
}

}  // namespace stfx
