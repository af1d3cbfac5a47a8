#pragma once
/// Running the `cellmap` command line from a test as a user runs it: its exit code and what it
/// printed (stdout and stderr together).
#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace cellmap::test {

struct CliRun {
  int code = -1;    ///< the exit code; -1 if it did not exit normally
  std::string out;  ///< stdout and stderr
};

/// Runs `executable args` through the shell.
inline CliRun runCli(const std::string& executable, const std::string& args) {
  CliRun r;
  const std::string command = executable + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  char buffer[4096];
  while (pipe && std::fgets(buffer, sizeof buffer, pipe)) r.out += buffer;
  const int status = pipe ? pclose(pipe) : -1;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

#ifdef CELLMAP_EXE
/// `cellmap args`, the command line this test target is built against (CELLMAP_EXE).
inline CliRun cellmapCli(const std::string& args) { return runCli(CELLMAP_EXE, args); }
#endif

}  // namespace cellmap::test
