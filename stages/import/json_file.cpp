#include "stages/import/json_file.hpp"

#include <cmath>
#include <fstream>
#include <iterator>

#include "pipeline/core/error.hpp"

namespace cellmap::import {

JsonAt JsonAt::operator[](const std::string& name) const {
  if (!value_->is_object()) fail("expected an object with the key '" + name + "'");
  const auto it = value_->find(name);
  if (it == value_->end()) fail("missing key '" + name + "'");
  return JsonAt(*it, file_, key_.empty() ? name : key_ + "." + name);
}

JsonAt JsonAt::operator[](std::size_t i) const {
  const std::size_t n = arraySize();
  if (i >= n)
    fail("expected at least " + std::to_string(i + 1) + " elements, got " + std::to_string(n));
  return JsonAt((*value_)[i], file_, key_ + "[" + std::to_string(i) + "]");
}

bool JsonAt::has(const std::string& name) const {
  return value_->is_object() && value_->contains(name);
}

std::size_t JsonAt::arraySize() const {
  if (!value_->is_array()) fail("expected an array");
  return value_->size();
}

double JsonAt::number() const {
  if (!value_->is_number() || !std::isfinite(value_->get<double>()))
    fail("expected a finite number, got " + value_->dump());
  return value_->get<double>();
}

long long JsonAt::integer() const {
  if (!value_->is_number_integer()) fail("expected an integer, got " + value_->dump());
  return value_->get<long long>();
}

std::string JsonAt::string() const {
  if (!value_->is_string()) fail("expected a text, got " + value_->dump().substr(0, 40));
  return value_->get<std::string>();
}

void JsonAt::fail(const std::string& message) const {
  throw InputError(message, Location{file_, {}, key_.empty() ? "(top level)" : key_});
}

nlohmann::json readJsonFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open the file", Location{path.string(), {}, {}});
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    const std::size_t end = std::min<std::size_t>(e.byte, text.size());
    const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + end, '\n'));
    throw InputError(std::string("not valid JSON: ") + e.what(), Location{path.string(), line, {}});
  }
}

}  // namespace cellmap::import
