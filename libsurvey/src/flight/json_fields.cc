#include "json_fields.h"

#include <cpl_error.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "survey/util/error.h"

namespace survey::flight::internal {
namespace {

bool IsNumber(const CPLJSONObject& o) {
  const auto t = o.GetType();
  return t == CPLJSONObject::Type::Integer || t == CPLJSONObject::Type::Long ||
         t == CPLJSONObject::Type::Double;
}

}  // namespace

JsonFields JsonFields::Parse(const std::string& text, const std::string& file) {
  auto document = std::make_shared<CPLJSONDocument>();
  bool ok = false;
  {
    CPLErrorHandlerPusher quiet(CPLQuietErrorHandler);
    ok = document->LoadMemory(text);
    CPLErrorReset();
  }
  if (!ok) throw InputError(StrCat(file, ": not valid JSON"));
  CPLJSONObject root = document->GetRoot();
  if (root.GetType() != CPLJSONObject::Type::Object) {
    throw InputError(StrCat(file, ": not a JSON object"));
  }
  JsonFields fields(root, file, "");
  fields.document_ = document;
  return fields;
}

JsonFields JsonFields::Load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(StrCat(path, ": cannot read"));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(StrCat(path, ": cannot read"));
  return Parse(text.str(), path);
}

JsonFields::JsonFields(const CPLJSONObject& object, std::string file, std::string path)
    : object_(object), file_(std::move(file)), path_(std::move(path)) {}

std::string JsonFields::FieldPath(const std::string& key) const {
  return path_.empty() ? key : (key.empty() ? path_ : path_ + "." + key);
}

void JsonFields::Fail(const std::string& key, const std::string& reason) const {
  throw InputError(StrCat(file_, ": field \"", FieldPath(key), "\": ", reason));
}

bool JsonFields::Has(const std::string& key) const {
  for (const auto& child : object_.GetChildren()) {
    if (child.GetName() == key) return true;
  }
  return false;
}

CPLJSONObject JsonFields::Get(const std::string& key) {
  // By name among the children: GetObj() would split the key at '/'.
  for (const auto& child : object_.GetChildren()) {
    if (child.GetName() == key) {
      read_.insert(key);
      return child;
    }
  }
  Fail(key, "missing");
}

double JsonFields::Number(const std::string& key) {
  const CPLJSONObject o = Get(key);
  if (!IsNumber(o)) Fail(key, "not a number");
  const double value = o.ToDouble();
  if (!std::isfinite(value)) Fail(key, "not finite");
  return value;
}

std::optional<double> JsonFields::OptionalNumber(const std::string& key) {
  if (!Has(key)) return std::nullopt;
  return Number(key);
}

int64_t JsonFields::Integer(const std::string& key) {
  const CPLJSONObject o = Get(key);
  if (o.GetType() == CPLJSONObject::Type::Integer || o.GetType() == CPLJSONObject::Type::Long) {
    return o.ToLong();
  }
  if (o.GetType() == CPLJSONObject::Type::Double) {
    const double v = o.ToDouble();
    if (std::isfinite(v) && v == std::floor(v) && std::abs(v) < 9e15) {
      return static_cast<int64_t>(v);
    }
  }
  Fail(key, "not an integer");
}

std::string JsonFields::String(const std::string& key) {
  const CPLJSONObject o = Get(key);
  if (o.GetType() != CPLJSONObject::Type::String) Fail(key, "not a string");
  return o.ToString();
}

std::optional<std::string> JsonFields::OptionalString(const std::string& key) {
  if (!Has(key)) return std::nullopt;
  return String(key);
}

bool JsonFields::IsObject(const std::string& key) const {
  for (const auto& child : object_.GetChildren()) {
    if (child.GetName() == key) return child.GetType() == CPLJSONObject::Type::Object;
  }
  return false;
}

JsonFields JsonFields::Object(const std::string& key) {
  const CPLJSONObject o = Get(key);
  if (o.GetType() != CPLJSONObject::Type::Object) Fail(key, "not an object");
  JsonFields child(o, file_, FieldPath(key));
  child.document_ = document_;
  return child;
}

std::vector<double> JsonFields::Numbers(const std::string& key, int size) {
  const CPLJSONObject o = Get(key);
  if (o.GetType() != CPLJSONObject::Type::Array) Fail(key, "not an array");
  const CPLJSONArray array = o.ToArray();
  if (size >= 0 && array.Size() != size) {
    Fail(key, StrCat("must hold ", size, " numbers, holds ", array.Size()));
  }
  std::vector<double> values;
  for (int i = 0; i < array.Size(); ++i) {
    const CPLJSONObject e = array[i];
    if (!IsNumber(e) || !std::isfinite(e.ToDouble())) {
      Fail(StrCat(key, "[", i, "]"), "not a finite number");
    }
    values.push_back(e.ToDouble());
  }
  return values;
}

std::vector<JsonFields> JsonFields::Objects(const std::string& key) {
  const CPLJSONObject o = Get(key);
  if (o.GetType() != CPLJSONObject::Type::Array) Fail(key, "not an array");
  const CPLJSONArray array = o.ToArray();
  std::vector<JsonFields> objects;
  for (int i = 0; i < array.Size(); ++i) {
    const CPLJSONObject e = array[i];
    if (e.GetType() != CPLJSONObject::Type::Object) Fail(StrCat(key, "[", i, "]"), "not an object");
    JsonFields child(e, file_, StrCat(FieldPath(key), "[", i, "]"));
    child.document_ = document_;
    objects.push_back(std::move(child));
  }
  return objects;
}

void JsonFields::CheckNoUnknownFields() const {
  for (const auto& child : object_.GetChildren()) {
    if (!read_.count(child.GetName())) Fail(child.GetName(), "unknown field");
  }
}

}  // namespace survey::flight::internal
