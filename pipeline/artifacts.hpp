#pragma once
/// Typed artifacts handed between stages by name ("cloud", "octree", ...).
#include <any>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "pipeline/core/error.hpp"
#include "pipeline/core/process_path.hpp"
#include "pipeline/core/sensor_cloud.hpp"

namespace cellmap {

/// Each artifact type names itself and says how many items it holds (for the report). Stage
/// families specialize this for their own types (the mapping family for octomap::OcTree).
template <class T>
struct ArtifactTraits;

template <>
struct ArtifactTraits<SensorCloud> {
  static constexpr const char* name = "SensorCloud";
  static std::size_t count(const SensorCloud& c) { return c.size(); }
};

template <>
struct ArtifactTraits<ProcessPath> {
  static constexpr const char* name = "ProcessPath";
  static std::size_t count(const ProcessPath& p) { return p.waypoints.size(); }
};

/// A named, typed slot a stage reads or writes.
struct Port {
  std::string name;  ///< artifact name, e.g. "cloud"
  std::string type;  ///< ArtifactTraits<T>::name
};

template <class T>
[[nodiscard]] Port port(std::string name) {
  return Port{std::move(name), ArtifactTraits<T>::name};
}

class Artifacts {
 public:
  template <class T>
  void put(const std::string& name, std::shared_ptr<T> value) {
    auto* raw = value.get();
    entries_[name] = Entry{ArtifactTraits<T>::name, std::move(value),
                           [raw] { return ArtifactTraits<T>::count(*raw); }};
  }
  template <class T>
  void put(const std::string& name, T value) {
    put(name, std::make_shared<T>(std::move(value)));
  }

  /// The artifact, or an Error naming it and the expected type.
  template <class T>
  [[nodiscard]] std::shared_ptr<T> shared(const std::string& name) const {
    const auto it = entries_.find(name);
    if (it == entries_.end()) throw Error("no artifact '" + name + "' has been produced");
    if (it->second.type != ArtifactTraits<T>::name)
      throw Error("artifact '" + name + "' is a " + it->second.type + ", not a " +
                  ArtifactTraits<T>::name);
    return std::any_cast<std::shared_ptr<T>>(it->second.value);
  }
  template <class T>
  [[nodiscard]] const T& get(const std::string& name) const {
    return *shared<T>(name);
  }

  [[nodiscard]] bool has(const std::string& name) const { return entries_.count(name) != 0; }
  /// Number of items in the artifact (points, nodes), for the report.
  [[nodiscard]] std::size_t count(const std::string& name) const {
    const auto it = entries_.find(name);
    return it == entries_.end() ? 0 : it->second.count();
  }

 private:
  struct Entry {
    std::string type;
    std::any value;
    std::function<std::size_t()> count;
  };
  std::map<std::string, Entry> entries_;
};

}  // namespace cellmap
