#include "pipeline/registry.hpp"

#include <algorithm>

namespace cellmap {

void Registry::add(StageInfo info) {
  const auto dot = info.name.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == info.name.size())
    throw Error("stage name '" + info.name + "' is not of the form family.variant");
  if (find(info.name)) throw Error("stage '" + info.name + "' is registered twice");
  stages_.push_back(std::move(info));
  std::sort(stages_.begin(), stages_.end(),
            [](const StageInfo& a, const StageInfo& b) { return a.name < b.name; });
}

const StageInfo* Registry::find(const std::string& name) const {
  for (const auto& s : stages_)
    if (s.name == name) return &s;
  return nullptr;
}

std::vector<std::string> Registry::names() const {
  std::vector<std::string> out;
  for (const auto& s : stages_) out.push_back(s.name);
  return out;
}

const StageInfo& Registry::get(const std::string& name, const Location& where) const {
  if (const auto* s = find(name)) return *s;
  std::string list;
  for (const auto& n : names()) list += (list.empty() ? "" : ", ") + n;
  throw ConfigError("unknown stage '" + name + "'; the stages are: " + list, where);
}

}  // namespace cellmap
