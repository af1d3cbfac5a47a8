#pragma once
/// Values with units as a user writes them in YAML or on the command line: "1 mm", "3.2mm",
/// "10 deg". Inside the code everything is SI (m, rad, s).
///
/// The rule users see (README "Units"): every length and angle carries its unit, or lives in a
/// file or command whose `units` declares one. A bare non-zero number ("0.5") is refused with a
/// hint: nobody can tell 0.5 mm from 0.5 m. Zero is zero in every unit.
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

/// True if `text` is a plain non-zero number without a unit ("0.5", "-90"): what the readers
/// refuse where no unit is declared.
[[nodiscard]] bool isBareNumber(const std::string& text);

/// The refusal of a bare number, for the caller to prefix with the key:
/// "0.5 has no unit: write 0.5 mm or 0.5 m".
[[nodiscard]] std::string bareNumberHint(const std::string& text, Quantity q);

/// A length or angle that must carry its unit (a bare zero may not): nullopt for a bare non-zero
/// number as for anything else; the caller tells them apart with isBareNumber.
[[nodiscard]] std::optional<double> parseWithUnit(const std::string& text, Quantity q);

/// Scale of a unit name into SI for the quantity ("mm" -> 0.001), nullopt if not a unit of it.
[[nodiscard]] std::optional<double> unitScale(const std::string& unit, Quantity q);

/// "m, mm, cm, um" etc., for error messages.
[[nodiscard]] std::string unitNames(Quantity q);

}  // namespace cellmap
