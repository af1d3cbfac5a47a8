#include "pipeline/core/units.hpp"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <utility>
#include <vector>

namespace cellmap {
namespace {

const std::vector<std::pair<std::string, double>>& table(Quantity q) {
  static const std::vector<std::pair<std::string, double>> length = {
      {"m", 1.0}, {"mm", 1e-3}, {"cm", 1e-2}, {"um", 1e-6}, {"km", 1e3}};
  static const std::vector<std::pair<std::string, double>> angle = {
      {"rad", 1.0}, {"deg", M_PI / 180.0}, {"mrad", 1e-3}};
  static const std::vector<std::pair<std::string, double>> time = {
      {"s", 1.0}, {"ms", 1e-3}, {"us", 1e-6}, {"min", 60.0}};
  switch (q) {
    case Quantity::Length:
      return length;
    case Quantity::Angle:
      return angle;
    case Quantity::Time:
      return time;
  }
  return length;
}

}  // namespace

std::optional<double> unitScale(const std::string& unit, Quantity q) {
  for (const auto& [name, scale] : table(q))
    if (name == unit) return scale;
  return std::nullopt;
}

std::string unitNames(Quantity q) {
  std::string out;
  for (const auto& [name, scale] : table(q)) out += (out.empty() ? "" : ", ") + name;
  return out;
}

std::optional<double> parseQuantity(const std::string& text, Quantity q,
                                    const std::string& default_unit) {
  // A plain decimal number only: strtod would also take "0x10", "inf" and "nan".
  std::size_t i = 0;
  while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
  const std::size_t start = i;
  if (i < text.size() && (text[i] == '+' || text[i] == '-')) ++i;
  std::size_t digits = 0;
  while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i]))) ++i, ++digits;
  if (i < text.size() && text[i] == '.') {
    ++i;
    while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i]))) ++i, ++digits;
  }
  if (digits == 0) return std::nullopt;
  if (i < text.size() && (text[i] == 'e' || text[i] == 'E')) {
    std::size_t j = i + 1;
    if (j < text.size() && (text[j] == '+' || text[j] == '-')) ++j;
    if (j < text.size() && std::isdigit(static_cast<unsigned char>(text[j]))) {
      while (j < text.size() && std::isdigit(static_cast<unsigned char>(text[j]))) ++j;
      i = j;
    }
  }
  const double value = std::strtod(text.substr(start, i - start).c_str(), nullptr);
  if (!std::isfinite(value)) return std::nullopt;
  std::string rest = text.substr(i);
  std::size_t a = 0;
  while (a < rest.size() && std::isspace(static_cast<unsigned char>(rest[a]))) ++a;
  std::size_t b = rest.size();
  while (b > a && std::isspace(static_cast<unsigned char>(rest[b - 1]))) --b;
  rest = rest.substr(a, b - a);
  if (rest.empty()) rest = default_unit;
  if (rest.empty()) return value;
  const auto scale = unitScale(rest, q);
  if (!scale) return std::nullopt;
  return value * *scale;
}

bool isBareNumber(const std::string& text) {
  const auto v = parseQuantity(text, Quantity::Length);
  return v && *v != 0.0 && !parseQuantity(text, Quantity::Length, "no unit");
}

std::string bareNumberHint(const std::string& text, Quantity q) {
  std::string t = text;
  while (!t.empty() && std::isspace(static_cast<unsigned char>(t.back()))) t.pop_back();
  while (!t.empty() && std::isspace(static_cast<unsigned char>(t.front()))) t.erase(0, 1);
  switch (q) {
    case Quantity::Length:
      return t + " has no unit: write " + t + " mm or " + t + " m";
    case Quantity::Angle:
      return t + " has no unit: write " + t + " deg or " + t + " rad";
    case Quantity::Time:
      return t + " has no unit: write " + t + " s or " + t + " ms";
  }
  return t + " has no unit";
}

std::optional<double> parseWithUnit(const std::string& text, Quantity q) {
  if (isBareNumber(text)) return std::nullopt;
  return parseQuantity(text, q);
}

}  // namespace cellmap
