#include "status_server.h"

#include <arpa/inet.h>
#include <microhttpd.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <turbojpeg.h>

#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <mutex>
#include <utility>
#include <vector>

#include <spdlog/spdlog.h>

namespace stfx {

// What libmicrohttpd's callbacks see. `board` is borrowed (see start()).
struct StatusServer::State {
  State(std::string token_, const StatusBoard& board_) : token(std::move(token_)), board(board_) {}
  const std::string token;
  const StatusBoard& board;
  std::mutex mutex;  // for the two below: start() and the server's thread both log
  bool starting = true;
  std::string start_errors;  // what libmicrohttpd said while starting, for the error
};

namespace {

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
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += static_cast<unsigned char>(c) < 0x20 ? '?' : c;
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

// libmicrohttpd's messages: kept for start()'s error while it starts, then
// to the debug log (a hostile client must not flood the journal).
void log_message(void* cls, const char* format, va_list args) {
  char text[512];
  std::vsnprintf(text, sizeof text, format, args);
  std::string_view message = text;
  while (!message.empty() && (message.back() == '\n' || message.back() == '\r')) message.remove_suffix(1);
  auto& state = *static_cast<StatusServer::State*>(cls);
  const std::lock_guard<std::mutex> lock(state.mutex);
  if (!state.starting) {
    spdlog::debug("status page: {}", message);
    return;
  }
  if (!state.start_errors.empty()) state.start_errors += "; ";
  state.start_errors += message;
}

// One request, answered at its first call: the routes read no request body.
MHD_Result answer(void* cls, MHD_Connection* connection, const char* url, const char* method, const char* /*version*/,
                  const char* /*upload_data*/, std::size_t* /*upload_data_size*/, void** /*request_state*/) {
  const auto& state = *static_cast<const StatusServer::State*>(cls);
  std::optional<std::string_view> query_token;
  const char* value = nullptr;
  std::size_t size = 0;
  if (MHD_lookup_connection_value_n(connection, MHD_GET_ARGUMENT_KIND, "token", 5, &value, &size) == MHD_YES)
    query_token = value == nullptr ? std::string_view{} : std::string_view(value, size);
  const char* authorization = MHD_lookup_connection_value(connection, MHD_HEADER_KIND, MHD_HTTP_HEADER_AUTHORIZATION);
  const StatusReply reply =
      status_route(method, url, query_token, authorization == nullptr ? "" : authorization, state.token, state.board);
  // MUST_COPY: libmicrohttpd keeps its own copy; it leaves the body out for HEAD.
  MHD_Response* response =
      MHD_create_response_from_buffer(reply.body.size(), const_cast<char*>(reply.body.data()), MHD_RESPMEM_MUST_COPY);
  if (response == nullptr) return MHD_NO;
  bool added = MHD_add_response_header(response, MHD_HTTP_HEADER_CONTENT_TYPE, reply.content_type.c_str()) == MHD_YES;
  added = added && MHD_add_response_header(response, MHD_HTTP_HEADER_CACHE_CONTROL, "no-store") == MHD_YES;
  added = added && MHD_add_response_header(response, "X-Content-Type-Options", "nosniff") == MHD_YES;
  added = added && MHD_add_response_header(response, MHD_HTTP_HEADER_CONNECTION, "close") == MHD_YES;
  for (const auto& [name, header_value] : reply.headers)
    added = added && MHD_add_response_header(response, name.c_str(), header_value.c_str()) == MHD_YES;
  const MHD_Result queued =
      added ? MHD_queue_response(connection, static_cast<unsigned>(reply.code), response) : MHD_NO;
  MHD_destroy_response(response);
  return queued;
}

StatusReply plain(int code, const char* reason) {
  return {code, "text/plain; charset=utf-8", std::to_string(code) + " " + reason + "\n", {}};
}

}  // namespace

std::string status_json(const StatusSnapshot& s, double uptime) {
  std::string out = "{";
  out += "\"state\":" + json_string(s.state);
  out += ",\"fps\":" + number(s.fps, 2);
  out += ",\"source\":" + json_string(s.source);
  out += ",\"scene\":" + json_string(s.scene);
  out += ",\"next_scene\":" + json_string(s.next_scene);
  if (s.upcoming_scene.empty()) {
    out += ",\"upcoming\":null";
  } else {
    out += ",\"upcoming\":{\"scene\":" + json_string(s.upcoming_scene) + ",\"in\":" + number(s.upcoming_in, 1) + "}";
  }
  out += std::string(",\"open\":") + (s.open ? "true" : "false");
  out += ",\"uptime\":" + number(uptime, 1);
  out += ",\"run_seconds\":" + number(s.run_seconds, 3);
  out += ",\"frames_in\":" + integer(s.frames_in);
  out += ",\"frames_out\":" + integer(s.frames_out);
  out += ",\"dropped\":" + integer(s.dropped);
  out += ",\"reloads\":" + integer(s.reloads);
  out += ",\"rejected_reloads\":" + integer(s.rejected_reloads);
  out += ",\"buffer\":{\"fill\":" + integer(s.buffer_fill) + ",\"capacity\":" + integer(s.buffer_capacity) + "}";
  if (s.messages_accepted >= 0) {
    out += ",\"messages\":{\"accepted\":" + integer(s.messages_accepted) +
           ",\"ignored\":" + integer(s.messages_ignored) + "}";
  } else {
    out += ",\"messages\":null";
  }
  out += ",\"renderer\":" + json_string(s.renderer);
  out += ",\"config\":" + json_string(s.config);
  if (s.last_error_uptime >= 0.0) {
    out += ",\"last_error\":" + json_string(s.last_error);
    out += ",\"last_error_ago\":" + number(uptime - s.last_error_uptime, 1);
  } else {
    out += ",\"last_error\":null,\"last_error_ago\":null";
  }
  out += ",\"earlier_errors\":[";
  for (std::size_t k = 0; k < s.earlier_errors.size(); ++k) {
    const auto& e = s.earlier_errors[k];
    out += std::string(k > 0 ? "," : "") + "{\"message\":" + json_string(e.message) +
           ",\"ago\":" + number(uptime - e.uptime, 1) + ",\"resolved\":" + (e.resolved ? "true" : "false") + "}";
  }
  out += "]";
  out += "}\n";
  return out;
}

std::string status_html(const StatusSnapshot& s, double uptime, const std::string& json_link,
                        const std::string& thumbnail_link) {
  auto row = [](const char* name, const std::string& value) {
    return std::string("<tr><th>") + name + "</th><td>" + value + "</td></tr>\n";
  };
  std::string scene = html_escape(s.scene.empty() ? "-" : s.scene);
  if (!s.next_scene.empty()) scene += " &rarr; " + html_escape(s.next_scene);
  if (!s.open) scene += " (closed)";
  if (s.open && !s.upcoming_scene.empty() && s.next_scene.empty()) {
    scene += "; next: " + html_escape(s.upcoming_scene) + " in " + duration_text(s.upcoming_in);
  }
  std::string out =
      "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><meta http-equiv=\"refresh\" content=\"2\">"
      "<title>stfx status</title>\n<style>body{font:16px sans-serif;margin:2em}th{text-align:left;padding-right:"
      "2em}td{font-family:monospace}.err{color:#b00}</style></head><body>\n<h1>stfx</h1>\n<table>\n";
  out += row("state", html_escape(s.state));
  out += row("fps", number(s.fps, 1));
  out += row("source", html_escape(s.source));
  out += row("scene", scene);
  out += row("uptime", duration_text(uptime));
  out += row("frames",
             integer(s.frames_out) + " shown, " + integer(s.frames_in) + " in, " + integer(s.dropped) + " dropped");
  out += row("buffer", integer(s.buffer_fill) + " / " + integer(s.buffer_capacity));
  out += row("reloads", integer(s.reloads) + " applied, " + integer(s.rejected_reloads) + " rejected");
  out += row("opening hours", s.open ? "open" : "closed (the idle scene shows)");
  if (s.messages_accepted >= 0) {
    out += row("OSC messages", integer(s.messages_accepted) + " accepted, " + integer(s.messages_ignored) + " ignored");
  }
  out += row("renderer", html_escape(s.renderer));
  out += row("config", html_escape(s.config));
  out +=
      row("last error", s.last_error_uptime >= 0.0 ? "<span class=\"err\">" + html_escape(s.last_error) + "</span> (" +
                                                         duration_text(uptime - s.last_error_uptime) + " ago)"
                                                   : std::string("none"));
  for (const auto& e : s.earlier_errors) {
    out += row("earlier", std::string(e.resolved ? "(resolved) " : "") + html_escape(e.message) + " (" +
                              duration_text(uptime - e.uptime) + " ago)");
  }
  out += "</table>\n<p><img alt=\"the output\" src=\"" + html_escape(thumbnail_link) + "\"></p>\n";
  out += "<p>JSON: <a href=\"" + html_escape(json_link) + "\">/status</a></p>\n</body></html>\n";
  return out;
}

// The output as a small JPEG; at most two a second over every client.
StatusReply thumbnail_reply(const StatusBoard& board) {
  std::vector<std::uint8_t> rgb;
  int width = 0;
  int height = 0;
  switch (board.read_thumbnail(rgb, width, height, 0.5)) {
    case StatusBoard::Thumbnail::None:
      return plain(404, "No frame shown yet");
    case StatusBoard::Thumbnail::TooSoon: {
      StatusReply reply = plain(429, "Too Many Requests");
      reply.headers.emplace_back("Retry-After", "1");
      return reply;
    }
    case StatusBoard::Thumbnail::Ready:
      break;
  }
  tjhandle jpeg = tjInitCompress();
  if (jpeg == nullptr) return plain(500, "Internal Server Error");
  unsigned char* encoded = nullptr;
  unsigned long size = 0;  // NOLINT(google-runtime-int): turbojpeg's type
  const int ret =
      tjCompress2(jpeg, rgb.data(), width, 0, height, TJPF_RGB, &encoded, &size, TJSAMP_420, 80, TJFLAG_FASTDCT);
  StatusReply reply = ret == 0 ? StatusReply{200, "image/jpeg", std::string(reinterpret_cast<char*>(encoded), size), {}}
                               : plain(500, "Internal Server Error");
  tjFree(encoded);
  tjDestroy(jpeg);
  reply.headers.emplace_back("Cache-Control", "no-store");
  return reply;
}

StatusReply status_route(std::string_view method, std::string_view path, std::optional<std::string_view> query_token,
                         std::string_view authorization, const std::string& token, const StatusBoard& board) {
  if (method != "GET" && method != "HEAD") {
    StatusReply reply = plain(405, "Method Not Allowed");
    reply.headers.emplace_back("Allow", "GET, HEAD");
    return reply;
  }
  bool by_query = false;
  if (!token.empty()) {
    by_query = query_token && same_token(*query_token, token);
    const std::string_view value = trim(authorization);
    const bool by_header = lower(value.substr(0, 7)) == "bearer " && same_token(trim(value.substr(7)), token);
    if (!by_query && !by_header) {
      StatusReply reply = plain(401, "Unauthorized");
      reply.headers.emplace_back("WWW-Authenticate", "Bearer realm=\"stfx\"");
      return reply;
    }
  }
  if (path == "/status" || path == "/status.json")
    return {200, "application/json", status_json(board.read(), board.uptime()), {}};
  if (path == "/thumbnail.jpg") return thumbnail_reply(board);
  if (path == "/" || path == "/index.html") {
    // The link keeps the token a browser came with.
    const std::string query = by_query ? "?token=" + token : "";
    return {200,
            "text/html; charset=utf-8",
            status_html(board.read(), board.uptime(), "status" + query, "thumbnail.jpg" + query),
            {}};
  }
  return plain(404, "Not Found");
}

Result<std::unique_ptr<StatusServer>> StatusServer::start(const ListenAddress& address, std::string token,
                                                          const StatusBoard& board) {
  const std::string host = address.ipv6 ? "[" + address.host + "]" : address.host;
  const std::string where = host + ":" + std::to_string(address.port);
  sockaddr_storage storage{};
  bool parsed = false;
  if (address.ipv6) {
    auto* a = reinterpret_cast<sockaddr_in6*>(&storage);
    a->sin6_family = AF_INET6;
    a->sin6_port = htons(static_cast<std::uint16_t>(address.port));
    parsed = ::inet_pton(AF_INET6, address.host.c_str(), &a->sin6_addr) == 1;
  } else {
    auto* a = reinterpret_cast<sockaddr_in*>(&storage);
    a->sin_family = AF_INET;
    a->sin_port = htons(static_cast<std::uint16_t>(address.port));
    parsed = ::inet_pton(AF_INET, address.host.c_str(), &a->sin_addr) == 1;
  }
  if (!parsed) return internal_error("status page on " + where + ": not a numeric address");

  auto state = std::make_unique<State>(std::move(token), board);
  // [::] is every interface, IPv4 included, as the system's default would have it.
  // The logger goes first, else libmicrohttpd prints what comes before it.
  const unsigned flags = MHD_USE_INTERNAL_POLLING_THREAD | MHD_USE_AUTO | MHD_USE_ERROR_LOG |
                         (address.ipv6 ? static_cast<unsigned>(MHD_USE_DUAL_STACK) : 0U);
  MHD_Daemon* daemon =
      MHD_start_daemon(flags, static_cast<std::uint16_t>(address.port), nullptr, nullptr, &answer, state.get(),  //
                       MHD_OPTION_EXTERNAL_LOGGER, &log_message, state.get(),                                    //
                       MHD_OPTION_SOCK_ADDR, reinterpret_cast<sockaddr*>(&storage),                              //
                       MHD_OPTION_CONNECTION_LIMIT, kConnectionLimit,                                            //
                       MHD_OPTION_PER_IP_CONNECTION_LIMIT, kConnectionsPerAddress,                               //
                       MHD_OPTION_CONNECTION_TIMEOUT, kTimeoutSeconds,                                           //
                       MHD_OPTION_CONNECTION_MEMORY_LIMIT, kMemoryLimit,                                         //
                       MHD_OPTION_END);
  {
    const std::lock_guard<std::mutex> lock(state->mutex);
    state->starting = false;
    if (daemon == nullptr)
      return internal_error("status page on " + where + ": " +
                            (state->start_errors.empty() ? std::string("cannot listen") : state->start_errors));
  }
  const MHD_DaemonInfo* info = MHD_get_daemon_info(daemon, MHD_DAEMON_INFO_BIND_PORT);
  auto server = std::unique_ptr<StatusServer>(new StatusServer(std::move(state), host));
  server->daemon_ = daemon;
  server->port_ = info != nullptr && info->port != 0 ? info->port : address.port;
  return server;
}

StatusServer::StatusServer(std::unique_ptr<State> state, std::string host)
    : state_(std::move(state)), host_(std::move(host)) {}

StatusServer::~StatusServer() {
  // Closes the socket and every connection, and joins libmicrohttpd's thread.
  if (daemon_ != nullptr) MHD_stop_daemon(daemon_);
}

std::string StatusServer::url() const {
  return "http://" + host_ + ":" + std::to_string(port_) + "/";
}

}  // namespace stfx
