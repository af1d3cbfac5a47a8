#pragma once
/// A whole input file in memory, for the readers that parse it themselves: refused before it is
/// read if it is missing or larger than they take.
#include <cstdint>
#include <filesystem>
#include <string>

namespace cellmap::io {

/// The bytes of `file`. Throws InputError naming the file if it does not exist, is not a regular
/// file, cannot be read (errno's words), or holds more than `max_bytes`; `what` names the kind of
/// file in those messages ("mesh file").
[[nodiscard]] std::string readFileBytes(const std::filesystem::path& file, const char* what,
                                        std::uintmax_t max_bytes);

}  // namespace cellmap::io
