#include "stages/import/json_file.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>

#include "pipeline/core/error.hpp"
#include "pipeline/io/file_bytes.hpp"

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
  const std::string text = io::readFileBytes(path, "JSON file", kMaxJsonBytes);
  const auto lineAt = [&text](std::size_t byte) {
    const std::size_t end = std::min<std::size_t>(byte, text.size());
    return 1 + static_cast<int>(std::count(text.begin(), text.begin() + end, '\n'));
  };
  // Nesting is bounded before the document is built (no format read here nests deeper than 8).
  const nlohmann::json::parser_callback_t depth_limit =
      [&](int depth, nlohmann::json::parse_event_t, nlohmann::json&) {
        if (depth > kMaxJsonDepth)
          throw InputError("nests deeper than " + std::to_string(kMaxJsonDepth) +
                               " levels: not one of the JSON files cellmap reads",
                           Location{path.string(), {}, {}});
        return true;
      };
  try {
    return nlohmann::json::parse(text, depth_limit);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(std::string("not valid JSON: ") + e.what(),
                     Location{path.string(), lineAt(e.byte), {}});
  } catch (const nlohmann::json::exception& e) {
    throw InputError(std::string("not valid JSON: ") + e.what(), Location{path.string(), {}, {}});
  }
}

}  // namespace cellmap::import
