#pragma once
/// What lies at a path a user gave, asked without exceptions: std::filesystem's is_regular_file,
/// is_directory and exists throw on anything but "no such file" (a name too long for the file
/// system, a component that is a file, no permission), and such a throw is no message for a user.
/// Any error here reads as "not there", and the caller's message names the path.
#include <filesystem>

namespace cellmap {

[[nodiscard]] bool isRegularFile(const std::filesystem::path& path) noexcept;
[[nodiscard]] bool isDirectory(const std::filesystem::path& path) noexcept;
[[nodiscard]] bool pathExists(const std::filesystem::path& path) noexcept;

}  // namespace cellmap
