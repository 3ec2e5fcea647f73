// Typed ports: a module's view of the channels the graph wires it to.
#pragma once

#include <cassert>

#include "runtime/message.h"
#include "runtime/time.h"

namespace roost {

template <Reflected T>
class Input {
 public:
  // Latest value on the connected channel (value-initialised until the producer first writes).
  const T& Get() const { return ch_->value; }
  // Number of writes so far; a change since the last step means a fresh sample.
  int64_t seq() const { return ch_->seq(); }
  bool ever_written() const { return ch_->seq() > 0; }
  bool connected() const { return ch_ != nullptr; }

 private:
  friend class ModuleInit;
  friend class Graph;
  const TypedChannel<T>* ch_ = nullptr;
};

template <Reflected T>
class Output {
 public:
  void Write(const T& value, const TickContext& ctx) {
    ch_->value = value;
    ch_->MarkWritten(ctx.tick);
  }
  // In-place write for large messages: fill Mutable(), then Commit().
  T& Mutable() { return ch_->value; }
  void Commit(const TickContext& ctx) { ch_->MarkWritten(ctx.tick); }
  const T& Last() const { return ch_->value; }

 private:
  friend class ModuleInit;
  friend class Graph;
  TypedChannel<T>* ch_ = nullptr;
};

}  // namespace roost
