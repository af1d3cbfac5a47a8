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
    const auto v = parseQuantity(t, Quantity::Length, shared_unit ? unit : "no unit");
    if (!v) {
      const bool bare = !shared_unit && parseQuantity(t, Quantity::Length);
      throw optionError(option, bare
                                    ? "give the unit: '" + t + " mm' or '" + t +
                                          " m', or one unit after the numbers, e.g. " + example
                                    : "expected a finite length, got '" + t + "'; e.g. " + example);
    }
    out.push_back(*v);
  }
  return out;
}

}  // namespace cellmap::cli
