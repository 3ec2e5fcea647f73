// Test hook: counts global operator new calls on this thread while a ScopedAllocCounter is
// alive. Linking roost_alloc_counter replaces the global allocation functions of the binary.
#pragma once

#include <cstdint>

namespace roost::testing {

int64_t AllocationsOnThisThread();

class ScopedAllocCounter {
 public:
  ScopedAllocCounter() : start_(AllocationsOnThisThread()) {}
  int64_t count() const { return AllocationsOnThisThread() - start_; }

 private:
  int64_t start_;
};

}  // namespace roost::testing
