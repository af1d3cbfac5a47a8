#include "tools/cellmap/cli_units.hpp"

#include "pipeline/core/units.hpp"

namespace cellmap::cli {

ConfigError optionError(const std::string& option, const std::string& message) {
  return ConfigError(message, Location{{}, {}, option});
}

std::vector<double> lengths(const std::vector<std::string>& tokens, std::size_t n,
                            const std::string& option, const std::string& example) {
  std::vector<double> out;
  const bool shared_unit = tokens.size() == n + 1;
  if (tokens.size() != n && !shared_unit)
    throw optionError(option, "expected " + std::to_string(n) + " lengths, e.g. " + example);
  const std::string unit = shared_unit ? tokens.back() : std::string();
  if (shared_unit && !unitScale(unit, Quantity::Length))
    throw optionError(option, "expected a length unit (" + unitNames(Quantity::Length) +
                                  ") after the numbers, got '" + unit + "'; e.g. " + example);
  for (std::size_t i = 0; i < n; ++i) {
    const std::string& t = tokens[i];
    // Without a unit after them, each number carries its own: a bare one (zero too) is refused.
    const auto v = parseQuantity(t, Quantity::Length, shared_unit ? unit : "no unit");
    if (!v)
      throw optionError(option, !shared_unit && parseQuantity(t, Quantity::Length)
                                    ? bareNumberHint(t, Quantity::Length) +
                                          ", or one unit after the numbers, e.g. " + example
                                    : "expected a finite length, got '" + t + "'; e.g. " + example);
    out.push_back(*v);
  }
  return out;
}

double length(const std::vector<std::string>& tokens, const std::string& option,
              const std::string& example, const std::string& declared_unit) {
  if (tokens.size() == 1)  // bare: in the declared unit, or zero (zero in every unit)
    if (const auto v =
            parseQuantity(tokens[0], Quantity::Length, declared_unit.empty() ? "m" : declared_unit);
        v && (!declared_unit.empty() || *v == 0.0))
      return *v;
  if (tokens.size() == 1 && isBareNumber(tokens[0]))
    throw optionError(option, bareNumberHint(tokens[0], Quantity::Length) + ", e.g. " + example);
  if (tokens.size() == 1 || tokens.size() == 2) return lengths(tokens, 1, option, example).front();
  throw optionError(option, "expected one length, e.g. " + example);
}

double angle(const std::vector<std::string>& tokens, const std::string& option,
             const std::string& example) {
  const std::string text = tokens.size() == 2 ? tokens[0] + " " + tokens[1]
                           : tokens.empty()   ? ""
                                              : tokens[0];
  if (tokens.empty() || tokens.size() > 2)
    throw optionError(option, "expected one angle, e.g. " + example);
  if (const auto v = parseQuantity(text, Quantity::Angle, "no unit")) return *v;
  if (tokens.size() == 1)
    if (const auto degrees = parseQuantity(text, Quantity::Angle, "deg")) return *degrees;
  throw optionError(option, "expected a finite angle with its unit (" + unitNames(Quantity::Angle) +
                                "), got '" + text + "'; e.g. " + example);
}

}  // namespace cellmap::cli
