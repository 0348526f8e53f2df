#include "stv/frame.h"

namespace stfx {

std::string to_string(ColourModel model) {
  switch (model) {
    case ColourModel::Grey:
      return "grey";
    case ColourModel::GreyAlpha:
      return "grey+alpha";
    case ColourModel::Rgb:
      return "RGB";
    case ColourModel::Rgba:
      return "RGBA";
    case ColourModel::Yuv420:
      return "YUV 4:2:0";
  }
  return "?";
}

int channels_of(ColourModel model) {
  switch (model) {
    case ColourModel::Grey:
      return 1;
    case ColourModel::GreyAlpha:
      return 2;
    case ColourModel::Rgb:
      return 3;
    case ColourModel::Rgba:
      return 4;
    case ColourModel::Yuv420:
      return 1;
  }
  return 1;
}

ColourModel model_for_channels(int channels) {
  switch (channels) {
    case 1:
      return ColourModel::Grey;
    case 2:
      return ColourModel::GreyAlpha;
    case 3:
      return ColourModel::Rgb;
    default:
      return ColourModel::Rgba;
  }
}

PlaneLayout FrameFormat::plane(int index) const {
  if (model == ColourModel::Yuv420 && index > 0) return {(width + 1) / 2, (height + 1) / 2, 1};
  return {width, height, channels_of(model)};
}

int FrameFormat::channels() const {
  return channels_of(model);
}

std::size_t FrameFormat::frame_bytes() const {
  std::size_t total = 0;
  for (int i = 0; i < plane_count(); ++i) total += plane(i).bytes();
  return total;
}

void Frame::allocate(const FrameFormat& new_format) {
  format = new_format;
  for (int i = 0; i < 3; ++i) {
    if (i < format.plane_count()) {
      planes[static_cast<std::size_t>(i)].allocate(format.plane(i));
    } else {
      planes[static_cast<std::size_t>(i)] = Image{};
    }
  }
}

}  // namespace stfx
