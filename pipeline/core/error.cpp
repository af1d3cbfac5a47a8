#include "pipeline/core/error.hpp"

namespace cellmap {

std::string Location::str() const {
  if (file.empty()) return {};
  return line ? file + ":" + std::to_string(*line) : file;
}

namespace {
std::string compose(const std::string& message, const Location& where) {
  std::string out;
  if (!where.key.empty()) out += where.key + ": ";
  out += message;
  const std::string at = where.str();
  if (!at.empty()) out += " (" + at + ")";
  return out;
}
}  // namespace

Error::Error(std::string message, Location where, Exit exit)
    : std::runtime_error(compose(message, where)),
      message_(std::move(message)),
      where_(std::move(where)),
      exit_(exit) {}

int exitCode(const std::exception& e) {
  if (const auto* error = dynamic_cast<const Error*>(&e)) return static_cast<int>(error->exit());
  return static_cast<int>(Exit::Internal);
}

}  // namespace cellmap
