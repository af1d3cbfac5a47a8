#include "pipeline/core/file_status.hpp"

namespace cellmap {

namespace {
std::filesystem::file_status statusOf(const std::filesystem::path& path) noexcept {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  return ec ? std::filesystem::file_status(std::filesystem::file_type::not_found) : status;
}
}  // namespace

bool isRegularFile(const std::filesystem::path& path) noexcept {
  return std::filesystem::is_regular_file(statusOf(path));
}

bool isDirectory(const std::filesystem::path& path) noexcept {
  return std::filesystem::is_directory(statusOf(path));
}

bool pathExists(const std::filesystem::path& path) noexcept {
  return std::filesystem::exists(statusOf(path));
}

}  // namespace cellmap
