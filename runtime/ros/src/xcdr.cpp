#include "confgate/ros/xcdr.hpp"

#include <cstring>

namespace confgate::ros {
namespace {

constexpr int kMaxDepth = 32;

// XCDR2 (XTypes 1.3, 7.4.3): 8-byte values align to 4; appendable structs
// and sequences/arrays of non-primitive elements (strings, structs) start
// with a DHEADER (uint32 byte length). XCDR1: values align to their size.
class Transcoder {
 public:
  Transcoder(const MessageRegistry& registry, std::span<const std::uint8_t> body, bool big_endian, bool delimited,
             std::vector<std::uint8_t>& out)
      : registry_(registry), in_(body), big_endian_(big_endian), delimited_(delimited), out_(out) {}

  const char* message(const MessageDefinition& def, int depth) {
    if (depth > kMaxDepth) return "types nest too deep";
    std::size_t end = in_.size();
    if (delimited_) {
      std::uint32_t size = 0;
      if (const char* e = read_u32(size)) return e;
      if (size > in_.size() - pos_) return "a DHEADER is longer than the payload";
      end = pos_ + size;
    }
    for (const Field& f : def.fields)
      if (const char* e = field(f, depth)) return e;
    if (pos_ > end) return "a struct is longer than its DHEADER";
    if (delimited_) pos_ = end;  // members a newer writer appended
    return nullptr;
  }

 private:
  const char* field(const Field& f, int depth) {
    const bool primitive =
        f.type != Primitive::kString && f.type != Primitive::kWString && f.type != Primitive::kMessage;
    if (f.array == Field::Array::kNone) return value(f, depth);
    std::size_t dheader_end = 0;
    if (!primitive) {  // sequences and arrays of non-primitive elements carry a DHEADER
      std::uint32_t size = 0;
      if (const char* e = read_u32(size)) return e;
      if (size > in_.size() - pos_) return "a DHEADER is longer than the payload";
      dheader_end = pos_ + size;
    }
    std::size_t count = f.size;
    if (f.array != Field::Array::kFixed) {
      std::uint32_t length = 0;
      if (const char* e = read_u32(length)) return e;
      if (f.array == Field::Array::kBounded && length > f.size) return "a sequence is longer than its bound";
      // Every element takes at least one byte: a length beyond the payload is a lie.
      if (length > in_.size() - pos_) return "a sequence length exceeds the payload";
      write_u32(length);
      count = length;
    }
    for (std::size_t i = 0; i < count; ++i)
      if (const char* e = value(f, depth)) return e;
    if (!primitive && pos_ > dheader_end) return "a sequence is longer than its DHEADER";
    return nullptr;
  }

  const char* value(const Field& f, int depth) {
    switch (f.type) {
      case Primitive::kMessage: {
        const MessageDefinition* def = registry_.find(f.message);
        if (def == nullptr) return "a nested message type is not known";
        return message(*def, depth + 1);
      }
      case Primitive::kString: {
        std::uint32_t length = 0;
        if (const char* e = read_u32(length)) return e;
        if (length == 0 || length > in_.size() - pos_) return "a string length exceeds the payload";
        write_u32(length);
        append(in_.data() + pos_, length);
        pos_ += length;
        return nullptr;
      }
      case Primitive::kWString:
        return "wstring fields are not supported";
      default: {
        const std::size_t size = primitive_size(f.type);
        align_in(size);  // may step past the end: checked before any subtraction
        if (pos_ > in_.size() || size > in_.size() - pos_) return "the payload ends inside a value";
        align_out(size);
        std::uint8_t bytes[8];
        std::memcpy(bytes, in_.data() + pos_, size);
        if (big_endian_)
          for (std::size_t i = 0; i < size / 2; ++i) std::swap(bytes[i], bytes[size - 1 - i]);
        append(bytes, size);
        pos_ += size;
        return nullptr;
      }
    }
  }

  void align_in(std::size_t size) {
    const std::size_t a = size > 4 ? 4 : size;
    if (a > 1) pos_ = (pos_ + a - 1) / a * a;
  }
  void align_out(std::size_t size) {
    // The XCDR1 body starts after the 4-byte encapsulation header.
    while ((out_.size() - 4) % size != 0) out_.push_back(0);
  }
  const char* read_u32(std::uint32_t& v) {
    align_in(4);
    if (4 > in_.size() || pos_ > in_.size() - 4) return "the payload ends inside a length";
    std::uint8_t b[4];
    std::memcpy(b, in_.data() + pos_, 4);
    v = big_endian_ ? (std::uint32_t{b[0]} << 24 | std::uint32_t{b[1]} << 16 | std::uint32_t{b[2]} << 8 | b[3])
                    : (std::uint32_t{b[3]} << 24 | std::uint32_t{b[2]} << 16 | std::uint32_t{b[1]} << 8 | b[0]);
    pos_ += 4;
    return nullptr;
  }
  void write_u32(std::uint32_t v) {
    align_out(4);
    const std::uint8_t b[4] = {static_cast<std::uint8_t>(v), static_cast<std::uint8_t>(v >> 8),
                               static_cast<std::uint8_t>(v >> 16), static_cast<std::uint8_t>(v >> 24)};
    append(b, 4);
  }
  void append(const std::uint8_t* bytes, std::size_t n) {
    const std::size_t at = out_.size();
    out_.resize(at + n);
    std::memcpy(out_.data() + at, bytes, n);
  }

  const MessageRegistry& registry_;
  std::span<const std::uint8_t> in_;
  std::size_t pos_ = 0;
  bool big_endian_, delimited_;
  std::vector<std::uint8_t>& out_;
};

}  // namespace

std::uint16_t encapsulation_of(std::span<const std::uint8_t> payload) noexcept {
  if (payload.size() < 4) return 0xffff;
  return static_cast<std::uint16_t>(payload[0] << 8 | payload[1]);
}

bool is_xcdr2(std::uint16_t e) noexcept { return e >= 0x0006 && e <= 0x000b; }

const char* xcdr2_to_xcdr1(const MessageRegistry& registry, const MessageDefinition& type,
                           std::span<const std::uint8_t> payload, std::vector<std::uint8_t>& out) noexcept {
  const std::uint16_t e = encapsulation_of(payload);
  if (!is_xcdr2(e)) return "not an XCDR2 payload";
  if (e == 0x000a || e == 0x000b) return "mutable (PL_CDR2) payloads are not supported";
  try {
    out.clear();
    out.assign(4, 0);
    out[1] = 0x01;  // CDR_LE, no options
    Transcoder t(registry, payload.subspan(4), (e & 1) == 0, e == 0x0008 || e == 0x0009, out);
    return t.message(type, 0);
  } catch (...) {  // out of memory growing `out`
    return "out of memory";
  }
}

}  // namespace confgate::ros
