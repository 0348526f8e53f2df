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
  const int channels = spec.nchannels;
  const std::uint64_t bytes = static_cast<std::uint64_t>(spec.width) * static_cast<std::uint64_t>(spec.height) *
                              static_cast<std::uint64_t>(channels) * sizeof(float);
  STFX_TRY(budget.reserve(bytes, path));
  std::vector<float> pixels(static_cast<std::size_t>(spec.width) * spec.height * channels);
  if (!input->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, pixels.data())) {
    budget.release(bytes);
    return bad_input(path + ": cannot decode the time map (" + input->geterror() + ")");
  }
  GreyMap map;
  map.width = spec.width;
  map.height = spec.height;
  map.values.resize(static_cast<std::size_t>(spec.width) * spec.height);
  for (std::size_t i = 0; i < map.values.size(); ++i) {
    const float* p = pixels.data() + i * static_cast<std::size_t>(channels);
    float v = channels >= 3 ? 0.299f * p[0] + 0.587f * p[1] + 0.114f * p[2] : p[0];
    if (!std::isfinite(v)) v = 0.0f;
    map.values[i] = std::clamp(v, 0.0f, 1.0f);
  }
  budget.release(bytes);
  return map;
}

}  // namespace stfx
