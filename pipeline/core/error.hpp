#pragma once
/// The error policy (STYLE 10):
///  - bad configuration and bad input files throw a cellmap::Error carrying the file, line and key
///    they concern, so the one message a user sees names where to look;
///  - an algorithm that may legitimately fail (ICP that does not converge) returns a result value;
///  - invariants are assertions.
#include <optional>
#include <stdexcept>
#include <string>

namespace cellmap {

/// Where in an input a problem is: any part may be absent.
struct Location {
  std::string file;         ///< path as the user gave it
  std::optional<int> line;  ///< 1-based
  std::string key;          ///< dotted key, e.g. "stages[3] (filter.voxel_grid).leaf_size"

  [[nodiscard]] std::string str() const;  ///< "file:line" or "file" or ""
};

/// The one exception family. what() is the full message:
///   "<key>: <message> (<file>:<line>)"
class Error : public std::runtime_error {
 public:
  explicit Error(std::string message, Location where = {});

  [[nodiscard]] const std::string& message() const { return message_; }
  [[nodiscard]] const Location& where() const { return where_; }

 private:
  std::string message_;
  Location where_;
};

/// A configuration problem (unknown key, wrong type, out-of-range value).
class ConfigError : public Error {
 public:
  using Error::Error;
};

/// A problem with an input file (malformed, missing, inconsistent).
class InputError : public Error {
 public:
  using Error::Error;
};

}  // namespace cellmap
