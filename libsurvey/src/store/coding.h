// Internal to store: explicit little-endian binary coding for blobs, and the
// JSON number arrays of the attribute columns.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace survey::store::internal {

// Appends to a byte buffer, little-endian whatever the host order.
class ByteWriter {
 public:
  explicit ByteWriter(std::vector<uint8_t>* out) : out_(out) {}
  void U8(uint8_t v) { out_->push_back(v); }
  void U16(uint16_t v);
  void U32(uint32_t v);
  void F32(float v);
  void F64(double v);

 private:
  std::vector<uint8_t>* out_;
};

// Reads a byte buffer; every read is bounds-checked and a failed one marks
// the reader bad (values read after that are 0).
class ByteReader {
 public:
  ByteReader(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  void set_big_endian(bool big) { big_endian_ = big; }
  uint8_t U8();
  uint16_t U16();
  uint32_t U32();
  float F32();
  double F64();
  void Skip(size_t n);

  bool ok() const { return ok_; }
  size_t remaining() const { return ok_ ? size_ - pos_ : 0; }

 private:
  bool Take(size_t n);
  uint64_t Word(size_t n);

  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
  bool ok_ = true;
  bool big_endian_ = false;
};

// "[1.5,90,270.25]": the shortest text that reads back to the same doubles.
// Values must be finite.
std::string FormatJsonNumbers(const std::vector<double>& values);
// Parses a JSON array of numbers; false if the text is anything else.
bool ParseJsonNumbers(std::string_view text, std::vector<double>* values);

}  // namespace survey::store::internal
