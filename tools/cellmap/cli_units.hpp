#pragma once
/// Lengths and angles given as command-line options: each carries its unit, or one unit follows
/// all the numbers ("--origin 0 0 1.5 m"). A bare number is refused: nobody can tell mm from m.
#include <cstddef>
#include <string>
#include <vector>

#include "pipeline/core/error.hpp"

namespace cellmap::cli {

/// The error of a command-line option, naming it.
[[nodiscard]] ConfigError optionError(const std::string& option, const std::string& message);

/// `n` lengths of an option, in m: each with its unit ("0m 0m 1.5m", "0 m" quoted), or bare
/// numbers followed by one unit for all ("0 0 1.5 m"). Throws naming the option, with `example`.
[[nodiscard]] std::vector<double> lengths(const std::vector<std::string>& tokens, std::size_t n,
                                          const std::string& option, const std::string& example);

/// One length of an option, in m: "2mm", or "2 mm" as two tokens (or quoted); a bare number only
/// in `declared_unit` (a command's --units) or if it is zero. Throws naming the option, with
/// `example`.
[[nodiscard]] double length(const std::vector<std::string>& tokens, const std::string& option,
                            const std::string& example, const std::string& declared_unit = "");

/// One angle of an option, in rad: "30deg", "0.5 rad", "30 deg" as two tokens, or a bare number
/// in degrees, as every angle typed on the command line (README "Units": a bare angle never means
/// radians). Throws naming the option, with `example`.
[[nodiscard]] double angle(const std::vector<std::string>& tokens, const std::string& option,
                           const std::string& example);

}  // namespace cellmap::cli
