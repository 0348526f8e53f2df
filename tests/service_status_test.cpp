// The technicians' status page (service/status_server.h) and its config:
//  - [status] listen/token: accepted forms, an open address refused without
//    a token (also by `stfx config check`), dump round trip;
//  - the routes without sockets (status_route): JSON and HTML, 401 without
//    the token (query or Bearer header), 404/405 for what we do not serve;
//  - the real server (libmicrohttpd) on 127.0.0.1 at an ephemeral port: the
//    fields and headers, the token in the query (decoded) or the header,
//    malformed, oversized and slow clients answered or dropped without
//    stopping it, the connection limit per address, and the frame loop's
//    publishing never waiting on a client;
//  - end to end: `stfx run` with [status] listen, read over HTTP while it plays.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "control/config.h"
#include "control/status_board.h"
#include "service_support.h"
#include "status_server.h"
#include "test_support.h"

namespace stfx {
namespace {

const std::string kToken = "s3cret-token_0123456789";

// ---- config -------------------------------------------------------------------

TEST(StatusConfig, ListenForms) {
  auto loopback = parse_listen_address("8088");
  ASSERT_TRUE(loopback) << loopback.error().message;
  EXPECT_EQ(loopback->host, "127.0.0.1");
  EXPECT_EQ(loopback->port, 8088);
  EXPECT_TRUE(loopback->loopback);
  auto localhost = parse_listen_address("localhost:0");
  ASSERT_TRUE(localhost);
  EXPECT_EQ(localhost->host, "127.0.0.1");
  EXPECT_EQ(localhost->port, 0);
  auto other_loopback = parse_listen_address("127.0.0.2:80");
  ASSERT_TRUE(other_loopback);
  EXPECT_TRUE(other_loopback->loopback);
  auto any = parse_listen_address("*:8088");
  ASSERT_TRUE(any);
  EXPECT_EQ(any->host, "0.0.0.0");
  EXPECT_FALSE(any->loopback);
  auto lan = parse_listen_address("192.168.1.20:8088");
  ASSERT_TRUE(lan);
  EXPECT_FALSE(lan->loopback);
  auto v6 = parse_listen_address("[::1]:8088");
  ASSERT_TRUE(v6);
  EXPECT_TRUE(v6->ipv6);
  EXPECT_TRUE(v6->loopback);
  auto v6_any = parse_listen_address("[::]:8088");
  ASSERT_TRUE(v6_any);
  EXPECT_FALSE(v6_any->loopback);
  for (const char* bad : {"", ":", "host:", "example.org:80", "127.0.0.1:65536", "127.0.0.1:-1", "127.0.0.1:80x",
                          "1.2.3:80", "[::1]8088", "[zz]:80", "0x7f.1:80"}) {
    EXPECT_FALSE(parse_listen_address(bad)) << bad;
  }
}

TEST(StatusConfig, AnOpenAddressNeedsAToken) {
  auto config = parse_config("[status]\nlisten = \"0.0.0.0:8088\"\n", "piece.toml");
  ASSERT_FALSE(config);
  EXPECT_EQ(config.error().message,
            "piece.toml:1:1: status.token: missing (expected a token of at least 16 characters: \"0.0.0.0:8088\" opens "
            "the status page beyond this machine)");
  auto open = parse_config("[status]\nlisten = \"0.0.0.0:8088\"\ntoken = \"" + kToken + "\"\n", "piece.toml");
  ASSERT_TRUE(open) << open.error().message;
  EXPECT_EQ(open->status.token, kToken);
  auto loopback = parse_config("[status]\nlisten = \"127.0.0.1:8088\"\n", "piece.toml");
  ASSERT_TRUE(loopback) << loopback.error().message;
  EXPECT_EQ(loopback->status.listen, "127.0.0.1:8088");
  EXPECT_TRUE(loopback->status.token.empty());
  auto off = parse_config("", "piece.toml");
  ASSERT_TRUE(off);
  EXPECT_TRUE(off->status.listen.empty()) << "no page unless asked for";
}

TEST(StatusConfig, BadValuesNameTheirPlace) {
  auto listen = parse_config("[status]\nlisten = \"gallery:80\"\n", "p.toml");
  ASSERT_FALSE(listen);
  EXPECT_EQ(listen.error().message.rfind("p.toml:2:10: status.listen: \"gallery:80\" has no valid host", 0), 0U)
      << listen.error().message;
  auto short_token = parse_config("[status]\nlisten = \"*:80\"\ntoken = \"abc\"\n", "p.toml");
  ASSERT_FALSE(short_token);
  EXPECT_EQ(short_token.error().message, "p.toml:3:9: status.token: is 3 characters long (expected at least 16)");
  auto spaces = parse_config("[status]\ntoken = \"has spaces in it, too many\"\n", "p.toml");
  ASSERT_FALSE(spaces);
  EXPECT_NE(spaces.error().message.find("status.token: has a character that is not URL-safe"), std::string::npos);
  EXPECT_EQ(spaces.error().message.find("has spaces"), std::string::npos) << "a token is never echoed";
  auto unknown = parse_config("[status]\nport = 80\n", "p.toml");
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.error().message.find("status.port: unknown key"), std::string::npos) << unknown.error().message;
}

TEST(StatusConfig, DumpRoundTrips) {
  auto config = parse_config("[status]\nlisten = \"[::]:9000\"\ntoken = \"" + kToken + "\"\n", "piece.toml");
  ASSERT_TRUE(config) << config.error().message;
  const std::string dumped = dump_config(*config);
  EXPECT_NE(dumped.find("[status]\nlisten = \"[::]:9000\"\ntoken = \"" + kToken + "\"\n"), std::string::npos) << dumped;
  auto again = parse_config(dumped, "piece.toml");
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_EQ(dump_config(*again), dumped);
  EXPECT_NE(dump_config(*parse_config("", "p.toml")).find("[status]\nlisten = \"\"\ntoken = \"\"\n"),
            std::string::npos);
}

TEST(StatusConfig, ConfigCheckRefusesAnOpenPageWithoutAToken) {
  test::ScratchDir dir;
  const std::string path = dir.file("piece.toml");
  test::write_file(path, "[status]\nlisten = \"*:8088\"\n");
  const auto result = test::run_stfx("config check '" + path + "'");
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_NE(result.output.find("status.token: missing"), std::string::npos) << result.output;
}

// ---- requests and routes -----------------------------------------------------------

StatusSnapshot sample() {
  StatusSnapshot s;
  s.state = "running";
  s.config = "/etc/stfx/piece.toml";
  s.source = "virtual:walker 640x360 at 30 fps";
  s.scene = "pond \"1\" <b>";
  s.fps = 29.97;
  s.frames_in = 1200;
  s.frames_out = 1190;
  s.dropped = 10;
  s.reloads = 2;
  s.buffer_fill = 120;
  s.buffer_capacity = 240;
  return s;
}

// libmicrohttpd answers as HTTP/1.1; what the routes return is the same either way.
int status_code(const std::string& response) {
  if ((response.rfind("HTTP/1.0 ", 0) != 0 && response.rfind("HTTP/1.1 ", 0) != 0) || response.size() < 12) return -1;
  return std::stoi(response.substr(9, 3));
}

std::string body_of(const std::string& response) {
  const std::size_t end = response.find("\r\n\r\n");
  return end == std::string::npos ? "" : response.substr(end + 4);
}

std::string header_of(const StatusReply& reply, const std::string& name) {
  for (const auto& [key, value] : reply.headers)
    if (key == name) return value;
  return "";
}

// A GET with no token in the query and no Authorization header.
StatusReply get(const std::string& path, const std::string& token, const StatusBoard& board) {
  return status_route("GET", path, std::nullopt, "", token, board);
}

TEST(StatusRoutes, JsonCarriesEveryField) {
  StatusBoard board;
  board.publish(sample());
  board.note_error("reload rejected: p.toml:1:1: x\ny");
  const StatusReply reply = get("/status", "", board);
  EXPECT_EQ(reply.code, 200) << reply.body;
  EXPECT_EQ(reply.content_type, "application/json");
  const std::string& body = reply.body;
  for (const char* field :
       {"\"state\":\"running\"", "\"fps\":29.97", "\"source\":\"virtual:walker 640x360 at 30 fps\"",
        "\"scene\":\"pond \\\"1\\\" <b>\"", "\"frames_in\":1200", "\"frames_out\":1190", "\"dropped\":10",
        "\"reloads\":2", "\"buffer\":{\"fill\":120,\"capacity\":240}", "\"config\":\"/etc/stfx/piece.toml\"",
        "\"last_error\":\"reload rejected: p.toml:1:1: x\\u000ay\"", "\"uptime\":", "\"last_error_ago\":"}) {
    EXPECT_NE(body.find(field), std::string::npos) << field << " in " << body;
  }
  StatusBoard fresh;
  EXPECT_NE(get("/status", "", fresh).body.find("\"last_error\":null"), std::string::npos);
}

// A fixed config applied: the last error is cleared from the page and kept,
// marked resolved, in a short history, newest first.
TEST(StatusRoutes, AResolvedErrorIsHistory) {
  StatusBoard board;
  board.publish(sample());
  for (int k = 0; k < 7; ++k) board.note_error("error " + std::to_string(k));
  board.resolve_errors();
  const StatusSnapshot s = board.read();
  EXPECT_TRUE(s.last_error.empty());
  EXPECT_LT(s.last_error_uptime, 0.0);
  ASSERT_EQ(s.earlier_errors.size(), StatusBoard::kHistory);
  EXPECT_EQ(s.earlier_errors[0].message, "error 6");
  EXPECT_TRUE(s.earlier_errors[0].resolved);
  EXPECT_EQ(s.earlier_errors[1].message, "error 5");
  EXPECT_FALSE(s.earlier_errors[1].resolved);
  const std::string json = get("/status", "", board).body;
  EXPECT_NE(json.find("\"last_error\":null"), std::string::npos) << json;
  EXPECT_NE(json.find("{\"message\":\"error 6\",\"ago\":"), std::string::npos) << json;
  EXPECT_NE(json.find("\"resolved\":true"), std::string::npos) << json;
  const std::string html = get("/", "", board).body;
  EXPECT_NE(html.find("(resolved) error 6"), std::string::npos) << html;
  EXPECT_NE(html.find("<td>none</td>"), std::string::npos) << html;
}

// OSC presence's message counts and the opening hours on the page.
TEST(StatusRoutes, MessageCountsAndOpeningHoursAreShown) {
  StatusBoard board;
  StatusSnapshot s = sample();
  board.publish(s);
  EXPECT_NE(get("/status", "", board).body.find("\"messages\":null"), std::string::npos);
  EXPECT_EQ(get("/", "", board).body.find("OSC messages"), std::string::npos);
  s.messages_accepted = 41;
  s.messages_ignored = 3;
  s.open = false;
  board.publish(s);
  EXPECT_NE(get("/status", "", board).body.find("\"messages\":{\"accepted\":41,\"ignored\":3}"), std::string::npos);
  const std::string html = get("/", "", board).body;
  EXPECT_NE(html.find("41 accepted, 3 ignored"), std::string::npos) << html;
  EXPECT_NE(html.find("closed (the idle scene shows)"), std::string::npos) << html;
  s.open = true;
  s.upcoming_scene = "lean";
  s.upcoming_in = 80.0;
  board.publish(s);
  EXPECT_NE(get("/status", "", board).body.find("\"upcoming\":{\"scene\":\"lean\",\"in\":80.0}"), std::string::npos)
      << get("/status", "", board).body;
  EXPECT_NE(get("/", "", board).body.find("; next: lean in "), std::string::npos) << get("/", "", board).body;
}

// The output as a small JPEG, behind the token, at most two a second.
TEST(StatusRoutes, TheThumbnailIsARateLimitedJpegBehindTheToken) {
  StatusBoard board;
  board.publish(sample());
  EXPECT_EQ(get("/thumbnail.jpg", "", board).code, 404) << "before the first frame";
  std::vector<std::uint8_t> rgb(64 * 36 * 3);
  for (std::size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<std::uint8_t>(i % 3 == 0 ? 200 : 30);
  board.publish_thumbnail(rgb.data(), 64, 36);
  EXPECT_EQ(get("/thumbnail.jpg", "secret-token-0123456789", board).code, 401);
  const StatusReply jpeg = get("/thumbnail.jpg", "", board);
  ASSERT_EQ(jpeg.code, 200);
  EXPECT_EQ(jpeg.content_type, "image/jpeg");
  ASSERT_GT(jpeg.body.size(), 4U);
  EXPECT_EQ(static_cast<unsigned char>(jpeg.body[0]), 0xFF);  // SOI
  EXPECT_EQ(static_cast<unsigned char>(jpeg.body[1]), 0xD8);
  const StatusReply again = get("/thumbnail.jpg", "", board);
  EXPECT_EQ(again.code, 429) << "a second JPEG within half a second";
  EXPECT_NE(get("/", "", board).body.find("<img alt=\"the output\" src=\"thumbnail.jpg\">"), std::string::npos);
}

TEST(StatusRoutes, HtmlPageEscapesAndRefreshes) {
  StatusBoard board;
  board.publish(sample());
  const StatusReply reply = get("/", "", board);
  EXPECT_EQ(reply.code, 200);
  EXPECT_EQ(reply.content_type, "text/html; charset=utf-8");
  const std::string& body = reply.body;
  EXPECT_NE(body.find("http-equiv=\"refresh\""), std::string::npos);
  EXPECT_NE(body.find("pond &quot;1&quot; &lt;b&gt;"), std::string::npos) << body;
  EXPECT_EQ(body.find("<b>"), std::string::npos);
  EXPECT_NE(body.find("30.0"), std::string::npos) << "fps";
  EXPECT_NE(body.find("virtual:walker"), std::string::npos);
  EXPECT_NE(body.find("<a href=\"status\">"), std::string::npos) << body;
}

TEST(StatusRoutes, TheTokenIsAskedForWhenSet) {
  StatusBoard board;
  const std::string t = kToken;
  auto with_query = [&](std::string_view given) { return status_route("GET", "/status", given, "", t, board); };
  auto with_header = [&](std::string_view given) {
    return status_route("GET", "/status", std::nullopt, given, t, board);
  };
  EXPECT_EQ(get("/status", t, board).code, 401);
  EXPECT_EQ(header_of(get("/", t, board), "WWW-Authenticate"), "Bearer realm=\"stfx\"");
  EXPECT_EQ(with_query("wrong").code, 401);
  EXPECT_EQ(with_query(t + "x").code, 401);
  EXPECT_EQ(with_query(t.substr(0, t.size() - 1)).code, 401);
  EXPECT_EQ(with_query("").code, 401);
  EXPECT_EQ(with_query(std::string(t.size(), 'x')).code, 401) << "same length, other token";
  EXPECT_EQ(with_query(t).code, 200);
  EXPECT_EQ(with_header("bearer " + t).code, 200);
  EXPECT_EQ(with_header("Bearer   " + t + " ").code, 200);
  EXPECT_EQ(with_header("Basic " + t).code, 401);
  EXPECT_EQ(with_header("Bearer " + t + "x").code, 401);
  EXPECT_EQ(with_header(t).code, 401);
  EXPECT_EQ(status_route("GET", "/status", "wrong", "Bearer " + t, t, board).code, 200) << "either one will do";
  // The page's link keeps a token that came in the query, and only then.
  EXPECT_NE(status_route("GET", "/", t, "", t, board).body.find("href=\"status?token=" + t + "\""), std::string::npos);
  EXPECT_NE(status_route("GET", "/", std::nullopt, "Bearer " + t, t, board).body.find("href=\"status\""),
            std::string::npos);
  // Without a token configured (loopback), anything goes.
  EXPECT_EQ(get("/status", "", board).code, 200);
  EXPECT_EQ(status_route("GET", "/status", "whatever", "Basic x", "", board).code, 200);
  // The 401 says nothing about the status.
  EXPECT_EQ(get("/status", t, board).body.find("fps"), std::string::npos);
}

TEST(StatusRoutes, WhatWeDoNotServe) {
  StatusBoard board;
  const StatusReply post = status_route("POST", "/status", std::nullopt, "", "", board);
  EXPECT_EQ(post.code, 405);
  EXPECT_EQ(header_of(post, "Allow"), "GET, HEAD");
  EXPECT_EQ(status_route(std::string("\0\xff\x01", 3), "/", std::nullopt, "", "", board).code, 405);
  EXPECT_EQ(status_route("POST", "/status", std::nullopt, "", kToken, board).code, 405) << "before the token";
  EXPECT_EQ(get("/etc/passwd", "", board).code, 404);
  EXPECT_EQ(get("/../status", "", board).code, 404);
  EXPECT_EQ(get("status", "", board).code, 404);
  EXPECT_EQ(get("", "", board).code, 404);
  EXPECT_EQ(get("/status/", "", board).code, 404);
  EXPECT_EQ(get("/etc/passwd", kToken, board).code, 401) << "without the token nothing, not even what exists";
  EXPECT_EQ(status_route("HEAD", "/status", std::nullopt, "", "", board).code, 200);
}

// ---- the real server ---------------------------------------------------------------

// One request over TCP to 127.0.0.1:port: what came back until the server
// closed. `half_close`: shut our sending side after the request, as a client
// that has said all it will.
std::string http(int port, const std::string& request, int timeout_ms = 3000, bool half_close = true) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
    ::close(fd);
    return "connect failed";
  }
  if (!request.empty()) (void)::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  if (half_close) ::shutdown(fd, SHUT_WR);
  std::string out;
  const auto end = test::Steady::now() + std::chrono::milliseconds(timeout_ms);
  char buffer[4096];
  while (test::Steady::now() < end) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0) continue;
    const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
    if (n <= 0) break;
    out.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return out;
}

class StatusServerTest : public testing::Test {
 protected:
  void start(const std::string& token) {
    auto address = parse_listen_address("127.0.0.1:0");
    ASSERT_TRUE(address);
    auto server = StatusServer::start(*address, token, board_);
    ASSERT_TRUE(server) << server.error().message;
    server_ = std::move(server.value());
    ASSERT_GT(server_->port(), 0);
    EXPECT_EQ(server_->url(), "http://127.0.0.1:" + std::to_string(server_->port()) + "/");
  }
  StatusBoard board_;
  std::unique_ptr<StatusServer> server_;
};

TEST_F(StatusServerTest, ServesTheStatusOverHttp) {
  board_.publish(sample());
  start("");
  const std::string response = http(server_->port(), "GET /status HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
  EXPECT_EQ(status_code(response), 200) << response;
  const std::string body = body_of(response);
  EXPECT_NE(body.find("\"frames_out\":1190"), std::string::npos) << response;
  for (const std::string& header : std::vector<std::string>{"Content-Type: application/json", "Cache-Control: no-store",
                                                            "X-Content-Type-Options: nosniff", "Connection: close",
                                                            "Content-Length: " + std::to_string(body.size())}) {
    EXPECT_NE(response.find("\r\n" + header + "\r\n"), std::string::npos) << header << " in " << response;
  }
  // The board changes, the page follows.
  StatusSnapshot later = sample();
  later.frames_out = 1250;
  board_.publish(later);
  EXPECT_NE(http(server_->port(), "GET /status HTTP/1.0\r\n\r\n").find("\"frames_out\":1250"), std::string::npos);
  const std::string page = http(server_->port(), "GET / HTTP/1.0\n\n");
  EXPECT_EQ(status_code(page), 200) << "bare LF line ends too: " << page;
  EXPECT_NE(page.find("pond &quot;1&quot; &lt;b&gt;"), std::string::npos) << page;
  const std::string head = http(server_->port(), "HEAD /status HTTP/1.0\r\n\r\n");
  EXPECT_EQ(status_code(head), 200) << head;
  EXPECT_NE(head.find("Content-Type: application/json\r\n"), std::string::npos) << head;
  EXPECT_EQ(body_of(head), "") << "HEAD: headers only";
  EXPECT_EQ(status_code(http(server_->port(), "GET /etc/passwd HTTP/1.0\r\n\r\n")), 404);
  const std::string post = http(server_->port(), "POST /status HTTP/1.1\r\nHost: x\r\nContent-Length: 5\r\n\r\nabcde");
  EXPECT_EQ(status_code(post), 405) << post;
  EXPECT_NE(post.find("\r\nAllow: GET, HEAD\r\n"), std::string::npos) << post;
}

TEST_F(StatusServerTest, AnsweresOnlyWithTheToken) {
  start(kToken);
  const std::string refused = http(server_->port(), "GET /status HTTP/1.0\r\n\r\n");
  EXPECT_EQ(status_code(refused), 401);
  EXPECT_NE(refused.find("\r\nWWW-Authenticate: Bearer realm=\"stfx\"\r\n"), std::string::npos) << refused;
  EXPECT_EQ(body_of(refused).find("fps"), std::string::npos);
  EXPECT_EQ(status_code(http(server_->port(), "GET /status?token=wrong HTTP/1.0\r\n\r\n")), 401);
  EXPECT_EQ(status_code(http(server_->port(), "GET /status?token=" + kToken + "%00 HTTP/1.0\r\n\r\n")), 401)
      << "the whole decoded value counts";
  EXPECT_EQ(status_code(http(server_->port(), "GET /status?token=" + kToken + " HTTP/1.0\r\n\r\n")), 200);
  EXPECT_EQ(status_code(http(server_->port(), "GET /?a=1&token=" + kToken + "&b HTTP/1.0\r\n\r\n")), 200);
  EXPECT_EQ(status_code(http(server_->port(), "GET /status?token=%73" + kToken.substr(1) + " HTTP/1.0\r\n\r\n")), 200)
      << "percent-decoded";
  EXPECT_EQ(status_code(http(server_->port(), "GET /status HTTP/1.0\r\nAuthorization: Bearer " + kToken + "\r\n\r\n")),
            200);
  EXPECT_EQ(status_code(http(server_->port(), "GET /status HTTP/1.0\r\nauthorization: bearer " + kToken + "\r\n\r\n")),
            200);
  EXPECT_EQ(status_code(http(server_->port(), "GET /status HTTP/1.0\r\nAuthorization: Basic " + kToken + "\r\n\r\n")),
            401);
}

TEST_F(StatusServerTest, MalformedAndHostileClientsDoNotStopIt) {
  start("");
  // Each is answered with an error or dropped, within the 2 s timeout (the
  // client would wait 4 s), never served.
  auto refused = [this](const std::string& request, int expected_code) {
    const auto began = test::Steady::now();
    const std::string response = http(server_->port(), request, 4000);
    EXPECT_LT(test::seconds_since(began), 3.0) << "not cut off: " << request;
    EXPECT_EQ(status_code(response), expected_code) << request << " -> " << response;
  };
  refused("garbage\r\n\r\n", -1);
  refused("GET\r\n\r\n", -1);
  refused("GET /status\r\n\r\n", 400);
  refused("GET /status SPDY/3\r\n\r\n", 400);
  refused("GET status HTTP/1.0\r\n\r\n", 404);
  refused("\r\n\r\n", -1);
  refused(std::string("\0\xff\x01 / HTTP/1.0\r\n\r\n", 18), -1);
  refused(std::string(20000, 'A'), 414);  // an endless request line
  refused("GET / HTTP/1.0\r\nX-Long: " + std::string(20000, 'A') + "\r\n\r\n", 431);
  std::string headers;
  for (int k = 0; k < 2000; ++k) headers += "X-" + std::to_string(k) + ": y\r\n";
  refused("GET / HTTP/1.0\r\n" + headers + "\r\n", 431);  // endless headers
  EXPECT_EQ(http(server_->port(), ""), "") << "connect and close at once: nothing to answer";
  // Binary noise.
  std::string noise;
  for (int k = 0; k < 3000; ++k) noise += static_cast<char>((k * 7919) & 0xff);
  (void)http(server_->port(), noise, 500);
  // Still serving.
  EXPECT_EQ(status_code(http(server_->port(), "GET /status HTTP/1.0\r\n\r\n")), 200);
}

TEST_F(StatusServerTest, ASlowClientIsCutOffAndNeverHoldsUpThePublisher) {
  start("");
  // A client that sends half a request and then nothing.
  const auto began = test::Steady::now();
  std::thread slow([this] {
    const auto t = test::Steady::now();
    const std::string response = http(server_->port(), "GET /sta", 5000, /*half_close=*/false);
    const double cut_after = test::seconds_since(t);
    EXPECT_EQ(response, "") << "closed without an answer";
    EXPECT_GT(cut_after, 1.5) << "the timeout is 2 s";
    EXPECT_LT(cut_after, 3.5) << "the client would have waited 5 s";
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  // Meanwhile the frame loop publishes as always, without waiting.
  StatusSnapshot s = sample();
  double worst = 0.0;
  for (int k = 0; k < 200; ++k) {
    s.frames_out = k;
    const auto t = test::Steady::now();
    board_.publish(s);
    worst = std::max(worst, test::seconds_since(t));
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_LT(worst, 0.05);
  // Another client is answered at once, the slow one connected or not.
  const auto asked = test::Steady::now();
  const std::string after = http(server_->port(), "GET /status HTTP/1.0\r\n\r\n", 5000);
  EXPECT_EQ(status_code(after), 200);
  EXPECT_NE(after.find("\"frames_out\":199"), std::string::npos) << after;
  EXPECT_LT(test::seconds_since(asked), 1.0);
  slow.join();
  EXPECT_LT(test::seconds_since(began), 4.0);
}

// An idle TCP connection to 127.0.0.1:port (-1 if refused).
int idle_connection(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0) return fd;
  ::close(fd);
  return -1;
}

TEST_F(StatusServerTest, OneAddressHoldsOnlySoManyConnections) {
  start("");
  std::vector<int> idle;
  for (unsigned k = 0; k < StatusServer::kConnectionsPerAddress; ++k) idle.push_back(idle_connection(server_->port()));
  for (const int fd : idle) ASSERT_GE(fd, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // all accepted
  const auto began = test::Steady::now();
  EXPECT_EQ(http(server_->port(), "GET /status HTTP/1.0\r\n\r\n", 4000), "") << "one more: closed at once";
  EXPECT_LT(test::seconds_since(began), 1.0);
  for (const int fd : idle) ::close(fd);
  // Once they are gone there is room again.
  std::string response;
  for (int k = 0; k < 20 && status_code(response) != 200; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    response = http(server_->port(), "GET /status HTTP/1.0\r\n\r\n");
  }
  EXPECT_EQ(status_code(response), 200) << response;
}

TEST_F(StatusServerTest, AnAddressInUseIsAnError) {
  start("");
  auto address = parse_listen_address("127.0.0.1:" + std::to_string(server_->port()));
  ASSERT_TRUE(address);
  auto second = StatusServer::start(*address, "", board_);
  ASSERT_FALSE(second);
  const std::string& message = second.error().message;
  EXPECT_EQ(message.rfind("status page on 127.0.0.1:" + std::to_string(server_->port()) + ": ", 0), 0U) << message;
  EXPECT_NE(message.find(std::strerror(EADDRINUSE)), std::string::npos) << message;
  EXPECT_EQ(message.find("MHD_OPTION"), std::string::npos) << "only what went wrong: " << message;
  // The first one serves on.
  EXPECT_EQ(status_code(http(server_->port(), "GET /status HTTP/1.0\r\n\r\n")), 200);
}

TEST(StatusServer, StopsPromptlyWithClientsConnected) {
  StatusBoard board;
  auto address = parse_listen_address("127.0.0.1:0");
  ASSERT_TRUE(address);
  auto server = StatusServer::start(*address, "", board);
  ASSERT_TRUE(server) << server.error().message;
  const int port = (*server)->port();
  const int idle = idle_connection(port);
  ASSERT_GE(idle, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const auto began = test::Steady::now();
  server->reset();
  EXPECT_LT(test::seconds_since(began), 0.5);
  EXPECT_EQ(idle_connection(port), -1) << "nothing listens any more";
  ::close(idle);
}

// ---- end to end -------------------------------------------------------------------

TEST(StatusEndToEnd, StfxRunServesItsStatusWhilePlaying) {
  test::ScratchDir dir;
  const std::string config = dir.file("piece.toml");
  test::write_file(config,
                   "[source]\nspec = \"virtual:walker?size=64x48&fps=30\"\n[buffer]\nframes = 8\n"
                   "[[scene]]\nname = \"walk\"\nduration = 60\n"
                   "[status]\nlisten = \"127.0.0.1:0\"\ntoken = \"" +
                       kToken + "\"\n");
  test::Child child({STFX_CLI, "run", config}, {});
  ASSERT_TRUE(child.wait_for_output("status page on http://127.0.0.1:", 10.0)) << child.output();
  ASSERT_TRUE(child.wait_for_output(" fps | dropped", 10.0)) << child.output();  // a second in
  const std::smatch port = [&] {
    std::smatch m;
    static const std::regex pattern("status page on http://127\\.0\\.0\\.1:([0-9]+)/");
    std::regex_search(child.output(), m, pattern);
    return m;
  }();
  ASSERT_EQ(port.size(), 2U) << child.output();
  const int p = std::stoi(port[1]);
  EXPECT_EQ(status_code(http(p, "GET /status HTTP/1.0\r\n\r\n")), 401);
  // The fps of the last wall second: on a loaded machine the first frame can
  // come more than a second after the start, and the first second then
  // truthfully says 0. Asked again until a second full of frames is in.
  std::string body;
  for (const auto asked = test::Steady::now(); test::seconds_since(asked) < 10.0;) {
    body = body_of(http(p, "GET /status?token=" + kToken + " HTTP/1.0\r\n\r\n"));
    if (body.find("\"fps\":0.00") == std::string::npos) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  for (const char* field : {"\"state\":\"running\"", "\"source\":\"virtual:walker 64x48 at 30 fps\"",
                            "\"scene\":\"walk\"", "\"last_error\":null", "\"renderer\":\"software\""}) {
    EXPECT_NE(body.find(field), std::string::npos) << field << " in " << body;
  }
  const std::smatch fps = [&] {
    std::smatch m;
    static const std::regex pattern("\"fps\":([0-9.]+)");
    std::regex_search(body, m, pattern);
    return m;
  }();
  ASSERT_EQ(fps.size(), 2U) << body;
  EXPECT_GT(std::stod(fps[1]), 20.0) << body;
  // The output's thumbnail, published by the frame loop once a second.
  const std::string thumbnail = http(p, "GET /thumbnail.jpg?token=" + kToken + " HTTP/1.0\r\n\r\n");
  EXPECT_EQ(status_code(thumbnail), 200) << thumbnail.substr(0, 200);
  EXPECT_NE(thumbnail.find("image/jpeg"), std::string::npos);
  EXPECT_EQ(body_of(thumbnail).substr(0, 2), std::string("\xFF\xD8", 2));
  EXPECT_LT(std::stod(fps[1]), 40.0) << body;
  // A broken edit: the page shows it as the last error, the piece plays on.
  test::write_file(config, "[buffer]\nframes = 1\n");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const std::string after = body_of(http(p, "GET /status HTTP/1.0\r\nAuthorization: Bearer " + kToken + "\r\n\r\n"));
  EXPECT_NE(after.find("\"last_error\":\"reload rejected, keeping the running config: "), std::string::npos) << after;
  EXPECT_NE(after.find("buffer.frames: 1 is out of range"), std::string::npos) << after;
  child.signal(SIGTERM);
  EXPECT_EQ(child.wait_exit(2.0), 0) << child.output();
}

}  // namespace
}  // namespace stfx
