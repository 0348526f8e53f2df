// The technicians' status page: a tiny HTTP/1.0 server on plain POSIX sockets
// in its own thread (Debian packages no small embeddable C++ HTTP server, and
// this needs two read-only routes):
//
//   GET /         a small HTML page (refreshes itself every 2 s)
//   GET /status   the same as JSON: state, fps, source, scene, uptime,
//                 frames in/out, dropped, reloads, buffer, last error
//
// Bound where [status] listen says (127.0.0.1 unless the config opens it;
// config check refuses an open address without a token). With a token every
// request must carry it as ?token=... or "Authorization: Bearer ...", else
// 401. One connection at a time, non-blocking, with a 2 s deadline and an
// 8 KiB limit per request: a slow or malformed client is answered (400, 408,
// 431) or dropped and never holds up the frame loop, which only ever
// publishes to the StatusBoard.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "control/config.h"
#include "control/status_board.h"
#include "core/result.h"

namespace stfx {

class StatusServer {
 public:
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

 private:
  StatusServer(int listen_fd, int wake_read, int wake_write, int port, std::string host, std::string token,
               const StatusBoard& board);
  void serve();
  void handle(int fd);

  int listen_fd_ = -1;
  int wake_read_ = -1;  // the destructor writes to wake_write_: the thread ends
  int wake_write_ = -1;
  int port_ = 0;
  std::string host_;
  std::string token_;
  const StatusBoard& board_;
  std::thread thread_;
};

// The bodies, for tests and for the server. `uptime`: seconds.
std::string status_json(const StatusSnapshot& status, double uptime);
// `json_link`: where the page links to the JSON ("status", "status?token=...").
std::string status_html(const StatusSnapshot& status, double uptime, const std::string& json_link = "status");

// What the server answers to one raw request (status line, headers, body),
// without any socket: the parser and the routes, for tests.
std::string status_response(const std::string& request, const std::string& token, const StatusBoard& board);

}  // namespace stfx
