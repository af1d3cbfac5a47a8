#include "pipeline/io/file_bytes.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>

#include "pipeline/core/error.hpp"

namespace cellmap::io {

std::string readFileBytes(const std::filesystem::path& file, const char* what,
                          std::uintmax_t max_bytes) {
  const Location at{file.string(), std::nullopt, {}};
  std::error_code ec;
  const auto status = std::filesystem::status(file, ec);
  if (!std::filesystem::exists(status)) throw InputError(std::string(what) + " does not exist", at);
  if (!std::filesystem::is_regular_file(status))
    throw InputError(std::string("is not a regular file: expected a ") + what, at);
  const std::uintmax_t size = std::filesystem::file_size(file, ec);
  if (ec) throw InputError("cannot read the " + std::string(what) + ": " + ec.message(), at);
  if (size > max_bytes)
    throw InputError("is " + std::to_string(size) + " bytes; cellmap reads a " + what +
                         " of at most " + std::to_string(max_bytes) + " bytes",
                     at);
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw InputError("cannot open the " + std::string(what) + ": " + std::strerror(errno), at);
  std::string bytes(static_cast<std::size_t>(size), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  // A file that shrank while it was read is read as it is now.
  bytes.resize(static_cast<std::size_t>(in.gcount()));
  if (in.bad())
    throw InputError("cannot read the " + std::string(what) + ": " + std::strerror(errno), at);
  return bytes;
}

}  // namespace cellmap::io
