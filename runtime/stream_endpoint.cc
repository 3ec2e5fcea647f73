#include "runtime/stream_endpoint.h"

#include <arpa/inet.h>
#include <errno.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>

#include "runtime/config_error.h"
#include "runtime/wall_clock.h"

namespace roost {
namespace {

size_t RoundUpPow2(size_t n) {
  size_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

std::string Errno(const char* what) { return std::string(what) + ": " + std::strerror(errno); }

addrinfo* Resolve(const StreamUrl& u, bool passive) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = u.udp ? SOCK_DGRAM : SOCK_STREAM;
  if (passive) hints.ai_flags = AI_PASSIVE;
  addrinfo* res = nullptr;
  const std::string port = std::to_string(u.port);
  const int rc = getaddrinfo(u.host.c_str(), port.c_str(), &hints, &res);
  if (rc != 0 || res == nullptr) {
    throw ConfigError(u.text + ": cannot resolve '" + u.host + "': " + gai_strerror(rc));
  }
  return res;
}

void SleepMs(int ms) { poll(nullptr, 0, ms); }

}  // namespace

StreamUrl ParseStreamUrl(const std::string& url) {
  StreamUrl u;
  u.text = url;
  std::string rest;
  if (url.rfind("tcp://", 0) == 0) {
    rest = url.substr(6);
  } else if (url.rfind("udp://", 0) == 0) {
    u.udp = true;
    rest = url.substr(6);
  } else {
    throw ConfigError(url + ": expected tcp://HOST:PORT or udp://HOST:PORT");
  }
  const size_t colon = rest.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == rest.size()) {
    throw ConfigError(url + ": expected a host and a port (tcp://127.0.0.1:4560)");
  }
  u.host = rest.substr(0, colon);
  const std::string port = rest.substr(colon + 1);
  char* end = nullptr;
  const long p = std::strtol(port.c_str(), &end, 10);
  if (*end != '\0' || p < 1 || p > 65535) throw ConfigError(url + ": port '" + port + "' is not 1-65535");
  u.port = static_cast<int>(p);
  return u;
}

StreamUrl WithPort(const StreamUrl& u, int port) {
  if (port < 1 || port > 65535) throw ConfigError(u.text + ": no port " + std::to_string(port) + " beside it");
  StreamUrl v = u;
  v.port = port;
  v.text = std::string(u.udp ? "udp://" : "tcp://") + u.host + ":" + std::to_string(port);
  return v;
}

ByteRing::ByteRing(size_t capacity) : buf_(RoundUpPow2(capacity < 64 ? 64 : capacity)), mask_(buf_.size() - 1) {}

bool ByteRing::Push(const uint8_t* a, size_t na, const uint8_t* b, size_t nb) {
  const uint64_t head = head_.load(std::memory_order_relaxed);
  const uint64_t tail = tail_.load(std::memory_order_acquire);
  if (buf_.size() - (head - tail) < na + nb) return false;
  auto copy = [this](uint64_t at_pos, const uint8_t* p, size_t n) {
    const size_t at = at_pos & mask_;
    const size_t first = std::min(n, buf_.size() - at);
    std::memcpy(buf_.data() + at, p, first);
    std::memcpy(buf_.data(), p + first, n - first);
  };
  copy(head, a, na);
  if (nb > 0) copy(head + na, b, nb);
  head_.store(head + na + nb, std::memory_order_release);  // one publication for both
  return true;
}

size_t ByteRing::Pop(uint8_t* out, size_t cap) {
  const uint64_t tail = tail_.load(std::memory_order_relaxed);
  const uint64_t head = head_.load(std::memory_order_acquire);
  const size_t n = std::min<size_t>(cap, head - tail);
  const size_t at = tail & mask_;
  const size_t first = std::min(n, buf_.size() - at);
  std::memcpy(out, buf_.data() + at, first);
  std::memcpy(out + first, buf_.data(), n - first);
  tail_.store(tail + n, std::memory_order_release);
  return n;
}

size_t ByteRing::Readable() const {
  return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_relaxed);
}

std::unique_ptr<StreamEndpoint> StreamEndpoint::Open(const StreamUrl& url, Role role, const Options& o) {
  addrinfo* ai = Resolve(url, role == Role::kListen);
  const int64_t deadline = WallClockNs() + static_cast<int64_t>(o.open_timeout_s * 1e9);
  int fd = -1;
  auto fail = [&](const std::string& why) {
    if (fd >= 0) close(fd);
    freeaddrinfo(ai);
    throw ConfigError(url.text + ": " + why);
  };
  if (url.udp) {
    fd = socket(ai->ai_family, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd < 0) fail(Errno("socket"));
    const int rcvbuf = 4 << 20;
    setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
    if (role == Role::kListen) {
      const int one = 1;
      setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
      if (bind(fd, ai->ai_addr, ai->ai_addrlen) != 0) fail(Errno("bind"));
    } else if (connect(fd, ai->ai_addr, ai->ai_addrlen) != 0) {
      fail(Errno("connect"));
    }
  } else if (role == Role::kListen) {
    const int ls = socket(ai->ai_family, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (ls < 0) fail(Errno("socket"));
    const int one = 1;
    setsockopt(ls, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (bind(ls, ai->ai_addr, ai->ai_addrlen) != 0 || listen(ls, 1) != 0) {
      const std::string why = Errno("bind/listen");
      close(ls);
      fail(why);
    }
    for (;;) {
      const int64_t left_ms = (deadline - WallClockNs()) / 1'000'000;
      if (left_ms <= 0) {
        close(ls);
        fail("no peer connected within " + std::to_string(o.open_timeout_s) + " s");
      }
      pollfd p{ls, POLLIN, 0};
      const int rc = poll(&p, 1, static_cast<int>(std::min<int64_t>(left_ms, 1000)));
      if (rc > 0) {
        fd = accept4(ls, nullptr, nullptr, SOCK_CLOEXEC);
        if (fd >= 0) break;
      }
    }
    close(ls);
  } else {
    for (;;) {
      fd = socket(ai->ai_family, SOCK_STREAM | SOCK_CLOEXEC, 0);
      if (fd < 0) fail(Errno("socket"));
      if (connect(fd, ai->ai_addr, ai->ai_addrlen) == 0) break;
      const std::string why = Errno("connect");
      close(fd);
      fd = -1;
      if (WallClockNs() > deadline) fail(why + " (retried for " + std::to_string(o.open_timeout_s) + " s)");
      SleepMs(50);
    }
  }
  if (!url.udp) {
    const int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  }
  freeaddrinfo(ai);
  std::unique_ptr<StreamEndpoint> e(new StreamEndpoint(url, fd, o));
  if (url.udp && role == Role::kConnect) e->udp_peer_known_.store(true);
  e->reader_ = std::thread([p = e.get()] { p->ReaderLoop(); });
  e->writer_ = std::thread([p = e.get()] { p->WriterLoop(); });
  return e;
}

StreamEndpoint::StreamEndpoint(const StreamUrl& url, int fd, const Options& o)
    : url_(url), fd_(fd), wake_fd_(eventfd(0, EFD_CLOEXEC)), rx_(o.rx_bytes), tx_(o.tx_bytes) {}

StreamEndpoint::~StreamEndpoint() {
  stop_.store(true);
  const uint64_t one = 1;
  if (write(wake_fd_, &one, sizeof one) < 0) {
    // The writer also polls with a timeout; it sees stop_ then.
  }
  shutdown(fd_, SHUT_RDWR);
  if (reader_.joinable()) reader_.join();
  if (writer_.joinable()) writer_.join();
  close(fd_);
  close(wake_fd_);
}

void StreamEndpoint::Fail(const std::string& why) {
  bool expected = false;
  if (error_set_.compare_exchange_strong(expected, true)) {
    error_ = why;
    error_ready_.store(true, std::memory_order_release);
  }
  closed_.store(true, std::memory_order_release);
}

bool StreamEndpoint::Write(const uint8_t* p, size_t n) {
  if (url_.udp && n > 65507) {  // over a datagram's limit
    tx_dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  const uint32_t len = static_cast<uint32_t>(n);
  uint8_t hdr[4];
  std::memcpy(hdr, &len, 4);
  // Header and body in one publication: the writer must never see a header whose body is not
  // there yet (it did, under load, and sent stale bytes: the peer's parser skipped 80 kB).
  if (closed_.load(std::memory_order_relaxed) || !tx_.Push(hdr, 4, p, n)) {
    tx_dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  queued_.fetch_add(n + 4, std::memory_order_release);
  const uint64_t one = 1;
  if (write(wake_fd_, &one, sizeof one) < 0) {
    // Cannot fail for a non-saturated eventfd; the writer polls with a timeout anyway.
  }
  return true;
}

bool StreamEndpoint::WaitReadable(size_t bytes, double timeout_s) {
  const int64_t deadline = WallClockNs() + static_cast<int64_t>(timeout_s * 1e9);
  while (rx_.Readable() < bytes) {
    if (closed_.load() || WallClockNs() > deadline) return false;
    SleepMs(1);
  }
  return true;
}

bool StreamEndpoint::Flush(double timeout_s) {
  const int64_t deadline = WallClockNs() + static_cast<int64_t>(timeout_s * 1e9);
  while (sent_.load(std::memory_order_acquire) < queued_.load(std::memory_order_acquire)) {
    if (closed_.load() || WallClockNs() > deadline) return false;
    SleepMs(1);
  }
  return true;
}

StreamEndpoint::Stats StreamEndpoint::stats() const {
  Stats s;
  s.rx_bytes = rx_bytes_.load();
  s.tx_bytes = tx_bytes_.load();
  s.rx_datagrams = rx_datagrams_.load();
  s.tx_messages = tx_messages_.load();
  s.tx_dropped = tx_dropped_.load();
  s.rx_dropped = rx_dropped_.load();
  s.rx_stalls = rx_stalls_.load();
  s.closed = closed_.load(std::memory_order_acquire);
  if (error_ready_.load(std::memory_order_acquire)) s.error = error_;
  return s;
}

void StreamEndpoint::ReaderLoop() {
  std::vector<uint8_t> buf(65536);
  while (!stop_.load(std::memory_order_relaxed)) {
    ssize_t n;
    if (url_.udp) {
      sockaddr_storage from{};
      socklen_t from_len = sizeof from;
      n = recvfrom(fd_, buf.data(), buf.size(), 0, reinterpret_cast<sockaddr*>(&from), &from_len);
      if (n > 0 && !udp_peer_known_.load(std::memory_order_relaxed)) {
        std::memcpy(peer_, &from, std::min<size_t>(from_len, sizeof peer_));
        peer_len_ = from_len;
        udp_peer_known_.store(true, std::memory_order_release);
      }
    } else {
      n = recv(fd_, buf.data(), buf.size(), 0);
    }
    if (n == 0 && !url_.udp) {
      Fail("the peer closed the connection");
      return;
    }
    if (n < 0) {
      if (errno == EINTR) continue;
      if (!stop_.load()) Fail(Errno("recv"));
      return;
    }
    last_rx_wall_ns_.store(WallClockNs(), std::memory_order_release);
    rx_bytes_.fetch_add(static_cast<uint64_t>(n), std::memory_order_relaxed);
    if (url_.udp) {
      rx_datagrams_.fetch_add(1, std::memory_order_relaxed);
      if (!rx_.Push(buf.data(), static_cast<size_t>(n))) rx_dropped_.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    // TCP: nothing may be dropped from a stream; wait for the tick thread to make room.
    bool stalled = false;
    while (!rx_.Push(buf.data(), static_cast<size_t>(n))) {
      if (stop_.load()) return;
      if (!stalled) rx_stalls_.fetch_add(1, std::memory_order_relaxed);
      stalled = true;
      SleepMs(1);
    }
  }
}

void StreamEndpoint::WriterLoop() {
  std::vector<uint8_t> msg(1 << 16);
  while (true) {
    if (tx_.Readable() < 4) {
      if (stop_.load(std::memory_order_relaxed)) return;
      pollfd p{wake_fd_, POLLIN, 0};
      if (poll(&p, 1, 100) > 0) {
        uint64_t v;
        if (read(wake_fd_, &v, sizeof v) < 0) {
          // Spurious: go round.
        }
      }
      continue;
    }
    uint32_t len = 0;
    tx_.Pop(reinterpret_cast<uint8_t*>(&len), 4);
    if (msg.size() < len) msg.resize(len);
    // Header and body were published together: the body is all there.
    tx_.Pop(msg.data(), len);
    if (url_.udp && !udp_peer_known_.load(std::memory_order_acquire)) {
      // Nobody to answer yet: a listening UDP end learns its peer from the first datagram.
      sent_.fetch_add(len + 4, std::memory_order_release);
      tx_dropped_.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    size_t off = 0;
    while (off < len && !closed_.load(std::memory_order_relaxed)) {
      ssize_t n;
      if (url_.udp && peer_len_ != 0) {
        n = sendto(fd_, msg.data(), len, MSG_NOSIGNAL, reinterpret_cast<const sockaddr*>(peer_), peer_len_);
      } else {
        n = send(fd_, msg.data() + off, len - off, MSG_NOSIGNAL);
      }
      if (n < 0) {
        if (errno == EINTR) continue;
        if (url_.udp && (errno == ECONNREFUSED || errno == ENOBUFS)) {
          tx_dropped_.fetch_add(1, std::memory_order_relaxed);  // no listener (yet), or a full queue
          break;
        }
        Fail(Errno("send"));
        break;
      }
      off += url_.udp ? len : static_cast<size_t>(n);
      if (off >= len) {
        tx_bytes_.fetch_add(len, std::memory_order_relaxed);
        tx_messages_.fetch_add(1, std::memory_order_relaxed);
      }
    }
    sent_.fetch_add(len + 4, std::memory_order_release);
  }
}

}  // namespace roost
