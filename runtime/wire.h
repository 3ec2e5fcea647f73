// Protobuf wire encoding of reflected types, derived from the field list (see reflect.h).
//
// Mapping (proto3): bool, unsigned → varint; signed integers → sint32/sint64 (zigzag), so that
// negative sensor counts stay short; float → fixed32; double → fixed64; std::array / fixed Eigen of
// scalars → packed repeated; std::string → bytes; nested reflected type → embedded message;
// std::array of reflected → repeated embedded message. Every field is written, zero or not, so the
// encoding of a value has a fixed field order (byte-stable for equal values).
//
// Used for module state snapshots now and for log messages by logs/ (which derives the matching
// FileDescriptorProto from the same field list).
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "runtime/reflect.h"

namespace roost::wire {

// Output targets. StringSink grows a std::string (load-time and writer-thread code); FixedSink
// writes into caller-owned memory and reports overflow instead of allocating (the tick path).
class StringSink {
 public:
  explicit StringSink(std::string* s) : s_(s) {}
  void Put(char c) { s_->push_back(c); }
  void Append(const char* p, size_t n) { s_->append(p, n); }

 private:
  std::string* s_;
};

class FixedSink {
 public:
  FixedSink(char* buf, size_t cap) : p_(buf), cap_(cap) {}
  void Put(char c) {
    if (len_ < cap_) p_[len_] = c;
    ++len_;
  }
  void Append(const char* p, size_t n) {
    if (len_ + n <= cap_) std::memcpy(p_ + len_, p, n);
    len_ += n;
  }
  size_t size() const { return len_; }
  bool overflow() const { return len_ > cap_; }

 private:
  char* p_;
  size_t cap_;
  size_t len_ = 0;
};

inline size_t VarintSize(uint64_t v) {
  size_t n = 1;
  while (v >= 0x80) {
    v >>= 7;
    ++n;
  }
  return n;
}
template <class Sink>
void PutVarint(uint64_t v, Sink& out) {
  while (v >= 0x80) {
    out.Put(static_cast<char>((v & 0x7f) | 0x80));
    v >>= 7;
  }
  out.Put(static_cast<char>(v));
}
inline uint64_t ZigZag(int64_t v) {
  return (static_cast<uint64_t>(v) << 1) ^ static_cast<uint64_t>(v >> 63);
}
inline int64_t UnZigZag(uint64_t v) {
  return static_cast<int64_t>(v >> 1) ^ -static_cast<int64_t>(v & 1);
}
inline uint64_t Tag(int field, int wire_type) {
  return (static_cast<uint64_t>(field) << 3) | static_cast<uint64_t>(wire_type);
}

template <class T>
constexpr int WireTypeOf() {
  if constexpr (std::is_same_v<T, float>) return 5;
  else if constexpr (std::is_same_v<T, double>) return 1;
  else return 0;
}

template <class T>
uint64_t VarintValue(T v) {
  if constexpr (std::is_same_v<T, bool>) return v ? 1 : 0;
  else if constexpr (std::is_signed_v<T>) return ZigZag(static_cast<int64_t>(v));
  else return static_cast<uint64_t>(v);
}

template <class T>
size_t ScalarSize(T v) {
  if constexpr (std::is_same_v<T, float>) return 4;
  else if constexpr (std::is_same_v<T, double>) return 8;
  else return VarintSize(VarintValue(v));
}

template <class T, class Sink>
void PutScalar(T v, Sink& out) {
  if constexpr (std::is_same_v<T, float> || std::is_same_v<T, double>) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    out.Append(b, sizeof(T));
  } else {
    PutVarint(VarintValue(v), out);
  }
}

template <class T>
struct Elements {  // element type of a repeated field
  using type = std::remove_cv_t<std::remove_reference_t<decltype(*std::declval<T&>().data())>>;
};

template <class T>
constexpr bool kRepeated = IsStdArray<T>::value || IsEigenFixed<T>::value || IsVector<T>::value;

template <class T>
size_t RepeatedCount(const T& f) {
  if constexpr (IsVector<T>::value) return f.size();
  else return FixedSize<T>();
}

template <Reflected T>
size_t MessageSize(const T& m);

// Payload size of a packed repeated scalar field of n elements.
template <class T>
size_t PackedSize(const T& f, size_t n) {
  using E = typename Elements<T>::type;
  size_t payload = 0;
  for (size_t i = 0; i < n; ++i) {
    if constexpr (std::is_enum_v<E>) {
      payload += ScalarSize(static_cast<std::underlying_type_t<E>>(f.data()[i]));
    } else {
      payload += ScalarSize(f.data()[i]);
    }
  }
  return payload;
}

// Size of one field including its tag(s).
template <class T>
size_t FieldSize(int number, const T& f) {
  if constexpr (Scalar<T>) {
    return VarintSize(Tag(number, WireTypeOf<T>())) + ScalarSize(f);
  } else if constexpr (std::is_enum_v<T>) {
    return FieldSize(number, static_cast<std::underlying_type_t<T>>(f));
  } else if constexpr (std::is_same_v<T, std::string>) {
    return VarintSize(Tag(number, 2)) + VarintSize(f.size()) + f.size();
  } else if constexpr (std::is_same_v<T, Blob>) {
    return FieldSize(number, f.bytes);
  } else if constexpr (IsEigenQuat<T>::value) {
    return FieldSize(number, f.coeffs());
  } else if constexpr (kRepeated<T>) {
    using E = typename Elements<T>::type;
    const size_t n = RepeatedCount(f);
    if constexpr (Scalar<E> || std::is_enum_v<E>) {
      if (n == 0) return 0;
      const size_t payload = PackedSize(f, n);
      return VarintSize(Tag(number, 2)) + VarintSize(payload) + payload;
    } else {
      size_t total = 0;
      for (size_t i = 0; i < n; ++i) total += FieldSize(number, f.data()[i]);
      return total;
    }
  } else {
    static_assert(Reflected<T>, "wire: field type has no reflection");
    const size_t sub = MessageSize(f);
    return VarintSize(Tag(number, 2)) + VarintSize(sub) + sub;
  }
}

template <Reflected T>
size_t MessageSize(const T& m) {
  size_t n = 0;
  VisitFields(m, [&n](int number, const char*, const auto& f, const FieldMeta& = {}) {
    n += FieldSize(number, f);
  });
  return n;
}

template <Reflected T, class Sink>
void EncodeMessage(const T& m, Sink& out);

template <class T, class Sink>
void EncodeField(int number, const T& f, Sink& out) {
  if constexpr (Scalar<T>) {
    PutVarint(Tag(number, WireTypeOf<T>()), out);
    PutScalar(f, out);
  } else if constexpr (std::is_enum_v<T>) {
    EncodeField(number, static_cast<std::underlying_type_t<T>>(f), out);
  } else if constexpr (std::is_same_v<T, std::string>) {
    PutVarint(Tag(number, 2), out);
    PutVarint(f.size(), out);
    out.Append(f.data(), f.size());
  } else if constexpr (std::is_same_v<T, Blob>) {
    EncodeField(number, f.bytes, out);
  } else if constexpr (IsEigenQuat<T>::value) {
    EncodeField(number, f.coeffs(), out);
  } else if constexpr (kRepeated<T>) {
    using E = typename Elements<T>::type;
    const size_t n = RepeatedCount(f);
    if constexpr (Scalar<E> || std::is_enum_v<E>) {
      if (n == 0) return;
      const size_t payload = PackedSize(f, n);
      PutVarint(Tag(number, 2), out);
      PutVarint(payload, out);
      for (size_t i = 0; i < n; ++i) {
        if constexpr (std::is_enum_v<E>) {
          PutScalar(static_cast<std::underlying_type_t<E>>(f.data()[i]), out);
        } else {
          PutScalar(f.data()[i], out);
        }
      }
    } else {
      for (size_t i = 0; i < n; ++i) EncodeField(number, f.data()[i], out);
    }
  } else {
    static_assert(Reflected<T>, "wire: field type has no reflection");
    PutVarint(Tag(number, 2), out);
    PutVarint(MessageSize(f), out);
    EncodeMessage(f, out);
  }
}

template <Reflected T, class Sink>
void EncodeMessage(const T& m, Sink& out) {
  VisitFields(m, [&out](int number, const char*, const auto& f, const FieldMeta& = {}) {
    EncodeField(number, f, out);
  });
}

template <Reflected T>
void EncodeMessage(const T& m, std::string* out) {
  StringSink sink(out);
  EncodeMessage(m, sink);
}

template <Reflected T>
std::string Encode(const T& m) {
  std::string out;
  out.reserve(MessageSize(m));
  EncodeMessage(m, &out);
  return out;
}

// ---- decoding -------------------------------------------------------------------------------

class Reader {
 public:
  explicit Reader(std::string_view s) : p_(s.data()), end_(s.data() + s.size()) {}
  bool done() const { return p_ >= end_; }
  bool Varint(uint64_t* v) {
    *v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      if (p_ >= end_) return false;
      const uint8_t b = static_cast<uint8_t>(*p_++);
      *v |= static_cast<uint64_t>(b & 0x7f) << shift;
      if (!(b & 0x80)) return true;
    }
    return false;
  }
  bool Bytes(size_t n, std::string_view* s) {
    if (static_cast<size_t>(end_ - p_) < n) return false;
    *s = std::string_view(p_, n);
    p_ += n;
    return true;
  }

 private:
  const char* p_;
  const char* end_;
};

struct RawField {
  int number;
  int wire_type;
  uint64_t varint;       // wire types 0, 1, 5 (fixed values stored in the low bits)
  std::string_view data;  // wire type 2
};

// Splits a message into its fields; false on malformed input.
bool SplitFields(std::string_view s, std::vector<RawField>* fields);

template <class T>
bool DecodeScalar(const RawField& r, T* v) {
  if constexpr (std::is_same_v<T, float>) {
    if (r.wire_type != 5) return false;
    const uint32_t bits = static_cast<uint32_t>(r.varint);
    std::memcpy(v, &bits, 4);
  } else if constexpr (std::is_same_v<T, double>) {
    if (r.wire_type != 1) return false;
    std::memcpy(v, &r.varint, 8);
  } else {
    if (r.wire_type != 0) return false;
    if constexpr (std::is_same_v<T, bool>) *v = r.varint != 0;
    else if constexpr (std::is_signed_v<T>) *v = static_cast<T>(UnZigZag(r.varint));
    else *v = static_cast<T>(r.varint);
  }
  return true;
}

template <class T>
bool DecodeScalarFrom(Reader* rd, T* v) {
  RawField r{0, WireTypeOf<T>(), 0, {}};
  if constexpr (WireTypeOf<T>() == 0) {
    if (!rd->Varint(&r.varint)) return false;
  } else {
    std::string_view b;
    if (!rd->Bytes(sizeof(T), &b)) return false;
    std::memcpy(&r.varint, b.data(), sizeof(T));
  }
  return DecodeScalar(r, v);
}

template <Reflected T>
bool Decode(std::string_view s, T* m);

// Decodes all occurrences of field `number` from `fields` into `f`. Missing fields keep their
// current value (callers start from a default-constructed value).
template <class T>
bool DecodeField(const std::vector<RawField>& fields, int number, T* f) {
  if constexpr (Scalar<T> || std::is_enum_v<T>) {
    for (const auto& r : fields) {
      if (r.number != number) continue;
      if constexpr (std::is_enum_v<T>) {
        std::underlying_type_t<T> u;
        if (!DecodeScalar(r, &u)) return false;
        *f = static_cast<T>(u);
      } else if (!DecodeScalar(r, f)) {
        return false;
      }
    }
    return true;
  } else if constexpr (std::is_same_v<T, std::string>) {
    for (const auto& r : fields) {
      if (r.number != number) continue;
      if (r.wire_type != 2) return false;
      f->assign(r.data);
    }
    return true;
  } else if constexpr (std::is_same_v<T, Blob>) {
    return DecodeField(fields, number, &f->bytes);
  } else if constexpr (IsEigenQuat<T>::value) {
    return DecodeField(fields, number, &f->coeffs());
  } else if constexpr (IsVector<T>::value) {
    using E = typename T::value_type;
    f->clear();
    for (const auto& r : fields) {
      if (r.number != number) continue;
      if constexpr (Scalar<E>) {
        if (r.wire_type == 2) {
          Reader rd(r.data);
          while (!rd.done()) {
            E e{};
            if (!DecodeScalarFrom(&rd, &e)) return false;
            f->push_back(e);
          }
        } else {
          E e{};
          if (!DecodeScalar(r, &e)) return false;
          f->push_back(e);
        }
      } else if constexpr (std::is_same_v<E, std::string>) {
        if (r.wire_type != 2) return false;
        f->emplace_back(r.data);
      } else if constexpr (std::is_same_v<E, Blob>) {
        if (r.wire_type != 2) return false;
        f->push_back(Blob{std::string(r.data)});
      } else {
        if (r.wire_type != 2) return false;
        E e{};
        if (!Decode(r.data, &e)) return false;
        f->push_back(std::move(e));
      }
    }
    return true;
  } else if constexpr (IsStdArray<T>::value || IsEigenFixed<T>::value) {
    using E = std::remove_cv_t<std::remove_reference_t<decltype(*f->data())>>;
    const size_t n = FixedSize<T>();
    size_t i = 0;
    for (const auto& r : fields) {
      if (r.number != number) continue;
      if constexpr (Scalar<E>) {
        if (r.wire_type != 2) return false;
        Reader rd(r.data);
        while (!rd.done()) {
          if (i >= n) return false;
          if (!DecodeScalarFrom(&rd, &f->data()[i++])) return false;
        }
      } else {
        if (r.wire_type != 2 || i >= n) return false;
        if (!Decode(r.data, &f->data()[i++])) return false;
      }
    }
    return i == 0 || i == n;
  } else {
    for (const auto& r : fields) {
      if (r.number != number) continue;
      if (r.wire_type != 2) return false;
      if (!Decode(r.data, f)) return false;
    }
    return true;
  }
}

// Per-thread scratch field lists, one per nesting depth, so decoding does not allocate once
// warmed up (replay decodes every recorded message).
std::vector<RawField>& ScratchFields(int depth);
int& DecodeDepth();

template <Reflected T>
bool Decode(std::string_view s, T* m) {
  int& depth = DecodeDepth();
  std::vector<RawField>& fields = ScratchFields(depth);
  fields.clear();
  if (!SplitFields(s, &fields)) return false;
  ++depth;
  struct Restore {
    int& d;
    ~Restore() { --d; }
  } restore{depth};
  bool ok = true;
  VisitFields(*m, [&](int number, const char*, auto& f, const FieldMeta& = {}) {
    if (ok) ok = DecodeField(fields, number, &f);
  });
  return ok;
}

}  // namespace roost::wire
