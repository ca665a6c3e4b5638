#include "survey/util/json_writer.h"

#include <cmath>
#include <cstdio>

#include "survey/util/error.h"

namespace survey {

std::string JsonWriter::Escape(const std::string& s) {
  std::string r;
  r.reserve(s.size() + 2);
  for (unsigned char c : s) {
    switch (c) {
      case '"':
        r += "\\\"";
        break;
      case '\\':
        r += "\\\\";
        break;
      case '\n':
        r += "\\n";
        break;
      case '\r':
        r += "\\r";
        break;
      case '\t':
        r += "\\t";
        break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof(buf), "\\u%04x", c);
          r += buf;
        } else {
          r += static_cast<char>(c);
        }
    }
  }
  return r;
}

void JsonWriter::NewLine() {
  if (indent_ <= 0) return;
  out_ << '\n' << std::string(has_element_.size() * indent_, ' ');
}

void JsonWriter::BeforeValue() {
  if (after_key_) {
    after_key_ = false;
    return;
  }
  if (!has_element_.empty()) {
    if (has_element_.back()) out_ << ',';
    has_element_.back() = true;
    NewLine();
  }
}

JsonWriter& JsonWriter::BeginObject() {
  BeforeValue();
  out_ << '{';
  has_element_.push_back(false);
  return *this;
}

JsonWriter& JsonWriter::EndObject() {
  SURVEY_CHECK(!has_element_.empty() && !after_key_);
  bool had = has_element_.back();
  has_element_.pop_back();
  if (had) NewLine();
  out_ << '}';
  return *this;
}

JsonWriter& JsonWriter::BeginArray() {
  BeforeValue();
  out_ << '[';
  has_element_.push_back(false);
  return *this;
}

JsonWriter& JsonWriter::EndArray() {
  SURVEY_CHECK(!has_element_.empty() && !after_key_);
  bool had = has_element_.back();
  has_element_.pop_back();
  if (had) NewLine();
  out_ << ']';
  return *this;
}

JsonWriter& JsonWriter::Key(const std::string& key) {
  SURVEY_CHECK(!has_element_.empty() && !after_key_);
  BeforeValue();
  out_ << '"' << Escape(key) << "\":" << (indent_ > 0 ? " " : "");
  after_key_ = true;
  return *this;
}

JsonWriter& JsonWriter::String(const std::string& value) {
  BeforeValue();
  out_ << '"' << Escape(value) << '"';
  return *this;
}

JsonWriter& JsonWriter::Double(double value, int significant_digits) {
  BeforeValue();
  if (!std::isfinite(value)) {
    out_ << "null";
    return *this;
  }
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.*g", significant_digits, value);
  out_ << buf;
  return *this;
}

JsonWriter& JsonWriter::Int(int64_t value) {
  BeforeValue();
  out_ << value;
  return *this;
}

JsonWriter& JsonWriter::Bool(bool value) {
  BeforeValue();
  out_ << (value ? "true" : "false");
  return *this;
}

JsonWriter& JsonWriter::Null() {
  BeforeValue();
  out_ << "null";
  return *this;
}

JsonWriter& JsonWriter::RawValue(const std::string& json) {
  BeforeValue();
  out_ << (json.empty() ? std::string("null") : json);
  return *this;
}

JsonWriter& JsonWriter::DoubleArray(const std::vector<double>& values, int significant_digits) {
  BeginArray();
  int saved = indent_;
  indent_ = 0;  // keep number arrays on one line
  for (double v : values) Double(v, significant_digits);
  indent_ = saved;
  bool had = has_element_.back();
  has_element_.pop_back();
  (void)had;
  out_ << ']';
  return *this;
}

}  // namespace survey
