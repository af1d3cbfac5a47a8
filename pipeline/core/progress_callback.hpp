#pragma once
/// How a long computation tells its caller how far it is, without knowing who draws it.
#include <cstdint>
#include <functional>

namespace cellmap {

/// `done` of `total` `unit`s ("points", "rays", "profiles", "poses", "iterations", "bytes") of
/// the current step; `total` 0 when unknown. A new unit starts a new step, whose rate and ETA are
/// measured anew. Called from the thread that runs the computation, as often as is cheap (the
/// drawing is throttled).
using ProgressCallback =
    std::function<void(std::uint64_t done, std::uint64_t total, const char* unit)>;

/// Reports a loop of `total` items every `every` items, and once at its end: `tick()` per item.
class ProgressTicker {
 public:
  ProgressTicker(const ProgressCallback& progress, std::uint64_t total, const char* unit,
                 std::uint64_t every = 4096)
      : progress_(progress), total_(total), unit_(unit), every_(every) {
    if (progress_) progress_(0, total_, unit_);
  }
  void tick(std::uint64_t n = 1) {
    done_ += n;
    if (progress_ && (done_ - reported_ >= every_ || done_ == total_)) {
      reported_ = done_;
      progress_(done_, total_, unit_);
    }
  }

 private:
  const ProgressCallback& progress_;
  std::uint64_t total_;
  const char* unit_;
  std::uint64_t every_;
  std::uint64_t done_ = 0;
  std::uint64_t reported_ = 0;
};

}  // namespace cellmap
