// A single-producer, single-consumer byte ring: the tick thread appends log entries without
// locks, waits or allocation; the writer thread drains them. Entries are contiguous (a skip
// marker pads the end of the buffer when an entry would wrap) and 8-byte aligned.
#pragma once

#include <atomic>
#include <cstdint>
#include <cstring>
#include <memory>

namespace roost::logs {

class ByteRing {
 public:
  explicit ByteRing(size_t capacity);  // rounded up to a power of two, at least 4 KiB

  // Producer: a contiguous block of n bytes (n rounded up to 8), or nullptr when the ring lacks
  // the space (the caller counts a drop). Commit() publishes the block.
  char* Reserve(size_t n);
  void Commit();

  // Consumer: the next entry (its first 4 bytes hold its length, which the producer wrote), or
  // nullptr when empty. Release() frees it.
  const char* Peek();
  void Release();

  size_t capacity() const { return cap_; }
  size_t used() const { return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire); }
  size_t high_water() const { return high_water_; }

 private:
  static uint32_t LenAt(const char* p) {
    uint32_t n;
    std::memcpy(&n, p, 4);
    return n;
  }
  std::unique_ptr<char[]> buf_;
  size_t cap_;
  std::atomic<uint64_t> head_{0};  // written by the producer
  std::atomic<uint64_t> tail_{0};  // written by the consumer
  // Producer-local.
  uint64_t pending_head_ = 0;
  uint64_t cached_tail_ = 0;
  size_t high_water_ = 0;
  // Consumer-local.
  uint64_t peek_len_ = 0;
};

}  // namespace roost::logs
