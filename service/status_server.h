// The technicians' status page, served by GNU libmicrohttpd (Debian's
// libmicrohttpd-dev) from its own internal polling thread; two read-only routes:
//
//   GET /         a small HTML page (refreshes itself every 2 s)
//   GET /status   the same as JSON: state, fps, source, scene, uptime,
//                 frames in/out, dropped, reloads, buffer, last error
//
// Bound where [status] listen says (127.0.0.1 unless the config opens it;
// config check refuses an open address without a token). With a token every
// request must carry it as ?token=... or "Authorization: Bearer ...", else
// 401. libmicrohttpd parses the requests; its limits keep clients small and
// short: a few connections (fewer per client address), 2 s of inactivity and
// 16 KiB of memory per connection. A slow, oversized or malformed client is
// answered (400, 414, 431, ...) or dropped and never holds up the frame loop,
// which only ever publishes to the StatusBoard.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "control/config.h"
#include "control/status_board.h"
#include "core/result.h"

struct MHD_Daemon;

namespace stfx {

class StatusServer {
 public:
  // The limits given to libmicrohttpd.
  static constexpr unsigned kConnectionLimit = 16;
  static constexpr unsigned kConnectionsPerAddress = 4;
  static constexpr unsigned kTimeoutSeconds = 2;      // without any progress: the connection is closed
  static constexpr std::size_t kMemoryLimit = 16384;  // per connection: the request and its headers

  // Binds and listens before it returns (an Internal error naming the address
  // when that fails), then serves from its own thread until destroyed.
  // `board` is borrowed and must outlive the server.
  static Result<std::unique_ptr<StatusServer>> start(const ListenAddress& address, std::string token,
                                                     const StatusBoard& board);
  ~StatusServer();
  StatusServer(const StatusServer&) = delete;
  StatusServer& operator=(const StatusServer&) = delete;

  // The port bound (the chosen one when the config asked for port 0).
  [[nodiscard]] int port() const { return port_; }
  // "http://127.0.0.1:8088/"
  [[nodiscard]] std::string url() const;

  // What libmicrohttpd's callbacks see: the token, the board, the log (the .cpp's).
  struct State;

 private:
  StatusServer(std::unique_ptr<State> state, std::string host);

  std::unique_ptr<State> state_;
  MHD_Daemon* daemon_ = nullptr;
  int port_ = 0;
  std::string host_;
};

// The bodies, for tests and for the server. `uptime`: seconds.
std::string status_json(const StatusSnapshot& status, double uptime);
// `json_link`: where the page links to the JSON ("status", "status?token=...").
// `json_link`, `thumbnail_link`: where the page points (the token kept).
std::string status_html(const StatusSnapshot& status, double uptime, const std::string& json_link = "status",
                        const std::string& thumbnail_link = "thumbnail.jpg");

// What the server answers to one parsed request, without any socket: the
// routes and the token check, for tests and for the server.
struct StatusReply {
  int code = 200;
  std::string content_type;
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;  // besides Content-Type
};
// `query_token`: the (decoded) ?token= argument, if any; `authorization`: the
// Authorization header, empty if none; `token`: the one configured, empty:
// none asked for.
StatusReply status_route(std::string_view method, std::string_view path, std::optional<std::string_view> query_token,
                         std::string_view authorization, const std::string& token, const StatusBoard& board);

}  // namespace stfx
