// A byte-stream connection to another process (TCP or UDP), for drivers whose device talks
// continuously: the HIL link (issue 21) carries HIL_SENSOR at 1 kHz one way and actuator
// outputs the other, which does not suit the I/O facility's one-job-at-a-time queue.
//
// A reader thread owns the receiving side and pushes what arrives into a single-producer,
// single-consumer byte ring; a writer thread drains a second ring onto the socket. The tick
// thread only copies bytes in and out of the rings (`Read`, `Write`): no lock, no allocation,
// never a wait. What the driver makes of the bytes enters the stack through the input boundary
// at the tick it drained them, and is recorded, so a replay needs no socket.
//
// Opening (listen and accept, or connect with retries) blocks and happens before the first
// tick. Failures after that are reported in `stats()` (closed, error), never thrown.
//   tcp://HOST:PORT   stream; one peer
//   udp://HOST:PORT   datagrams; each Write is one datagram. Listening binds PORT and answers
//                     the first peer heard from; connecting sends to HOST:PORT.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace roost {

struct StreamUrl {
  bool udp = false;
  std::string host;
  int port = 0;
  std::string text;  // as given, for messages
};
// Throws ConfigError naming the URL when it is not tcp:// or udp:// with a host and a port.
StreamUrl ParseStreamUrl(const std::string& url);
// The same scheme and host on another port (the HIL link's side streams).
StreamUrl WithPort(const StreamUrl& u, int port);

// Fixed-capacity single-producer single-consumer byte ring. Capacity is rounded up to a power
// of two and allocated once.
class ByteRing {
 public:
  explicit ByteRing(size_t capacity);
  // Producer: all n bytes or none.
  bool Push(const uint8_t* p, size_t n) { return Push(p, n, nullptr, 0); }
  // Producer: a then b, published together (a consumer never sees a without b), or neither.
  bool Push(const uint8_t* a, size_t na, const uint8_t* b, size_t nb);
  // Consumer: up to cap bytes; returns how many.
  size_t Pop(uint8_t* out, size_t cap);
  // Consumer: bytes readable now.
  size_t Readable() const;
  size_t capacity() const { return buf_.size(); }

 private:
  std::vector<uint8_t> buf_;
  size_t mask_;
  std::atomic<uint64_t> head_{0};  // written by the producer
  std::atomic<uint64_t> tail_{0};  // written by the consumer
};

class StreamEndpoint {
 public:
  enum class Role { kListen, kConnect };
  struct Options {
    size_t rx_bytes = size_t{1} << 20;
    size_t tx_bytes = size_t{1} << 20;
    double open_timeout_s = 30.0;  // accept, or connect retries
  };
  struct Stats {
    uint64_t rx_bytes = 0;
    uint64_t tx_bytes = 0;
    uint64_t rx_datagrams = 0;      // UDP
    uint64_t tx_messages = 0;
    uint64_t tx_dropped = 0;        // Write refused: the transmit ring was full
    uint64_t rx_dropped = 0;        // UDP datagrams dropped: the receive ring was full
    uint64_t rx_stalls = 0;         // TCP: the reader waited for room in the receive ring
    bool closed = false;            // the peer closed, or the socket failed
    std::string error;              // why, when it failed
  };

  // Blocks until connected (or the timeout); throws ConfigError naming the URL on failure.
  static std::unique_ptr<StreamEndpoint> Open(const StreamUrl& url, Role role, const Options& o);
  ~StreamEndpoint();
  StreamEndpoint(const StreamEndpoint&) = delete;
  StreamEndpoint& operator=(const StreamEndpoint&) = delete;

  // Tick thread. Never blocks.
  size_t Read(uint8_t* out, size_t cap) { return rx_.Pop(out, cap); }
  // Before the tick loop (a handshake): waits until `bytes` can be read, up to timeout_s.
  bool WaitReadable(size_t bytes, double timeout_s);
  // Tick thread. Queues one message (a datagram on UDP); false, counted, when the ring is full.
  bool Write(const uint8_t* p, size_t n);
  // Any thread. Waits until what was written so far has left (or the link closed), up to
  // timeout_s; for shutdown.
  bool Flush(double timeout_s);
  Stats stats() const;
  const StreamUrl& url() const { return url_; }
  // Wall time (CLOCK_MONOTONIC ns) of the latest receive, for tools that measure latency.
  int64_t last_rx_wall_ns() const { return last_rx_wall_ns_.load(std::memory_order_acquire); }

 private:
  StreamEndpoint(const StreamUrl& url, int fd, const Options& o);
  void ReaderLoop();
  void WriterLoop();
  void Fail(const std::string& why);

  StreamUrl url_;
  int fd_ = -1;
  int wake_fd_ = -1;  // eventfd: Write wakes the writer
  ByteRing rx_, tx_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> closed_{false};
  std::atomic<bool> udp_peer_known_{false};
  std::atomic<uint64_t> rx_bytes_{0}, tx_bytes_{0}, rx_datagrams_{0}, tx_messages_{0}, tx_dropped_{0},
      rx_dropped_{0}, rx_stalls_{0}, queued_{0}, sent_{0};
  std::atomic<int64_t> last_rx_wall_ns_{0};
  // Written once, by the first thread to fail (error_set_), then published by error_ready_.
  std::string error_;
  std::atomic<bool> error_set_{false}, error_ready_{false};
  // UDP, listening: the first peer heard from (sockaddr_storage bytes).
  alignas(8) uint8_t peer_[128] = {};
  uint32_t peer_len_ = 0;
  std::thread reader_, writer_;
};

}  // namespace roost
