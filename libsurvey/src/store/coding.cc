#include "coding.h"

#include <algorithm>
#include <charconv>
#include <cstring>

namespace survey::store::internal {

void ByteWriter::U16(uint16_t v) {
  out_->push_back(static_cast<uint8_t>(v));
  out_->push_back(static_cast<uint8_t>(v >> 8));
}

void ByteWriter::F32(float v) {
  uint32_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  U32(bits);
}

void ByteWriter::U32(uint32_t v) {
  for (int i = 0; i < 4; ++i) out_->push_back(static_cast<uint8_t>(v >> (8 * i)));
}

void ByteWriter::F64(double v) {
  uint64_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  for (int i = 0; i < 8; ++i) out_->push_back(static_cast<uint8_t>(bits >> (8 * i)));
}

bool ByteReader::Take(size_t n) {
  if (!ok_ || size_ - pos_ < n) ok_ = false;
  return ok_;
}

uint64_t ByteReader::Word(size_t n) {
  if (!Take(n)) return 0;
  uint64_t v = 0;
#if __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
  // The common case, little-endian data on a little-endian host, in one copy
  // (a hot path of region queries).
  if (!big_endian_) {
    std::memcpy(&v, data_ + pos_, n);
    pos_ += n;
    return v;
  }
#endif
  for (size_t i = 0; i < n; ++i) {
    const size_t shift = big_endian_ ? 8 * (n - 1 - i) : 8 * i;
    v |= static_cast<uint64_t>(data_[pos_ + i]) << shift;
  }
  pos_ += n;
  return v;
}

uint8_t ByteReader::U8() { return static_cast<uint8_t>(Word(1)); }

uint16_t ByteReader::U16() { return static_cast<uint16_t>(Word(2)); }

uint32_t ByteReader::U32() { return static_cast<uint32_t>(Word(4)); }

float ByteReader::F32() {
  const uint32_t bits = static_cast<uint32_t>(Word(4));
  float v = 0.0f;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

double ByteReader::F64() {
  const uint64_t bits = Word(8);
  double v = 0.0;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

void ByteReader::Skip(size_t n) {
  if (Take(n)) pos_ += n;
}

std::string FormatJsonNumbers(const std::vector<double>& values) {
  std::string text = "[";
  char buffer[32];
  for (size_t i = 0; i < values.size(); ++i) {
    if (i > 0) text += ',';
    // to_chars without a precision is the shortest exact round trip and is
    // locale-independent, unlike printf.
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, values[i]);
    text.append(buffer, result.ptr);
  }
  text += ']';
  return text;
}

bool ParseJsonNumbers(std::string_view text, std::vector<double>* values) {
  values->clear();
  values->reserve(1 + static_cast<size_t>(std::count(text.begin(), text.end(), ',')));
  const char* p = text.data();
  const char* end = p + text.size();
  auto skip_space = [&] {
    while (p < end && (*p == ' ' || *p == '\n' || *p == '\t' || *p == '\r')) ++p;
  };
  skip_space();
  if (p == end || *p++ != '[') return false;
  skip_space();
  if (p < end && *p == ']') {
    ++p;
  } else {
    while (true) {
      double v = 0.0;
      const auto result = std::from_chars(p, end, v);
      if (result.ec != std::errc()) return false;
      values->push_back(v);
      p = result.ptr;
      skip_space();
      if (p == end) return false;
      const char c = *p++;
      if (c == ']') break;
      if (c != ',') return false;
      skip_space();
    }
  }
  skip_space();
  return p == end;
}

}  // namespace survey::store::internal
