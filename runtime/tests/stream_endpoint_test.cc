// The stream endpoint: the byte ring, URLs, and TCP and UDP over loopback.
#include "runtime/stream_endpoint.h"

#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <future>
#include <numeric>
#include <thread>

#include "runtime/config_error.h"

namespace roost {
namespace {

TEST(ByteRing, WrapsAroundAndRefusesWhatDoesNotFit) {
  ByteRing r(64);
  std::vector<uint8_t> a(40), out(64);
  std::iota(a.begin(), a.end(), 0);
  for (int round = 0; round < 10; ++round) {  // 400 bytes through 64: wraps many times
    ASSERT_TRUE(r.Push(a.data(), a.size()));
    EXPECT_FALSE(r.Push(a.data(), a.size()));  // 40 more do not fit in the 24 left
    EXPECT_EQ(r.Readable(), 40u);
    ASSERT_EQ(r.Pop(out.data(), out.size()), 40u);
    EXPECT_TRUE(std::equal(a.begin(), a.end(), out.begin()));
  }
  EXPECT_EQ(r.Pop(out.data(), out.size()), 0u);
}

TEST(StreamUrl, ParsesAndNamesTheBadPart) {
  const StreamUrl u = ParseStreamUrl("tcp://127.0.0.1:4560");
  EXPECT_FALSE(u.udp);
  EXPECT_EQ(u.host, "127.0.0.1");
  EXPECT_EQ(u.port, 4560);
  EXPECT_TRUE(ParseStreamUrl("udp://localhost:14550").udp);
  EXPECT_EQ(WithPort(u, 4561).text, "tcp://127.0.0.1:4561");
  for (const char* bad : {"127.0.0.1:4560", "tcp://127.0.0.1", "tcp://:4560", "tcp://h:0", "tcp://h:70000",
                          "tcp://h:12x", "serial:///dev/ttyS0"}) {
    try {
      ParseStreamUrl(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  }
}

// A free port on loopback for this test (bound, read back, released).
int FreePort(bool udp) {
  const int fd = socket(AF_INET, udp ? SOCK_DGRAM : SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  const int port = ntohs(a.sin_port);
  close(fd);
  return port;
}

// Reads until `want` bytes came, the peer closed with nothing left, or 5 s without a byte.
std::vector<uint8_t> ReadAll(StreamEndpoint* e, size_t want) {
  std::vector<uint8_t> got;
  uint8_t buf[4096];
  EXPECT_TRUE(e->WaitReadable(1, 5.0) || want == 0);
  for (int idle = 0; idle < 5000 && got.size() < want;) {
    const size_t n = e->Read(buf, sizeof buf);
    got.insert(got.end(), buf, buf + n);
    if (n > 0) {
      idle = 0;
      continue;
    }
    if (e->stats().closed && !e->WaitReadable(1, 0.0)) break;
    ++idle;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return got;
}

TEST(StreamEndpoint, TcpCarriesEveryByteInOrderBothWays) {
  const StreamUrl url = ParseStreamUrl("tcp://127.0.0.1:" + std::to_string(FreePort(false)));
  StreamEndpoint::Options o;
  o.open_timeout_s = 5;
  auto server = std::async(std::launch::async, [&] { return StreamEndpoint::Open(url, StreamEndpoint::Role::kListen, o); });
  auto client = StreamEndpoint::Open(url, StreamEndpoint::Role::kConnect, o);
  auto srv = server.get();
  std::vector<uint8_t> sent;
  for (int m = 0; m < 2000; ++m) {  // 2000 messages of 1..200 bytes
    std::vector<uint8_t> msg(1 + m % 200);
    for (size_t k = 0; k < msg.size(); ++k) msg[k] = static_cast<uint8_t>(m * 7 + k);
    ASSERT_TRUE(client->Write(msg.data(), msg.size()));
    sent.insert(sent.end(), msg.begin(), msg.end());
  }
  EXPECT_EQ(ReadAll(srv.get(), sent.size()), sent);
  const uint8_t back[3] = {1, 2, 3};
  ASSERT_TRUE(srv->Write(back, 3));
  EXPECT_EQ(ReadAll(client.get(), 3), std::vector<uint8_t>(back, back + 3));
  EXPECT_TRUE(client->Flush(2.0));
  EXPECT_EQ(client->stats().tx_messages, 2000u);
  EXPECT_EQ(client->stats().tx_dropped, 0u);
  EXPECT_FALSE(srv->stats().closed);
  client.reset();  // the peer goes away: the other end says so, and Write refuses (counted)
  for (int i = 0; i < 2000 && !srv->stats().closed; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_TRUE(srv->stats().closed);
  EXPECT_NE(srv->stats().error.find("closed"), std::string::npos) << srv->stats().error;
  EXPECT_FALSE(srv->Write(back, 3));
  EXPECT_EQ(srv->stats().tx_dropped, 1u);
}

// The writer thread drains while the tick thread writes, through many wrap-arounds, and every
// byte arrives in order. (It does not reproduce the half-published message of 1e605f1 on an idle
// machine: that needed the tick thread preempted between two pushes, seen only under load. The
// fix is structural, one publication per message.)
TEST(StreamEndpoint, HundredsOfThousandsOfMessagesArriveWholeWhileTheWriterDrains) {
  const StreamUrl url = ParseStreamUrl("tcp://127.0.0.1:" + std::to_string(FreePort(false)));
  StreamEndpoint::Options o;
  o.open_timeout_s = 5;
  o.tx_bytes = 1 << 16;  // small: wraps often, and the writer keeps up just behind the producer
  auto server = std::async(std::launch::async, [&] { return StreamEndpoint::Open(url, StreamEndpoint::Role::kListen, o); });
  auto client = StreamEndpoint::Open(url, StreamEndpoint::Role::kConnect, o);
  auto srv = server.get();
  constexpr int kMessages = 300000;
  std::vector<uint8_t> sent;
  sent.reserve(kMessages * 40);
  auto reader = std::async(std::launch::async, [&] { return ReadAll(srv.get(), size_t{0} - 1); });
  for (int m = 0; m < kMessages; ++m) {
    uint8_t msg[64];
    const size_t len = 1 + static_cast<size_t>(m * 31 % 63);
    for (size_t k = 0; k < len; ++k) msg[k] = static_cast<uint8_t>(m + k * 13);
    while (!client->Write(msg, len)) std::this_thread::yield();  // full: the writer catches up
    sent.insert(sent.end(), msg, msg + len);
  }
  ASSERT_TRUE(client->Flush(10.0));
  client.reset();  // closes: the reader's ReadAll ends once the bytes stop
  const std::vector<uint8_t> got = reader.get();
  ASSERT_EQ(got.size(), sent.size());
  EXPECT_TRUE(got == sent);
}

TEST(StreamEndpoint, AFullTransmitRingRefusesAndCounts) {
  const StreamUrl url = ParseStreamUrl("tcp://127.0.0.1:" + std::to_string(FreePort(false)));
  StreamEndpoint::Options o;
  o.open_timeout_s = 5;
  o.tx_bytes = 4096;
  auto server = std::async(std::launch::async, [&] { return StreamEndpoint::Open(url, StreamEndpoint::Role::kListen, o); });
  auto client = StreamEndpoint::Open(url, StreamEndpoint::Role::kConnect, o);
  auto srv = server.get();
  std::vector<uint8_t> big(8000, 0x55);
  EXPECT_FALSE(client->Write(big.data(), big.size()));  // larger than the ring: refused whole
  EXPECT_EQ(client->stats().tx_dropped, 1u);
}

TEST(StreamEndpoint, UdpListenerAnswersTheFirstPeer) {
  const StreamUrl url = ParseStreamUrl("udp://127.0.0.1:" + std::to_string(FreePort(true)));
  StreamEndpoint::Options o;
  auto srv = StreamEndpoint::Open(url, StreamEndpoint::Role::kListen, o);
  auto cli = StreamEndpoint::Open(url, StreamEndpoint::Role::kConnect, o);
  const uint8_t hello[5] = {'h', 'e', 'l', 'l', 'o'};
  ASSERT_TRUE(cli->Write(hello, 5));
  EXPECT_EQ(ReadAll(srv.get(), 5), std::vector<uint8_t>(hello, hello + 5));
  const uint8_t reply[2] = {'o', 'k'};
  ASSERT_TRUE(srv->Write(reply, 2));
  EXPECT_EQ(ReadAll(cli.get(), 2), std::vector<uint8_t>(reply, reply + 2));
  EXPECT_EQ(srv->stats().rx_datagrams, 1u);
}

TEST(StreamEndpoint, NoPeerIsAnErrorNamingTheUrl) {
  const StreamUrl url = ParseStreamUrl("tcp://127.0.0.1:" + std::to_string(FreePort(false)));
  StreamEndpoint::Options o;
  o.open_timeout_s = 0.2;
  try {
    StreamEndpoint::Open(url, StreamEndpoint::Role::kConnect, o);
    ADD_FAILURE() << "connected to nobody";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(url.text), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace roost
