#pragma once
/// Single output files: written to a temporary name beside the target and renamed into place, so
/// a failed or interrupted write never leaves a half-written file and never destroys the previous
/// good one. Whole output folders are committed by pipeline/output_folder.hpp.
///
/// Every failure is an OutputError (exit 3) of one line naming the file and, where the system
/// said why, errno's words: "cannot write out/map.bt: No space left on device".
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

#include "pipeline/core/error.hpp"

namespace cellmap {

/// Calls write(tmp_path) to produce the file at a temporary path in the same folder, flushes it to
/// the disk (fsync) and renames it to `target`. If write throws or returns false, or the file
/// cannot be flushed or renamed, the temporary is removed, the target is untouched and an
/// OutputError names the target and why (errno's words where a system call failed or the folder
/// refuses writes, e.g. a full disk; else the writer's exception). Creates the parent folder.
void writeAtomically(const std::filesystem::path& target,
                     const std::function<bool(const std::filesystem::path& tmp)>& write);

/// The file's extension in lower case (".bt" for "MAP.BT"), for choosing a format by name.
[[nodiscard]] std::string lowerExtension(const std::filesystem::path& path);

/// Checks, before any work, that an output named by `option` ("-o") can be written: `target` is
/// not a folder (a file output) or not a file (`folder`), and the nearest existing folder above
/// it is a folder on a writable file system. Throws ConfigError for a file where a folder goes,
/// else OutputError naming the path with errno's words ("Not a directory", "Read-only file
/// system").
void checkWritable(const std::filesystem::path& target, const std::string& option,
                   bool folder = false);

/// Writes text atomically.
void writeTextAtomically(const std::filesystem::path& target, const std::string& text);

/// Writes `bytes` to `path` (created or truncated) with plain system calls and flushes it to the
/// disk; throws an OutputError with errno's words.
void writeFileBytes(const std::filesystem::path& path, std::string_view bytes);

/// Flushes a file or a folder (its entries) to the disk; throws an OutputError with errno's words.
void syncPath(const std::filesystem::path& path);

/// "cannot <doing> <path>: <errno's words>", as an OutputError.
[[nodiscard]] OutputError systemError(const std::string& doing, const std::filesystem::path& path,
                                      int error_number);

/// Why writes into `folder` fail, in errno's words ("No space left on device", "Read-only file
/// system"), found by writing and flushing a probe file there (then removed) of a little more
/// than the free space, at most 64 MiB; empty if the probe succeeds. For writers (PCL, OctoMap's
/// streams) that report a failure without saying why.
[[nodiscard]] std::string whyWritesFail(const std::filesystem::path& folder);

}  // namespace cellmap
