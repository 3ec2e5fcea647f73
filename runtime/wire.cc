#include "runtime/wire.h"

#include <deque>

namespace roost::wire {

std::vector<RawField>& ScratchFields(int depth) {
  // A deque: growing it for a deeper level keeps the outer levels' lists where they are.
  thread_local std::deque<std::vector<RawField>> pool;
  while (static_cast<int>(pool.size()) <= depth) pool.emplace_back();
  return pool[depth];
}

int& DecodeDepth() {
  thread_local int depth = 0;
  return depth;
}

bool SplitFields(std::string_view s, std::vector<RawField>* fields) {
  Reader rd(s);
  while (!rd.done()) {
    uint64_t tag;
    if (!rd.Varint(&tag)) return false;
    RawField r{static_cast<int>(tag >> 3), static_cast<int>(tag & 7), 0, {}};
    if (r.number <= 0) return false;
    switch (r.wire_type) {
      case 0:
        if (!rd.Varint(&r.varint)) return false;
        break;
      case 1:
      case 5: {
        std::string_view b;
        if (!rd.Bytes(r.wire_type == 1 ? 8 : 4, &b)) return false;
        std::memcpy(&r.varint, b.data(), b.size());
        break;
      }
      case 2: {
        uint64_t n;
        if (!rd.Varint(&n) || !rd.Bytes(n, &r.data)) return false;
        break;
      }
      default:
        return false;
    }
    fields->push_back(r);
  }
  return true;
}

}  // namespace roost::wire
