// A small streaming JSON writer (RFC 8259) for machine-readable outputs and
// GeoJSON. Keys and values are written in call order; the writer tracks commas.
//
//   JsonWriter w;
//   w.BeginObject().Key("n").Int(3).Key("xs").BeginArray().Double(1.5).EndArray()
//    .EndObject();
//   std::string text = w.str();
#pragma once

#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

namespace survey {

class JsonWriter {
 public:
  // `indent` > 0 pretty-prints with that many spaces per level.
  explicit JsonWriter(int indent = 0) : indent_(indent) {}

  JsonWriter& BeginObject();
  JsonWriter& EndObject();
  JsonWriter& BeginArray();
  JsonWriter& EndArray();
  JsonWriter& Key(const std::string& key);
  JsonWriter& String(const std::string& value);
  // Non-finite values are written as null (JSON has no NaN).
  JsonWriter& Double(double value, int significant_digits = 10);
  JsonWriter& Int(int64_t value);
  JsonWriter& Bool(bool value);
  JsonWriter& Null();
  JsonWriter& DoubleArray(const std::vector<double>& values, int significant_digits = 10);
  // A value that is already JSON text (e.g. read from a store), written as
  // is: the caller vouches for its validity; "" writes null.
  JsonWriter& RawValue(const std::string& json);

  std::string str() const { return out_.str(); }

  static std::string Escape(const std::string& s);

 private:
  void BeforeValue();
  void NewLine();

  std::ostringstream out_;
  int indent_ = 0;
  // One entry per open container: true once it has an element.
  std::vector<bool> has_element_;
  bool after_key_ = false;
};

}  // namespace survey
