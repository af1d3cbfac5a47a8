#pragma once
/// The bad-input catalogue (issue 13): hostile and broken inputs run through the `cellmap`
/// command line as a user runs it. Each case makes its small files in a fresh folder, runs one
/// command there, and the catalogue asserts, for every case alike:
///  - the exit code (2 for bad input, README "Exit codes"), never a signal;
///  - exactly one line starting with "error", naming what the case expects (the file, line, key
///    or option, and what was expected), and no "internal error", no library's bare exception;
///  - nothing written: every file in the folder is as it was, and no new one appears, except
///    the ones the case names in `may_write` (a failed run's report.failed.json) and the lock file
///    beside an output folder (`.<folder>.lock`, left by design).
/// Cases live in one file per reader or command (cases_<area>.cpp), registered with
/// CELLMAP_BAD_INPUTS; tests/bad_input/README.md lists the areas.
#include <functional>
#include <map>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace cellmap::test {

struct BadInput {
  BadInput(std::string name_, std::map<std::string, std::string> files_, std::string args_,
           std::vector<std::string> expect_, int exit_code_ = 2,
           std::vector<std::string> may_write_ = {})
      : name(std::move(name_)),
        files(std::move(files_)),
        args(std::move(args_)),
        expect(std::move(expect_)),
        exit_code(exit_code_),
        may_write(std::move(may_write_)) {}

  std::string name;                          ///< unique within its area: [A-Za-z0-9_]
  std::map<std::string, std::string> files;  ///< made before the run: relative path -> bytes
  /// The command line after `cellmap`, run in the case's folder. {dir} is that folder, {src} the
  /// source tree (for shipped files the case only reads), {cellmap} the executable (for a case
  /// that runs it again, e.g. under another process holding an output folder's lock).
  std::string args;
  std::vector<std::string> expect;  ///< the error line contains each of these
  int exit_code = 2;
  std::vector<std::string> may_write;  ///< relative paths the command may create or change
};

/// The case's name, for test reports.
inline void PrintTo(const BadInput& c, std::ostream* os) {
  *os << c.name << ": cellmap " << c.args;
}

/// Registers an area's cases (at static initialisation; the catalogue runs them all).
bool registerBadInputs(const std::string& area, std::function<std::vector<BadInput>()> cases);

/// Every registered case, named "<area>_<name>".
[[nodiscard]] std::vector<BadInput> allBadInputs();

}  // namespace cellmap::test

#define CELLMAP_BAD_INPUTS_CAT2(a, b) a##b
#define CELLMAP_BAD_INPUTS_CAT(a, b) CELLMAP_BAD_INPUTS_CAT2(a, b)
/// CELLMAP_BAD_INPUTS(octree) { return {BadInput{...}, ...}; }
#define CELLMAP_BAD_INPUTS(area)                                                            \
  static std::vector<::cellmap::test::BadInput> CELLMAP_BAD_INPUTS_CAT(badInputs_, area)(); \
  [[maybe_unused]] static const bool CELLMAP_BAD_INPUTS_CAT(badInputsRegistered_, area) =   \
      ::cellmap::test::registerBadInputs(#area, &CELLMAP_BAD_INPUTS_CAT(badInputs_, area)); \
  static std::vector<::cellmap::test::BadInput> CELLMAP_BAD_INPUTS_CAT(badInputs_, area)()
