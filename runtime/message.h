// Type-erased operations on a reflected message type, so the graph can hold channels of any
// message type, compare types by identity and digest or encode values without knowing them.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "runtime/digest.h"
#include "runtime/reflect.h"
#include "runtime/schema_def.h"
#include "runtime/text.h"
#include "runtime/wire.h"

namespace roost {

class Channel;

struct MessageType {
  std::string_view name;
  uint64_t (*digest)(const void* value);
  void (*encode)(const void* value, std::string* out);
  size_t (*encoded_size)(const void* value);  // allocation-free
  // Encodes into caller memory without allocating; returns the size, or 0 if it does not fit.
  size_t (*encode_fixed)(const void* value, char* buf, size_t cap);
  bool (*decode)(std::string_view bytes, void* value);
  void (*copy)(const void* src, void* dst);
  std::unique_ptr<Channel> (*make_channel)();
  SchemaDef (*schema)();
  std::string (*to_text)(const void* value);
  // First differing field of two values of this type ("" if bit-identical).
  std::string (*first_difference)(const void* a, const void* b);
  // Calls fn(ctx, path, text, number, is_numeric) per scalar leaf (CSV export, summaries).
  double (*leaf_value)(const void* value, int index);
  bool (*all_finite)(const void* value);                  // allocation-free
  std::string (*first_non_finite)(const void* value);     // "field=nan", for reports
  void (*for_each_leaf)(const void* value, void* ctx,
                        void (*fn)(void* ctx, const std::string& path, const std::string& text,
                                   double number, bool numeric));
};

template <Reflected T>
class TypedChannel;

template <Reflected T>
const MessageType& MessageTypeOf();

// Storage for the latest value on one edge of the graph. Written by one producer, read by any
// number of consumers. `seq` counts writes, so a consumer can tell a fresh value from a held one.
class Channel {
 public:
  virtual ~Channel() = default;
  const MessageType& type() const { return *type_; }
  int64_t seq() const { return seq_; }
  int64_t last_write_tick() const { return last_write_tick_; }
  virtual const void* data() const = 0;
  virtual void* mutable_data() = 0;

  // Marks a write at `tick`; the graph collects the channels written in a tick for digests and
  // sinks. `written_list` is owned by the graph and preallocated, so this never allocates.
  void MarkWritten(int64_t tick) {
    ++seq_;
    if (last_write_tick_ != tick) {
      last_write_tick_ = tick;
      if (on_write_) on_write_(on_write_ctx_, this);
    }
  }
  void CopyFrom(const Channel& other) {
    type_->copy(other.data(), mutable_data());
    seq_ = other.seq_;
  }
  void set_on_write(void (*fn)(void*, Channel*), void* ctx) {
    on_write_ = fn;
    on_write_ctx_ = ctx;
  }
  void RestoreSeq(int64_t seq, int64_t last_write_tick) {
    seq_ = seq;
    last_write_tick_ = last_write_tick;
  }

  int32_t index = -1;  // position in the graph's channel table (stable, schedule order)

 protected:
  explicit Channel(const MessageType& t) : type_(&t) {}

 private:
  const MessageType* type_;
  int64_t seq_ = 0;
  int64_t last_write_tick_ = -1;
  void (*on_write_)(void*, Channel*) = nullptr;
  void* on_write_ctx_ = nullptr;
};

template <Reflected T>
class TypedChannel final : public Channel {
 public:
  TypedChannel() : Channel(MessageTypeOf<T>()) {}
  const void* data() const override { return &value; }
  void* mutable_data() override { return &value; }
  T value{};
};

template <Reflected T>
const MessageType& MessageTypeOf() {
  static const MessageType type{
      TypeName<T>(),
      [](const void* v) { return DigestOf(*static_cast<const T*>(v)); },
      [](const void* v, std::string* out) { wire::EncodeMessage(*static_cast<const T*>(v), out); },
      [](const void* v) { return wire::MessageSize(*static_cast<const T*>(v)); },
      [](const void* v, char* buf, size_t cap) -> size_t {
        wire::FixedSink sink(buf, cap);
        wire::EncodeMessage(*static_cast<const T*>(v), sink);
        return sink.overflow() ? 0 : sink.size();
      },
      [](std::string_view b, void* v) {
        T tmp{};
        if (!wire::Decode(b, &tmp)) return false;
        *static_cast<T*>(v) = tmp;
        return true;
      },
      [](const void* s, void* d) { *static_cast<T*>(d) = *static_cast<const T*>(s); },
      []() -> std::unique_ptr<Channel> { return std::make_unique<TypedChannel<T>>(); },
      []() { return SchemaOf<T>(); },
      [](const void* v) { return ToText(*static_cast<const T*>(v)); },
      [](const void* a, const void* b) {
        return FirstDifference(*static_cast<const T*>(a), *static_cast<const T*>(b));
      },
      [](const void* v, int index) { return LeafValue(*static_cast<const T*>(v), index); },
      [](const void* v) { return AllFinite(*static_cast<const T*>(v)); },
      [](const void* v) { return FirstNonFinite(*static_cast<const T*>(v)); },
      [](const void* v, void* ctx,
         void (*fn)(void*, const std::string&, const std::string&, double, bool)) {
        ForEachLeaf(*static_cast<const T*>(v),
                    [&](const std::string& p, const std::string& t, double d, bool num) {
                      fn(ctx, p, t, d, num);
                    });
      },
  };
  return type;
}

}  // namespace roost
