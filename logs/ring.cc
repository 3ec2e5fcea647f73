#include "logs/ring.h"

namespace roost::logs {

ByteRing::ByteRing(size_t capacity) {
  cap_ = 4096;
  while (cap_ < capacity) cap_ <<= 1;
  buf_.reset(new char[cap_]);
}

char* ByteRing::Reserve(size_t n) {
  n = (n + 7) & ~size_t{7};
  if (n < 8 || n > cap_ / 2) return nullptr;
  const uint64_t head = head_.load(std::memory_order_relaxed);
  const size_t pos = head & (cap_ - 1);
  const size_t contiguous = cap_ - pos;
  const size_t need = contiguous < n ? contiguous + n : n;
  if (cap_ - (head - cached_tail_) < need) {
    cached_tail_ = tail_.load(std::memory_order_acquire);
    if (cap_ - (head - cached_tail_) < need) return nullptr;
  }
  uint64_t at = head;
  if (contiguous < n) {
    std::memset(buf_.get() + pos, 0, 4);  // skip marker: length 0 means "continue at start"
    at += contiguous;
  }
  pending_head_ = at + n;
  const size_t used_after = pending_head_ - cached_tail_;
  if (used_after > high_water_) high_water_ = used_after;
  return buf_.get() + (at & (cap_ - 1));
}

void ByteRing::Commit() { head_.store(pending_head_, std::memory_order_release); }

const char* ByteRing::Peek() {
  uint64_t tail = tail_.load(std::memory_order_relaxed);
  const uint64_t head = head_.load(std::memory_order_acquire);
  if (tail == head) return nullptr;
  size_t pos = tail & (cap_ - 1);
  if (LenAt(buf_.get() + pos) == 0) {  // skip marker
    tail += cap_ - pos;
    tail_.store(tail, std::memory_order_release);
    if (tail == head) return nullptr;
    pos = 0;
  }
  peek_len_ = (LenAt(buf_.get() + pos) + 7) & ~uint64_t{7};
  return buf_.get() + pos;
}

void ByteRing::Release() {
  tail_.store(tail_.load(std::memory_order_relaxed) + peek_len_, std::memory_order_release);
}

}  // namespace roost::logs
