#pragma once
/// Outputs are written to a temporary name beside the target and renamed into place, so a failed
/// or interrupted run never leaves a half-written file and never destroys the previous good one.
#include <filesystem>
#include <functional>
#include <string>

namespace cellmap {

/// Calls write(tmp_path) to produce the file at a temporary path in the same folder, then renames
/// it to `target`. If write throws or returns false, the temporary is removed, the target is
/// untouched and cellmap::Error is thrown naming the target. Creates the parent folder.
void writeAtomically(const std::filesystem::path& target,
                     const std::function<bool(const std::filesystem::path& tmp)>& write);

/// The file's extension in lower case (".bt" for "MAP.BT"), for choosing a format by name.
[[nodiscard]] std::string lowerExtension(const std::filesystem::path& path);

/// Writes text atomically.
void writeTextAtomically(const std::filesystem::path& target, const std::string& text);

}  // namespace cellmap
