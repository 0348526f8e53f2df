#include "osc/osc_presence.h"

#include <lo/lo.h>
#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>
#include <string_view>

namespace stfx {
namespace {

// liblo hands out argument pointers into the packet, 4-byte aligned, while
// lo_arg (a union with 64-bit members) wants 8: read through memcpy, never
// through the union (UBSan flags the member access).
float arg_float(const lo_arg* arg) {
  float value = 0.0f;
  std::memcpy(&value, arg, sizeof value);
  return value;
}
std::int32_t arg_int(const lo_arg* arg) {
  std::int32_t value = 0;
  std::memcpy(&value, arg, sizeof value);
  return value;
}

using Clock = std::chrono::steady_clock;

enum class Source { Osc, Tuio };

struct Entry {
  Visitor visitor;
  Source source = Source::Osc;
  Clock::time_point seen;
  bool used = false;
};

bool unit(float value) {
  return value >= 0.0f && value <= 1.0f;  // false for NaN
}

std::string endpoint(const OscConfig& config) {
  return config.address + ":" + std::to_string(config.port) + "/udp";
}

// Closes a socket unless released, on every early return.
struct SocketGuard {
  int fd = -1;
  ~SocketGuard() {
    if (fd >= 0) ::close(fd);
  }
};

class OscServer final : public OscPresence {
 public:
  OscServer(const OscConfig& config, int port)
      : timeout_(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(config.timeout))),
        port_(port) {}

  ~OscServer() override {
    // Stops and joins the thread before the table it writes goes away.
    if (thread_ != nullptr) lo_server_thread_free(thread_);
  }

  OscServer(const OscServer&) = delete;
  OscServer& operator=(const OscServer&) = delete;

  // Takes over the bound socket `fd`: liblo always binds the wildcard address
  // (its interface arguments only choose multicast interfaces), so its own
  // socket is replaced by ours, bound where the config says, before the
  // thread starts. liblo keeps polling the same descriptor number.
  Result<void> start(int fd, const std::string& where) {
    thread_ = lo_server_thread_new_with_proto("0", LO_UDP, nullptr);
    if (thread_ == nullptr) return internal_error("osc " + where + ": liblo could not create its server");
    const int liblo_fd = lo_server_get_socket_fd(lo_server_thread_get_server(thread_));
    if (liblo_fd < 0 || ::dup2(fd, liblo_fd) < 0) {
      return internal_error("osc " + where + ": cannot hand the socket to liblo: " + std::strerror(errno));
    }
    lo_server_thread_add_method(thread_, nullptr, nullptr, &OscServer::on_message, this);
    if (lo_server_thread_start(thread_) != 0) return internal_error("osc " + where + ": cannot start the liblo thread");
    return {};
  }

  void on_frame(const Frame& /*frame*/, double /*seconds*/) override {}

  // Wall-clock expiry: the sender's rate has nothing to do with the frames'.
  void current(double /*seconds*/, PresenceSnapshot& out) override {
    out.clear();
    const Clock::time_point now = Clock::now();
    const std::lock_guard lock(mutex_);
    for (Entry& entry : table_) {
      if (!entry.used) continue;
      if (now - entry.seen > timeout_) {
        entry.used = false;
        continue;
      }
      out.add(entry.visitor);
    }
  }

  [[nodiscard]] OscStats stats() const override {
    const std::lock_guard lock(mutex_);
    return stats_;
  }
  [[nodiscard]] int port() const override { return port_; }

 private:
  static int on_message(const char* path, const char* types, lo_arg** argv, int argc, lo_message /*message*/,
                        void* self) {
    auto* server = static_cast<OscServer*>(self);
    const std::lock_guard lock(server->mutex_);
    const bool accepted = server->handle(path, types, argv, argc);
    ++(accepted ? server->stats_.accepted : server->stats_.ignored);
    return 0;  // handled: liblo need not try other methods
  }

  // Called under mutex_. True when the message was understood and applied.
  bool handle(const char* path, const char* types, lo_arg** argv, int argc) {
    if (path == nullptr || types == nullptr) return false;
    const std::string_view p(path);
    const std::string_view t(types);
    if (p == "/stfx/visitor") {
      if (t != "iff" && t != "ifff") return false;
      float weight = 1.0f;
      if (argc == 4) {
        if (!std::isfinite(arg_float(argv[3]))) return false;
        weight = std::clamp(arg_float(argv[3]), 0.0f, 1.0f);
      }
      return set(Source::Osc, arg_int(argv[0]), arg_float(argv[1]), arg_float(argv[2]), weight);
    }
    if (p == "/stfx/leave") {
      if (t != "i") return false;
      remove(Source::Osc, arg_int(argv[0]));
      return true;
    }
    if (p == "/stfx/clear") {
      if (!t.empty()) return false;
      for (Entry& entry : table_) entry.used = false;
      return true;
    }
    if (p == "/tuio/2Dcur") return handle_tuio(t, argv, argc);
    return false;
  }

  bool handle_tuio(std::string_view t, lo_arg** argv, int argc) {
    if (t.empty() || t[0] != 's') return false;
    const std::string_view command(reinterpret_cast<const char*>(argv[0]));
    if (command == "set") {
      // s_id x y X Y m: velocity and acceleration are not needed here.
      if (t != "sifffff") return false;
      return set(Source::Tuio, arg_int(argv[1]), arg_float(argv[2]), arg_float(argv[3]), 1.0f);
    }
    if (command == "alive") {
      if (t.find_first_not_of('i', 1) != std::string_view::npos) return false;
      for (Entry& entry : table_) {
        if (!entry.used || entry.source != Source::Tuio) continue;
        bool alive = false;
        for (int i = 1; i < argc && !alive; ++i) alive = arg_int(argv[i]) == entry.visitor.id;
        entry.used = alive;
        // Being listed refreshes a cursor that stands still (TUIO sends no
        // "set" for it then).
        if (alive) entry.seen = Clock::now();
      }
      return true;
    }
    if (command == "fseq") return t == "si";
    return false;
  }

  bool set(Source source, std::int32_t id, float x, float y, float weight) {
    if (!unit(x) || !unit(y)) return false;
    Entry* slot = find(source, id);
    if (slot == nullptr) {
      const auto free = std::find_if(table_.begin(), table_.end(), [](const Entry& e) { return !e.used; });
      if (free == table_.end()) return false;  // the table is full: nobody is evicted by a newcomer
      slot = &*free;
    }
    *slot = Entry{Visitor{x, y, weight, id}, source, Clock::now(), true};
    return true;
  }

  void remove(Source source, std::int32_t id) {
    if (Entry* entry = find(source, id)) entry->used = false;
  }

  Entry* find(Source source, std::int32_t id) {
    for (Entry& entry : table_) {
      if (entry.used && entry.source == source && entry.visitor.id == id) return &entry;
    }
    return nullptr;
  }

  Clock::duration timeout_;
  int port_ = 0;
  lo_server_thread thread_ = nullptr;
  mutable std::mutex mutex_;
  std::array<Entry, PresenceSnapshot::kMaxVisitors> table_{};
  OscStats stats_;
};

}  // namespace

Result<std::unique_ptr<OscPresence>> make_osc_presence(const OscConfig& config) {
  const std::string where = endpoint(config);
  if (config.port < 0 || config.port > 65535) {
    return bad_input("presence.osc.port: " + std::to_string(config.port) + " is out of range (expected 1..65535)");
  }
  if (!(config.timeout > 0.0) || !std::isfinite(config.timeout)) {
    return bad_input("presence.osc.timeout: " + std::to_string(config.timeout) +
                     " must be a positive number of seconds");
  }
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_DGRAM;
  hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
  addrinfo* found = nullptr;
  const std::string service = std::to_string(config.port);
  if (const int rc = ::getaddrinfo(config.address.c_str(), service.c_str(), &hints, &found); rc != 0) {
    return bad_input("osc " + where + ": bad address '" + config.address + "': " + ::gai_strerror(rc));
  }
  SocketGuard socket_fd;
  int bind_error = 0;
  int bound_port = 0;
  for (const addrinfo* it = found; it != nullptr && socket_fd.fd < 0; it = it->ai_next) {
    const int fd = ::socket(it->ai_family, it->ai_socktype | SOCK_CLOEXEC, it->ai_protocol);
    if (fd < 0) {
      bind_error = errno;
      continue;
    }
    if (::bind(fd, it->ai_addr, it->ai_addrlen) != 0) {
      bind_error = errno;
      ::close(fd);
      continue;
    }
    sockaddr_storage bound{};
    socklen_t length = sizeof bound;
    if (::getsockname(fd, reinterpret_cast<sockaddr*>(&bound), &length) ==
        0) {  // NOLINT(cppcoreguidelines-pro-type-reinterpret-cast)
      char port_text[NI_MAXSERV] = {};
      if (::getnameinfo(reinterpret_cast<sockaddr*>(&bound), length, nullptr, 0,
                        port_text,  // NOLINT(cppcoreguidelines-pro-type-reinterpret-cast)
                        sizeof port_text, NI_NUMERICSERV) == 0) {
        bound_port = std::atoi(port_text);
      }
    }
    socket_fd.fd = fd;
  }
  ::freeaddrinfo(found);
  if (socket_fd.fd < 0) {
    return bad_input("osc " + where + ": cannot listen: " + std::strerror(bind_error));
  }
  auto server = std::make_unique<OscServer>(config, bound_port);
  STFX_TRY(server->start(socket_fd.fd, where));
  return std::unique_ptr<OscPresence>(std::move(server));
}

}  // namespace stfx
