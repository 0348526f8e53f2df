// OSC/TUIO presence over real UDP on loopback: a liblo client sends, the
// server's thread receives; visitors appear, move, leave and time out;
// malformed messages are ignored and counted; the default bind is loopback.
#include <gtest/gtest.h>
#include <lo/lo.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <thread>

#include "osc/osc_presence.h"

namespace stfx {
namespace {

using namespace std::chrono_literals;

OscConfig test_config(double timeout = 5.0) {
  OscConfig config;
  config.port = 0;  // the OS chooses: tests never collide on a port
  config.timeout = timeout;
  return config;
}

// Polls until `done` holds or 2 s pass; UDP on loopback takes microseconds,
// the deadline only bounds a failure.
bool eventually(const std::function<bool()>& done) {
  const auto deadline = std::chrono::steady_clock::now() + 2s;
  while (std::chrono::steady_clock::now() < deadline) {
    if (done()) return true;
    std::this_thread::sleep_for(1ms);
  }
  return done();
}

class Client {
 public:
  explicit Client(int port) : address_(lo_address_new("127.0.0.1", std::to_string(port).c_str())) {}
  ~Client() { lo_address_free(address_); }
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;
  lo_address get() const { return address_; }

 private:
  lo_address address_;
};

const Visitor* find_id(const PresenceSnapshot& s, int id) {
  for (std::size_t i = 0; i < s.count; ++i) {
    if (s.visitors[i].id == id) return &s.visitors[i];
  }
  return nullptr;
}

struct Fixture {
  std::unique_ptr<OscPresence> osc;
  PresenceSnapshot snapshot;
  const PresenceSnapshot& now() {
    osc->current(0.0, snapshot);
    return snapshot;
  }
  // Waits until `accepted + ignored` reaches `messages` (they arrive in order).
  bool handled(std::uint64_t messages) {
    return eventually([&] {
      const auto s = osc->stats();
      return s.accepted + s.ignored >= messages;
    });
  }
};

Fixture open_fixture(double timeout = 5.0) {
  auto osc = make_osc_presence(test_config(timeout));
  EXPECT_TRUE(osc.has_value()) << osc.error().message;
  Fixture f;
  if (osc) f.osc = std::move(*osc);
  return f;
}

TEST(PresenceOsc, VisitorMessagesMoveThePresence) {
  Fixture f = open_fixture();
  ASSERT_TRUE(f.osc);
  ASSERT_GT(f.osc->port(), 0);
  Client client(f.osc->port());
  EXPECT_EQ(f.now().count, 0u);

  ASSERT_GT(lo_send(client.get(), "/stfx/visitor", "iff", 7, 0.25f, 0.75f), 0);
  ASSERT_TRUE(eventually([&] { return f.now().count == 1; }));
  EXPECT_EQ(f.snapshot.visitors[0].id, 7);
  EXPECT_FLOAT_EQ(f.snapshot.visitors[0].x, 0.25f);
  EXPECT_FLOAT_EQ(f.snapshot.visitors[0].y, 0.75f);
  EXPECT_FLOAT_EQ(f.snapshot.visitors[0].weight, 1.0f);

  lo_send(client.get(), "/stfx/visitor", "ifff", 7, 0.5f, 0.5f, 0.25f);  // moves, with a weight
  lo_send(client.get(), "/stfx/visitor", "ifff", 8, 0.9f, 0.1f, 2.0f);   // weight clamped
  ASSERT_TRUE(f.handled(3));
  const Visitor* seven = find_id(f.now(), 7);
  const Visitor* eight = find_id(f.snapshot, 8);
  ASSERT_NE(seven, nullptr);
  ASSERT_NE(eight, nullptr);
  EXPECT_FLOAT_EQ(seven->x, 0.5f);
  EXPECT_FLOAT_EQ(seven->weight, 0.25f);
  EXPECT_FLOAT_EQ(eight->weight, 1.0f);

  lo_send(client.get(), "/stfx/leave", "i", 7);
  ASSERT_TRUE(f.handled(4));
  EXPECT_EQ(f.now().count, 1u);
  EXPECT_EQ(find_id(f.snapshot, 7), nullptr);

  lo_send(client.get(), "/stfx/clear", "");
  ASSERT_TRUE(f.handled(5));
  EXPECT_EQ(f.now().count, 0u);
  EXPECT_EQ(f.osc->stats().accepted, 5u);
  EXPECT_EQ(f.osc->stats().ignored, 0u);
}

TEST(PresenceOsc, TuioCursorsSetAndAlive) {
  Fixture f = open_fixture();
  ASSERT_TRUE(f.osc);
  Client client(f.osc->port());
  lo_send(client.get(), "/tuio/2Dcur", "sifffff", "set", 3, 0.1f, 0.2f, 0.0f, 0.0f, 0.0f);
  lo_send(client.get(), "/tuio/2Dcur", "sifffff", "set", 4, 0.6f, 0.7f, 0.1f, 0.0f, 0.0f);
  lo_send(client.get(), "/tuio/2Dcur", "sii", "alive", 3, 4);
  lo_send(client.get(), "/tuio/2Dcur", "si", "fseq", 100);
  ASSERT_TRUE(f.handled(4));
  EXPECT_EQ(f.now().count, 2u);
  const Visitor* four = find_id(f.snapshot, 4);
  ASSERT_NE(four, nullptr);
  EXPECT_FLOAT_EQ(four->x, 0.6f);
  EXPECT_FLOAT_EQ(four->y, 0.7f);

  lo_send(client.get(), "/tuio/2Dcur", "si", "alive", 4);  // cursor 3 lifted
  lo_send(client.get(), "/tuio/2Dcur", "si", "fseq", 101);
  ASSERT_TRUE(f.handled(6));
  ASSERT_EQ(f.now().count, 1u);
  EXPECT_EQ(f.snapshot.visitors[0].id, 4);

  lo_send(client.get(), "/tuio/2Dcur", "s", "alive");  // nobody
  ASSERT_TRUE(f.handled(7));
  EXPECT_EQ(f.now().count, 0u);
  EXPECT_EQ(f.osc->stats().accepted, 7u);
  EXPECT_EQ(f.osc->stats().ignored, 0u);
}

TEST(PresenceOsc, MalformedMessagesAreIgnoredAndCounted) {
  Fixture f = open_fixture();
  ASSERT_TRUE(f.osc);
  Client client(f.osc->port());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  lo_send(client.get(), "/stfx/visitor", "sff", "seven", 0.5f, 0.5f);                   // wrong type
  lo_send(client.get(), "/stfx/visitor", "idd", 1, 0.5, 0.5);                           // doubles, not floats
  lo_send(client.get(), "/stfx/visitor", "if", 1, 0.5f);                                // missing y
  lo_send(client.get(), "/stfx/visitor", "iff", 1, 1.5f, 0.5f);                         // x out of range
  lo_send(client.get(), "/stfx/visitor", "iff", 1, 0.5f, -0.01f);                       // y out of range
  lo_send(client.get(), "/stfx/visitor", "iff", 1, nan, 0.5f);                          // NaN
  lo_send(client.get(), "/stfx/visitor", "ifff", 1, 0.5f, 0.5f, nan);                   // NaN weight
  lo_send(client.get(), "/stfx/leave", "");                                             // missing id
  lo_send(client.get(), "/stfx/clear", "i", 3);                                         // extra argument
  lo_send(client.get(), "/stfx/visitors", "iff", 1, 0.5f, 0.5f);                        // unknown path
  lo_send(client.get(), "/tuio/2Dcur", "sifff", "set", 1, 0.5f, 0.5f, 0.f);             // short set
  lo_send(client.get(), "/tuio/2Dcur", "sifffff", "set", 1, 2.f, 0.5f, 0.f, 0.f, 0.f);  // x out of range
  lo_send(client.get(), "/tuio/2Dcur", "sis", "alive", 1, "two");                       // not an id
  lo_send(client.get(), "/tuio/2Dcur", "s", "source");                                  // unknown command
  lo_send(client.get(), "/tuio/2Dcur", "i", 5);                                         // no command
  constexpr std::uint64_t kBad = 15;
  lo_send(client.get(), "/stfx/visitor", "iff", 2, 0.5f, 0.5f);  // one good one last
  ASSERT_TRUE(f.handled(kBad + 1));
  EXPECT_EQ(f.osc->stats().ignored, kBad);
  EXPECT_EQ(f.osc->stats().accepted, 1u);
  ASSERT_EQ(f.now().count, 1u);
  EXPECT_EQ(f.snapshot.visitors[0].id, 2);
}

TEST(PresenceOsc, VisitorsTimeOut) {
  Fixture f = open_fixture(0.2);
  ASSERT_TRUE(f.osc);
  Client client(f.osc->port());
  lo_send(client.get(), "/stfx/visitor", "iff", 1, 0.5f, 0.5f);
  ASSERT_TRUE(eventually([&] { return f.now().count == 1; }));
  const auto seen = std::chrono::steady_clock::now();
  ASSERT_TRUE(eventually([&] { return f.now().count == 0; }));
  EXPECT_GE(std::chrono::steady_clock::now() - seen, 150ms);
}

TEST(PresenceOsc, TableIsFixedSize) {
  Fixture f = open_fixture();
  ASSERT_TRUE(f.osc);
  Client client(f.osc->port());
  const int n = static_cast<int>(PresenceSnapshot::kMaxVisitors) + 2;
  for (int id = 1; id <= n; ++id) lo_send(client.get(), "/stfx/visitor", "iff", id, 0.5f, 0.5f);
  ASSERT_TRUE(f.handled(static_cast<std::uint64_t>(n)));
  EXPECT_EQ(f.now().count, PresenceSnapshot::kMaxVisitors);
  EXPECT_EQ(f.osc->stats().ignored, 2u);  // the newcomers, not the ones there
}

// The local address of our UDP socket, as /proc/net/udp{,6} lists it.
std::string bound_address(int port) {
  char port_hex[8];
  std::snprintf(port_hex, sizeof port_hex, "%04X", port);
  for (const char* table : {"/proc/net/udp", "/proc/net/udp6"}) {
    std::ifstream in(table);
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      std::istringstream fields(line);
      std::string slot, local;
      fields >> slot >> local;
      const auto colon = local.rfind(':');
      if (colon != std::string::npos && local.substr(colon + 1) == port_hex) return local.substr(0, colon);
    }
  }
  return "";
}

TEST(PresenceOsc, BindsToLoopbackByDefault) {
  EXPECT_EQ(OscConfig{}.address, "127.0.0.1");
  Fixture f = open_fixture();
  ASSERT_TRUE(f.osc);
  EXPECT_EQ(bound_address(f.osc->port()), "0100007F");  // 127.0.0.1, little-endian hex
}

TEST(PresenceOsc, PortInUseAndBadAddressAreBadInput) {
  Fixture f = open_fixture();
  ASSERT_TRUE(f.osc);
  OscConfig same = test_config();
  same.port = f.osc->port();
  auto busy = make_osc_presence(same);
  ASSERT_FALSE(busy.has_value());
  EXPECT_EQ(busy.error().kind, ErrorKind::BadInput);
  EXPECT_NE(busy.error().message.find("127.0.0.1:" + std::to_string(same.port)), std::string::npos)
      << busy.error().message;

  OscConfig bad = test_config();
  bad.address = "300.1.2.3";
  auto unresolved = make_osc_presence(bad);
  ASSERT_FALSE(unresolved.has_value());
  EXPECT_EQ(unresolved.error().kind, ErrorKind::BadInput);
  EXPECT_NE(unresolved.error().message.find("300.1.2.3"), std::string::npos) << unresolved.error().message;

  OscConfig foreign = test_config();
  foreign.address = "192.0.2.1";  // TEST-NET-1: not an address of this machine
  auto not_local = make_osc_presence(foreign);
  ASSERT_FALSE(not_local.has_value());
  EXPECT_NE(not_local.error().message.find("192.0.2.1"), std::string::npos) << not_local.error().message;
}

TEST(PresenceOsc, StartsAndStopsRepeatedly) {
  for (int i = 0; i < 20; ++i) {
    Fixture f = open_fixture();
    ASSERT_TRUE(f.osc);
    Client client(f.osc->port());
    lo_send(client.get(), "/stfx/visitor", "iff", 1, 0.5f, 0.5f);
    ASSERT_TRUE(f.handled(1));
  }
}

}  // namespace
}  // namespace stfx
