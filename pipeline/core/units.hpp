#pragma once
/// Values with units as a user writes them in YAML or on the command line: "1 mm", "3.2mm",
/// "0.0032", "10 deg". Inside the code everything is SI (m, rad, s).
#include <optional>
#include <string>

namespace cellmap {

enum class Quantity { Length, Angle, Time };

/// Parses a number with an optional unit of the given quantity into SI. A bare number is taken
/// in the SI unit (m, rad, s) unless default_unit is given ("mm", "deg"). Returns nullopt for
/// anything else (unknown unit, wrong quantity, trailing text, not finite); the caller names the
/// key in its error.
[[nodiscard]] std::optional<double> parseQuantity(const std::string& text, Quantity q,
                                                  const std::string& default_unit = "");

/// Scale of a unit name into SI for the quantity ("mm" -> 0.001), nullopt if not a unit of it.
[[nodiscard]] std::optional<double> unitScale(const std::string& unit, Quantity q);

/// "m, mm, cm, um" etc., for error messages.
[[nodiscard]] std::string unitNames(Quantity q);

}  // namespace cellmap
