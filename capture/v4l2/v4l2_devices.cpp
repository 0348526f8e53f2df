// `stfx devices` for V4L2: every /dev/video* node, its capabilities, formats,
// frame sizes and rates, asked of the driver the way the source asks.
#include <fcntl.h>
#include <linux/videodev2.h>

#include <cerrno>
#include <cstring>

#include "spec_params.h"
#include "v4l2/v4l2_source.h"

namespace stfx::capture {

namespace {

std::string text_of(const std::uint8_t* bytes, std::size_t size) {
  const auto* chars = reinterpret_cast<const char*>(bytes);  // NOLINT: the kernel's u8 arrays of text
  return std::string(chars, strnlen(chars, size));
}

std::vector<double> rates_of(v4l2::DeviceLayer& layer, int fd, std::uint32_t fourcc, int width, int height,
                             std::string& range) {
  std::vector<double> rates;
  for (std::uint32_t index = 0; index < 32; ++index) {
    v4l2_frmivalenum interval{};
    interval.index = index;
    interval.pixel_format = fourcc;
    interval.width = static_cast<std::uint32_t>(width);
    interval.height = static_cast<std::uint32_t>(height);
    if (layer.ioctl(fd, VIDIOC_ENUM_FRAMEINTERVALS, &interval) != 0) break;
    if (interval.type == V4L2_FRMIVAL_TYPE_DISCRETE) {
      if (interval.discrete.numerator != 0)
        rates.push_back(static_cast<double>(interval.discrete.denominator) / interval.discrete.numerator);
    } else {
      const auto& s = interval.stepwise;
      if (s.min.numerator != 0 && s.max.numerator != 0) {
        range = rate_text(static_cast<double>(s.max.denominator) / s.max.numerator) + ".." +
                rate_text(static_cast<double>(s.min.denominator) / s.min.numerator) + " fps";
      }
      break;
    }
  }
  return rates;
}

}  // namespace

std::vector<V4l2DeviceInfo> list_v4l2_devices(v4l2::DeviceLayer& layer) {
  std::vector<V4l2DeviceInfo> devices;
  for (const std::string& path : layer.nodes()) {
    V4l2DeviceInfo device;
    device.path = path;
    const int fd = layer.open(path, O_RDWR | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
      device.problem = "cannot open: " + v4l2::errno_text(errno);
      devices.push_back(std::move(device));
      continue;
    }
    v4l2_capability caps{};
    if (layer.ioctl(fd, VIDIOC_QUERYCAP, &caps) != 0) {
      device.problem = "VIDIOC_QUERYCAP: " + v4l2::errno_text(errno);
      layer.close(fd);
      devices.push_back(std::move(device));
      continue;
    }
    device.card = text_of(caps.card, sizeof caps.card);
    device.driver = text_of(caps.driver, sizeof caps.driver);
    device.bus = text_of(caps.bus_info, sizeof caps.bus_info);
    const std::uint32_t device_caps =
        (caps.capabilities & V4L2_CAP_DEVICE_CAPS) != 0 ? caps.device_caps : caps.capabilities;
    device.capture = (device_caps & V4L2_CAP_VIDEO_CAPTURE) != 0 && (device_caps & V4L2_CAP_STREAMING) != 0;
    if (!device.capture) {
      if ((device_caps & V4L2_CAP_META_CAPTURE) != 0) {
        device.problem = "a metadata node, not a picture";
      } else if ((device_caps & V4L2_CAP_VIDEO_CAPTURE_MPLANE) != 0) {
        device.problem = "multi-planar capture (not taken by v4l2:)";
      } else {
        device.problem = "not a streaming video capture device";
      }
      layer.close(fd);
      devices.push_back(std::move(device));
      continue;
    }
    for (std::uint32_t index = 0; index < 64; ++index) {
      v4l2_fmtdesc desc{};
      desc.index = index;
      desc.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      if (layer.ioctl(fd, VIDIOC_ENUM_FMT, &desc) != 0) break;
      V4l2FormatInfo format;
      format.fourcc = desc.pixelformat;
      format.description = text_of(desc.description, sizeof desc.description);
      format.supported = pixel_code_of_v4l2(desc.pixelformat).has_value();
      for (std::uint32_t size_index = 0; size_index < 64; ++size_index) {
        v4l2_frmsizeenum sizes{};
        sizes.index = size_index;
        sizes.pixel_format = desc.pixelformat;
        if (layer.ioctl(fd, VIDIOC_ENUM_FRAMESIZES, &sizes) != 0) break;
        V4l2FrameSize size;
        if (sizes.type == V4L2_FRMSIZE_TYPE_DISCRETE) {
          size.width = static_cast<int>(sizes.discrete.width);
          size.height = static_cast<int>(sizes.discrete.height);
          size.rates = rates_of(layer, fd, desc.pixelformat, size.width, size.height, size.range);
          format.sizes.push_back(std::move(size));
        } else {
          const auto& s = sizes.stepwise;
          size.width = static_cast<int>(s.max_width);
          size.height = static_cast<int>(s.max_height);
          size.range = std::to_string(s.min_width) + "x" + std::to_string(s.min_height) + ".." +
                       std::to_string(s.max_width) + "x" + std::to_string(s.max_height) + " step " +
                       std::to_string(s.step_width) + "x" + std::to_string(s.step_height);
          format.sizes.push_back(std::move(size));
          break;
        }
      }
      device.formats.push_back(std::move(format));
    }
    layer.close(fd);
    devices.push_back(std::move(device));
  }
  return devices;
}

std::string describe_v4l2_devices(const std::vector<V4l2DeviceInfo>& devices) {
  std::string text;
  for (const V4l2DeviceInfo& device : devices) {
    text += "v4l2:" + device.path;
    if (!device.card.empty()) text += "  \"" + device.card + "\" (" + device.driver + ", " + device.bus + ")";
    if (!device.problem.empty()) text += ": " + device.problem;
    text += "\n";
    for (const V4l2FormatInfo& format : device.formats) {
      const auto code = pixel_code_of_v4l2(format.fourcc);
      text +=
          "  " + (code ? std::string("format=") + pixel_code_name(*code) : fourcc_text(format.fourcc)) + " (" +
          fourcc_text(format.fourcc) +
          (format.description.empty() || format.description == fourcc_text(format.fourcc) ? ""
                                                                                          : ", " + format.description) +
          ")" + (format.supported ? "" : " not converted") + ":";
      bool first = true;
      for (const V4l2FrameSize& size : format.sizes) {
        text += first ? " " : ", ";
        first = false;
        if (!size.range.empty() && size.rates.empty() && size.range.find("fps") == std::string::npos) {
          text += size.range;
          continue;
        }
        text += std::to_string(size.width) + "x" + std::to_string(size.height);
        if (!size.rates.empty()) {
          text += " @";
          for (std::size_t k = 0; k < size.rates.size(); ++k) text += (k == 0 ? " " : "/") + rate_text(size.rates[k]);
        } else if (!size.range.empty()) {
          text += " @ " + size.range;
        }
      }
      text += "\n";
    }
  }
  return text;
}

}  // namespace stfx::capture
