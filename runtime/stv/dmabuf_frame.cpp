#include "stv/dmabuf_frame.h"

#include <atomic>

namespace stfx {

std::uint64_t next_dmabuf_buffer_id() {
  static std::atomic<std::uint64_t> last{0};
  return last.fetch_add(1, std::memory_order_relaxed) + 1;
}

}  // namespace stfx
