#pragma once
/// The error policy (STYLE 10):
///  - bad configuration and bad input files throw a cellmap::Error carrying the file, line and key
///    they concern, so the one message a user sees names where to look;
///  - an algorithm that may legitimately fail (ICP that does not converge) returns a result value;
///  - invariants are assertions.
/// Every command maps the kind of error it stops on to one exit code (exitCode(), README "Exit
/// codes"), the same for every command.
#include <optional>
#include <stdexcept>
#include <string>

namespace cellmap {

/// The exit codes of every cellmap command.
enum class Exit : int {
  Ok = 0,
  Failed = 1,       ///< the work was done and the answer is no: a collision, a part not found
  BadInput = 2,     ///< a bad config, option or input file (ConfigError, InputError, usage)
  CannotWrite = 3,  ///< an output could not be written: no space, read-only, a folder in use
  Internal = 4,     ///< a bug in cellmap: an error that is none of the above
  VerdictFail = 5,  ///< `run`: done, every output written, and a check says no (report verdict)
};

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
  explicit Error(std::string message, Location where = {}, Exit exit = Exit::Failed);

  [[nodiscard]] const std::string& message() const { return message_; }
  [[nodiscard]] const Location& where() const { return where_; }
  /// What the command exits with when it stops on this error.
  [[nodiscard]] Exit exit() const { return exit_; }

 private:
  std::string message_;
  Location where_;
  Exit exit_;
};

/// A configuration problem (unknown key, wrong type, out-of-range value, a bad option).
class ConfigError : public Error {
 public:
  explicit ConfigError(std::string message, Location where = {})
      : Error(std::move(message), std::move(where), Exit::BadInput) {}
};

/// A problem with an input file (malformed, missing, inconsistent).
class InputError : public Error {
 public:
  explicit InputError(std::string message, Location where = {})
      : Error(std::move(message), std::move(where), Exit::BadInput) {}
};

/// An output that could not be written (errno's words and the path), or an output folder that
/// another run is writing.
class OutputError : public Error {
 public:
  explicit OutputError(std::string message, Location where = {})
      : Error(std::move(message), std::move(where), Exit::CannotWrite) {}
};

/// The exit code for an exception a command stopped on: a cellmap::Error's own, Internal for
/// anything else.
[[nodiscard]] int exitCode(const std::exception& e);

}  // namespace cellmap
