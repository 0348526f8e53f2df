// The technicians' status page (service/status_server.h) and its config:
//  - [status] listen/token: accepted forms, an open address refused without
//    a token (also by `stfx config check`), dump round trip;
//  - the request parser and routes without sockets: JSON and HTML, 401
//    without the token (query or Bearer header), 400/404/405 for what is not
//    a request we serve;
//  - the real server on 127.0.0.1 at an ephemeral port: the fields, the
//    token, malformed and slow clients answered or dropped without stopping
//    it, and the frame loop's publishing never waiting on a client;
//  - end to end: `stfx run` with [status] listen, read over HTTP while it plays.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <regex>
#include <string>
#include <thread>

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
  EXPECT_NE(dump_config(*parse_config("", "p.toml")).find("[status]\nlisten = \"\"\ntoken = \"\"\n"), std::string::npos);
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

int status_code(const std::string& response) {
  if (response.rfind("HTTP/1.0 ", 0) != 0 || response.size() < 12) return -1;
  return std::stoi(response.substr(9, 3));
}

std::string body_of(const std::string& response) {
  const std::size_t end = response.find("\r\n\r\n");
  return end == std::string::npos ? "" : response.substr(end + 4);
}

TEST(StatusRoutes, JsonCarriesEveryField) {
  StatusBoard board;
  board.publish(sample());
  board.note_error("reload rejected: p.toml:1:1: x\ny");
  const std::string response = status_response("GET /status HTTP/1.1\r\nHost: x\r\n\r\n", "", board);
  EXPECT_EQ(status_code(response), 200) << response;
  EXPECT_NE(response.find("Content-Type: application/json\r\n"), std::string::npos);
  const std::string body = body_of(response);
  EXPECT_NE(response.find("Content-Length: " + std::to_string(body.size()) + "\r\n"), std::string::npos);
  for (const char* field :
       {"\"state\":\"running\"", "\"fps\":29.97", "\"source\":\"virtual:walker 640x360 at 30 fps\"",
        "\"scene\":\"pond \\\"1\\\" <b>\"", "\"frames_in\":1200", "\"frames_out\":1190", "\"dropped\":10",
        "\"reloads\":2", "\"buffer\":{\"fill\":120,\"capacity\":240}", "\"config\":\"/etc/stfx/piece.toml\"",
        "\"last_error\":\"reload rejected: p.toml:1:1: x\\u000ay\"", "\"uptime\":", "\"last_error_ago\":"}) {
    EXPECT_NE(body.find(field), std::string::npos) << field << " in " << body;
  }
  StatusBoard fresh;
  EXPECT_NE(body_of(status_response("GET /status HTTP/1.0\r\n\r\n", "", fresh)).find("\"last_error\":null"),
            std::string::npos);
}

TEST(StatusRoutes, HtmlPageEscapesAndRefreshes) {
  StatusBoard board;
  board.publish(sample());
  const std::string response = status_response("GET / HTTP/1.0\r\n\r\n", "", board);
  EXPECT_EQ(status_code(response), 200);
  EXPECT_NE(response.find("text/html"), std::string::npos);
  const std::string body = body_of(response);
  EXPECT_NE(body.find("http-equiv=\"refresh\""), std::string::npos);
  EXPECT_NE(body.find("pond &quot;1&quot; &lt;b&gt;"), std::string::npos) << body;
  EXPECT_EQ(body.find("<b>"), std::string::npos);
  EXPECT_NE(body.find("30.0"), std::string::npos) << "fps";
  EXPECT_NE(body.find("virtual:walker"), std::string::npos);
}

TEST(StatusRoutes, TheTokenIsAskedForWhenSet) {
  StatusBoard board;
  const std::string t = kToken;
  EXPECT_EQ(status_code(status_response("GET /status HTTP/1.0\r\n\r\n", t, board)), 401);
  EXPECT_NE(status_response("GET / HTTP/1.0\r\n\r\n", t, board).find("WWW-Authenticate: Bearer"), std::string::npos);
  EXPECT_EQ(status_code(status_response("GET /status?token=wrong HTTP/1.0\r\n\r\n", t, board)), 401);
  EXPECT_EQ(status_code(status_response("GET /status?token=" + t + "x HTTP/1.0\r\n\r\n", t, board)), 401);
  EXPECT_EQ(status_code(status_response("GET /status?token= HTTP/1.0\r\n\r\n", t, board)), 401);
  EXPECT_EQ(status_code(status_response("GET /status?token=" + t + " HTTP/1.0\r\n\r\n", t, board)), 200);
  EXPECT_EQ(status_code(status_response("GET /?a=1&token=" + t + "&b HTTP/1.0\r\n\r\n", t, board)), 200);
  EXPECT_EQ(status_code(status_response("GET /status HTTP/1.1\r\nauthorization: bearer " + t + "\r\n\r\n", t, board)),
            200);
  EXPECT_EQ(status_code(status_response("GET /status HTTP/1.1\r\nAuthorization: Basic " + t + "\r\n\r\n", t, board)),
            401);
  // Without a token configured (loopback), anything goes.
  EXPECT_EQ(status_code(status_response("GET /status HTTP/1.0\r\n\r\n", "", board)), 200);
  // The 401 says nothing about the status.
  EXPECT_EQ(status_response("GET /status HTTP/1.0\r\n\r\n", t, board).find("fps"), std::string::npos);
}

TEST(StatusRoutes, WhatIsNotARequestWeServe) {
  StatusBoard board;
  EXPECT_EQ(status_code(status_response("", "", board)), 400);
  EXPECT_EQ(status_code(status_response("\r\n\r\n", "", board)), 400);
  EXPECT_EQ(status_code(status_response("GET\r\n\r\n", "", board)), 400);
  EXPECT_EQ(status_code(status_response("GET /status\r\n\r\n", "", board)), 400);
  EXPECT_EQ(status_code(status_response("GET status HTTP/1.0\r\n\r\n", "", board)), 400);
  EXPECT_EQ(status_code(status_response("GET /status SPDY/3\r\n\r\n", "", board)), 400);
  EXPECT_EQ(status_code(status_response("GET  /status HTTP/1.0\r\n\r\n", "", board)), 400);
  EXPECT_EQ(status_code(status_response(std::string("\0\xff\x01 / HTTP/1.0\r\n\r\n", 18), "", board)), 405);
  EXPECT_EQ(status_code(status_response("POST /status HTTP/1.0\r\n\r\n", "", board)), 405);
  EXPECT_EQ(status_code(status_response("GET /etc/passwd HTTP/1.0\r\n\r\n", "", board)), 404);
  EXPECT_EQ(status_code(status_response("GET /../status HTTP/1.0\r\n\r\n", "", board)), 404);
  const std::string head = status_response("HEAD /status HTTP/1.0\r\n\r\n", "", board);
  EXPECT_EQ(status_code(head), 200);
  EXPECT_EQ(body_of(head), "") << "HEAD: headers only";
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
  EXPECT_NE(body_of(response).find("\"frames_out\":1190"), std::string::npos) << response;
  // The board changes, the page follows.
  StatusSnapshot later = sample();
  later.frames_out = 1250;
  board_.publish(later);
  EXPECT_NE(http(server_->port(), "GET /status HTTP/1.0\r\n\r\n").find("\"frames_out\":1250"), std::string::npos);
  EXPECT_EQ(status_code(http(server_->port(), "GET / HTTP/1.0\n\n")), 200) << "bare LF line ends too";
}

TEST_F(StatusServerTest, AnsweresOnlyWithTheToken) {
  start(kToken);
  EXPECT_EQ(status_code(http(server_->port(), "GET /status HTTP/1.0\r\n\r\n")), 401);
  EXPECT_EQ(status_code(http(server_->port(), "GET /status?token=" + kToken + " HTTP/1.0\r\n\r\n")), 200);
  EXPECT_EQ(status_code(http(server_->port(), "GET /status HTTP/1.0\r\nAuthorization: Bearer " + kToken + "\r\n\r\n")),
            200);
}

TEST_F(StatusServerTest, MalformedAndHostileClientsDoNotStopIt) {
  start("");
  EXPECT_EQ(status_code(http(server_->port(), "garbage\r\n\r\n")), 400);
  EXPECT_EQ(status_code(http(server_->port(), std::string(20000, 'A'))), 431) << "an endless header";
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
    const std::string response = http(server_->port(), "GET /sta", 5000, /*half_close=*/false);
    EXPECT_EQ(status_code(response), 408) << response;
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
  // The next client is answered once the slow one is cut off (2 s).
  const std::string after = http(server_->port(), "GET /status HTTP/1.0\r\n\r\n", 5000);
  EXPECT_EQ(status_code(after), 200);
  EXPECT_LT(test::seconds_since(began), 4.0);
  slow.join();
}

TEST_F(StatusServerTest, AnAddressInUseIsAnError) {
  start("");
  auto address = parse_listen_address("127.0.0.1:" + std::to_string(server_->port()));
  ASSERT_TRUE(address);
  auto second = StatusServer::start(*address, "", board_);
  ASSERT_FALSE(second);
  EXPECT_NE(second.error().message.find("status page on 127.0.0.1:" + std::to_string(server_->port()) + ": bind"),
            std::string::npos)
      << second.error().message;
}

// ---- end to end -------------------------------------------------------------------

TEST(StatusEndToEnd, StfxRunServesItsStatusWhilePlaying) {
  test::ScratchDir dir;
  const std::string config = dir.file("piece.toml");
  test::write_file(config, "[source]\nspec = \"virtual:walker?size=64x48&fps=30\"\n[buffer]\nframes = 8\n"
                           "[[scene]]\nname = \"walk\"\nduration = 60\n"
                           "[status]\nlisten = \"127.0.0.1:0\"\ntoken = \"" + kToken + "\"\n");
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
  const std::string body = body_of(http(p, "GET /status?token=" + kToken + " HTTP/1.0\r\n\r\n"));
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
