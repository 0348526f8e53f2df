#include "status_server.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <string_view>
#include <utility>

#include <spdlog/spdlog.h>

namespace stfx {
namespace {

constexpr std::size_t kMaxRequest = 8192;
constexpr int kDeadlineMs = 2000;

std::string json_string(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20 || u == 0x7f) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\u%04x", u);
      out += escaped;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string html_escape(std::string_view text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += static_cast<unsigned char>(c) < 0x20 ? '?' : c;
    }
  }
  return out;
}

std::string number(double value, int decimals) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return text;
}

std::string integer(std::int64_t value) {
  return std::to_string(value);
}

// "3 d 04:05:06" / "04:05:06"
std::string duration_text(double seconds) {
  const auto total = static_cast<long long>(seconds < 0.0 ? 0.0 : seconds);
  char text[64];
  const long long days = total / 86400;
  if (days > 0) {
    std::snprintf(text, sizeof text, "%lld d %02lld:%02lld:%02lld", days, total / 3600 % 24, total / 60 % 60,
                  total % 60);
  } else {
    std::snprintf(text, sizeof text, "%02lld:%02lld:%02lld", total / 3600, total / 60 % 60, total % 60);
  }
  return text;
}

bool same_token(std::string_view given, std::string_view expected) {
  // Constant time in the given token's content (its length may show).
  unsigned char diff = given.size() == expected.size() ? 0 : 1;
  for (std::size_t k = 0; k < given.size(); ++k) {
    diff |= static_cast<unsigned char>(given[k] ^ (k < expected.size() ? expected[k] : 0));
  }
  return diff == 0;
}

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string percent_decode(std::string_view text) {
  std::string out;
  for (std::size_t k = 0; k < text.size(); ++k) {
    if (text[k] == '%' && k + 2 < text.size()) {
      const int hi = hex_digit(text[k + 1]);
      const int lo = hex_digit(text[k + 2]);
      if (hi >= 0 && lo >= 0) {
        out += static_cast<char>(hi * 16 + lo);
        k += 2;
        continue;
      }
    }
    out += text[k] == '+' ? ' ' : text[k];
  }
  return out;
}

std::string lower(std::string_view text) {
  std::string out(text);
  for (char& c : out)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return out;
}

std::string_view trim(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t' || text.back() == '\r')) text.remove_suffix(1);
  return text;
}

std::string response(int code, const char* reason, const char* type, const std::string& body, bool head,
                     const char* extra_headers = "") {
  std::string out = "HTTP/1.0 " + std::to_string(code) + " " + reason + "\r\n";
  out += std::string("Content-Type: ") + type + "\r\n";
  out += "Content-Length: " + std::to_string(body.size()) + "\r\n";
  out += "Cache-Control: no-store\r\nConnection: close\r\nX-Content-Type-Options: nosniff\r\n";
  out += extra_headers;
  out += "\r\n";
  if (!head) out += body;
  return out;
}

std::string plain(int code, const char* reason, bool head = false, const char* extra_headers = "") {
  return response(code, reason, "text/plain; charset=utf-8", std::to_string(code) + " " + reason + "\n", head,
                  extra_headers);
}

// The end of the request's header block, or npos.
std::size_t header_end(const std::string& request) {
  const std::size_t crlf = request.find("\r\n\r\n");
  if (crlf != std::string::npos) return crlf + 4;
  const std::size_t lf = request.find("\n\n");
  return lf == std::string::npos ? std::string::npos : lf + 2;
}

bool send_all(int fd, const std::string& data, std::chrono::steady_clock::time_point deadline) {
  std::size_t sent = 0;
  while (sent < data.size()) {
    const ssize_t n = ::send(fd, data.data() + sent, data.size() - sent, MSG_NOSIGNAL);
    if (n > 0) {
      sent += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) return false;
      pollfd p{fd, POLLOUT, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) return false;
      continue;
    }
    return false;
  }
  return true;
}

}  // namespace

std::string status_json(const StatusSnapshot& s, double uptime) {
  std::string out = "{";
  out += "\"state\":" + json_string(s.state);
  out += ",\"fps\":" + number(s.fps, 2);
  out += ",\"source\":" + json_string(s.source);
  out += ",\"scene\":" + json_string(s.scene);
  out += ",\"next_scene\":" + json_string(s.next_scene);
  out += std::string(",\"open\":") + (s.open ? "true" : "false");
  out += ",\"uptime\":" + number(uptime, 1);
  out += ",\"run_seconds\":" + number(s.run_seconds, 3);
  out += ",\"frames_in\":" + integer(s.frames_in);
  out += ",\"frames_out\":" + integer(s.frames_out);
  out += ",\"dropped\":" + integer(s.dropped);
  out += ",\"reloads\":" + integer(s.reloads);
  out += ",\"rejected_reloads\":" + integer(s.rejected_reloads);
  out += ",\"buffer\":{\"fill\":" + integer(s.buffer_fill) + ",\"capacity\":" + integer(s.buffer_capacity) + "}";
  out += ",\"renderer\":" + json_string(s.renderer);
  out += ",\"config\":" + json_string(s.config);
  if (s.last_error_uptime >= 0.0) {
    out += ",\"last_error\":" + json_string(s.last_error);
    out += ",\"last_error_ago\":" + number(uptime - s.last_error_uptime, 1);
  } else {
    out += ",\"last_error\":null,\"last_error_ago\":null";
  }
  out += "}\n";
  return out;
}

std::string status_html(const StatusSnapshot& s, double uptime, const std::string& json_link) {
  auto row = [](const char* name, const std::string& value) {
    return std::string("<tr><th>") + name + "</th><td>" + value + "</td></tr>\n";
  };
  std::string scene = html_escape(s.scene.empty() ? "-" : s.scene);
  if (!s.next_scene.empty()) scene += " &rarr; " + html_escape(s.next_scene);
  if (!s.open) scene += " (closed)";
  std::string out =
      "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><meta http-equiv=\"refresh\" content=\"2\">"
      "<title>stfx status</title>\n<style>body{font:16px sans-serif;margin:2em}th{text-align:left;padding-right:"
      "2em}td{font-family:monospace}.err{color:#b00}</style></head><body>\n<h1>stfx</h1>\n<table>\n";
  out += row("state", html_escape(s.state));
  out += row("fps", number(s.fps, 1));
  out += row("source", html_escape(s.source));
  out += row("scene", scene);
  out += row("uptime", duration_text(uptime));
  out += row("frames", integer(s.frames_out) + " shown, " + integer(s.frames_in) + " in, " + integer(s.dropped) +
                           " dropped");
  out += row("buffer", integer(s.buffer_fill) + " / " + integer(s.buffer_capacity));
  out += row("reloads", integer(s.reloads) + " applied, " + integer(s.rejected_reloads) + " rejected");
  out += row("renderer", html_escape(s.renderer));
  out += row("config", html_escape(s.config));
  out += row("last error", s.last_error_uptime >= 0.0 ? "<span class=\"err\">" + html_escape(s.last_error) +
                                                            "</span> (" + duration_text(uptime - s.last_error_uptime) +
                                                            " ago)"
                                                      : std::string("none"));
  out += "</table>\n<p>JSON: <a href=\"" + html_escape(json_link) + "\">/status</a></p>\n</body></html>\n";
  return out;
}

std::string status_response(const std::string& request, const std::string& token, const StatusBoard& board) {
  const std::size_t line_end = request.find('\n');
  if (line_end == std::string::npos) return plain(400, "Bad Request");
  const std::string_view line = trim(std::string_view(request).substr(0, line_end));
  const std::size_t sp1 = line.find(' ');
  const std::size_t sp2 = sp1 == std::string_view::npos ? sp1 : line.find(' ', sp1 + 1);
  if (sp1 == std::string_view::npos || sp2 == std::string_view::npos || line.find(' ', sp2 + 1) != std::string_view::npos)
    return plain(400, "Bad Request");
  const std::string_view method = line.substr(0, sp1);
  const std::string_view target = line.substr(sp1 + 1, sp2 - sp1 - 1);
  const std::string_view version = line.substr(sp2 + 1);
  if (version.substr(0, 5) != "HTTP/" || target.empty() || target.front() != '/') return plain(400, "Bad Request");
  const bool head = method == "HEAD";
  if (method != "GET" && !head) return plain(405, "Method Not Allowed", false, "Allow: GET, HEAD\r\n");

  const std::size_t question = target.find('?');
  const std::string_view path = target.substr(0, question);
  const std::string_view query = question == std::string_view::npos ? std::string_view{} : target.substr(question + 1);

  bool by_query = false;
  if (!token.empty()) {
    bool allowed = false;
    // ?token=...
    std::size_t at = 0;
    while (at <= query.size() && !query.empty()) {
      const std::size_t amp = query.find('&', at);
      const std::string_view pair = query.substr(at, amp == std::string_view::npos ? amp : amp - at);
      if (pair.substr(0, 6) == "token=" && same_token(percent_decode(pair.substr(6)), token)) allowed = by_query = true;
      if (amp == std::string_view::npos) break;
      at = amp + 1;
    }
    // Authorization: Bearer ...
    std::size_t from = line_end + 1;
    while (from < request.size()) {
      std::size_t next = request.find('\n', from);
      if (next == std::string::npos) next = request.size();
      const std::string_view header = std::string_view(request).substr(from, next - from);
      const std::size_t colon = header.find(':');
      if (colon != std::string_view::npos && lower(trim(header.substr(0, colon))) == "authorization") {
        const std::string_view value = trim(header.substr(colon + 1));
        if (lower(value.substr(0, 7)) == "bearer " && same_token(trim(value.substr(7)), token)) allowed = true;
      }
      from = next + 1;
    }
    if (!allowed) return plain(401, "Unauthorized", head, "WWW-Authenticate: Bearer realm=\"stfx\"\r\n");
  }

  if (path == "/status" || path == "/status.json") {
    return response(200, "OK", "application/json", status_json(board.read(), board.uptime()), head);
  }
  if (path == "/" || path == "/index.html") {
    // The link keeps the token a browser came with.
    const std::string link = by_query ? "status?token=" + token : "status";
    return response(200, "OK", "text/html; charset=utf-8", status_html(board.read(), board.uptime(), link), head);
  }
  return plain(404, "Not Found", head);
}

Result<std::unique_ptr<StatusServer>> StatusServer::start(const ListenAddress& address, std::string token,
                                                          const StatusBoard& board) {
  const std::string where = (address.ipv6 ? "[" + address.host + "]" : address.host) + ":" + std::to_string(address.port);
  auto fail = [&where](const char* what) {
    return internal_error("status page on " + where + ": " + what + ": " + std::strerror(errno));
  };
  const int family = address.ipv6 ? AF_INET6 : AF_INET;
  const int fd = ::socket(family, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return fail("socket");
  const int on = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &on, sizeof on);
  sockaddr_storage storage{};
  socklen_t length = 0;
  if (address.ipv6) {
    auto* a = reinterpret_cast<sockaddr_in6*>(&storage);
    a->sin6_family = AF_INET6;
    a->sin6_port = htons(static_cast<std::uint16_t>(address.port));
    ::inet_pton(AF_INET6, address.host.c_str(), &a->sin6_addr);
    length = sizeof *a;
  } else {
    auto* a = reinterpret_cast<sockaddr_in*>(&storage);
    a->sin_family = AF_INET;
    a->sin_port = htons(static_cast<std::uint16_t>(address.port));
    ::inet_pton(AF_INET, address.host.c_str(), &a->sin_addr);
    length = sizeof *a;
  }
  if (::bind(fd, reinterpret_cast<sockaddr*>(&storage), length) != 0) {
    auto error = fail("bind");
    ::close(fd);
    return error;
  }
  if (::listen(fd, 8) != 0) {
    auto error = fail("listen");
    ::close(fd);
    return error;
  }
  sockaddr_storage bound{};
  socklen_t bound_length = sizeof bound;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&bound), &bound_length);
  const int port = address.ipv6 ? ntohs(reinterpret_cast<sockaddr_in6*>(&bound)->sin6_port)
                                : ntohs(reinterpret_cast<sockaddr_in*>(&bound)->sin_port);
  int wake[2] = {-1, -1};
  if (::pipe2(wake, O_CLOEXEC | O_NONBLOCK) != 0) {
    auto error = fail("pipe");
    ::close(fd);
    return error;
  }
  return std::unique_ptr<StatusServer>(
      new StatusServer(fd, wake[0], wake[1], port, address.ipv6 ? "[" + address.host + "]" : address.host,
                       std::move(token), board));
}

StatusServer::StatusServer(int listen_fd, int wake_read, int wake_write, int port, std::string host, std::string token,
                           const StatusBoard& board)
    : listen_fd_(listen_fd),
      wake_read_(wake_read),
      wake_write_(wake_write),
      port_(port),
      host_(std::move(host)),
      token_(std::move(token)),
      board_(board) {
  thread_ = std::thread([this] { serve(); });
}

StatusServer::~StatusServer() {
  const char byte = 1;
  (void)!::write(wake_write_, &byte, 1);
  if (thread_.joinable()) thread_.join();
  ::close(listen_fd_);
  ::close(wake_read_);
  ::close(wake_write_);
}

std::string StatusServer::url() const {
  return "http://" + host_ + ":" + std::to_string(port_) + "/";
}

void StatusServer::serve() {
  while (true) {
    pollfd fds[2] = {{listen_fd_, POLLIN, 0}, {wake_read_, POLLIN, 0}};
    const int ready = ::poll(fds, 2, -1);
    if (ready < 0 && errno == EINTR) continue;
    if (ready < 0 || (fds[1].revents & POLLIN) != 0) return;
    if ((fds[0].revents & POLLIN) == 0) continue;
    const int client = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (client < 0) continue;  // EAGAIN, a client gone, out of descriptors: try again later
    handle(client);
    ::close(client);
  }
}

void StatusServer::handle(int fd) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(kDeadlineMs);
  std::string request;
  char chunk[1024];
  while (header_end(request) == std::string::npos) {
    if (request.size() > kMaxRequest) {
      send_all(fd, plain(431, "Request Header Fields Too Large"), deadline);
      return;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      send_all(fd, plain(408, "Request Timeout"), deadline + std::chrono::milliseconds(200));
      return;
    }
    pollfd fds[2] = {{fd, POLLIN, 0}, {wake_read_, POLLIN, 0}};
    const int ready = ::poll(fds, 2, static_cast<int>(left.count()));
    if (ready < 0 && errno != EINTR) return;
    if ((fds[1].revents & POLLIN) != 0) return;  // shutting down
    if (ready <= 0) continue;
    const ssize_t n = ::recv(fd, chunk, sizeof chunk, 0);
    if (n == 0) {
      // The client closed its side: an HTTP/0.9-ish request line alone is still answered.
      if (request.find('\n') == std::string::npos) return;
      break;
    }
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK) continue;
      return;
    }
    request.append(chunk, static_cast<std::size_t>(n));
  }
  send_all(fd, status_response(request, token_, board_), deadline + std::chrono::milliseconds(500));
  ::shutdown(fd, SHUT_WR);
}

}  // namespace stfx
