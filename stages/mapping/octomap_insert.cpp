#include "stages/mapping/octomap_insert.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <sstream>
#include <thread>
#include <vector>

#include "pipeline/core/error.hpp"
#include "stages/mapping/octree_io.hpp"
#include "stages/mapping/scan_update.hpp"
#include "stages/mapping/tiled_insert.hpp"

namespace cellmap {

namespace {
[[noreturn]] void badOption(const std::string& key, double value, const std::string& rule) {
  std::ostringstream msg;
  msg << "must be " << rule << ", got " << value;
  throw ConfigError(msg.str(), Location{{}, {}, key});
}
bool inOpen(double v, double lo, double hi) { return v > lo && v < hi; }
}  // namespace

void OctomapOptions::validate() const {
  // The octree files' own bounds (octree_io.hpp): a map cellmap could write but not read back.
  if (!(resolution_m >= kMinResolution_m && resolution_m <= kMaxResolution_m))
    badOption("resolution", resolution_m, "in [1 um, 100 m]");
  if (!std::isfinite(max_range_m)) badOption("max_range", max_range_m, "finite (<= 0: unlimited)");
  if (!inOpen(prob_hit, 0.5, 1.0)) badOption("prob_hit", prob_hit, "in (0.5, 1)");
  if (!inOpen(prob_miss, 0.0, 0.5)) badOption("prob_miss", prob_miss, "in (0, 0.5)");
  if (!inOpen(clamping_min, 0.0, 1.0)) badOption("clamping_min", clamping_min, "in (0, 1)");
  if (!inOpen(clamping_max, clamping_min, 1.0))
    badOption("clamping_max", clamping_max, "in (clamping_min, 1)");
  if (!inOpen(occupancy_threshold, 0.0, 1.0))
    badOption("occupancy_threshold", occupancy_threshold, "in (0, 1)");
  // Outside (clamping_min, clamping_max) nothing could ever become occupied, or everything would.
  if (threads < 0 || threads > kMaxThreads)
    badOption("threads", threads, "in [0, 1024] (0: one per core)");
  if (tile_depth < -1 || tile_depth > kMaxTileDepth)
    badOption("tile_depth", tile_depth, "in [0, 16], or -1: chosen from the cloud and the threads");
  if (!inOpen(occupancy_threshold, clamping_min, clamping_max))
    badOption("occupancy_threshold", occupancy_threshold,
              "between clamping_min and clamping_max, or no voxel could change its state");
}

void checkKeyRange(const SensorCloud& cloud, double resolution_m) {
  // OctoMap's 16-bit keys reach +-resolution * 2^15 around the origin; beyond, it drops rays
  // with a warning per point. Refuse instead, naming the resolution that would fit.
  double extent = 0.0;
  for (const auto& p : cloud.points) extent = std::max(extent, double(p.cwiseAbs().maxCoeff()));
  for (const auto& info : cloud.profiles)
    extent = std::max(extent, info.origin().cwiseAbs().maxCoeff());
  const double reach = resolution_m * 32768.0 * (1.0 - 1e-6);
  if (extent < reach) return;
  std::ostringstream msg;
  msg << "the cloud and its sensor origins reach " << extent << " m from the world origin, but an "
      << "OctoMap at " << resolution_m * 1e3 << " mm covers only +-" << resolution_m * 32768.0
      << " m; use a resolution of at least " << std::ceil(extent / 32768.0 * 1e7) / 1e4 << " mm";
  throw ConfigError(msg.str(), Location{{}, {}, "resolution"});
}

ProfileGroups groupByProfile(const SensorCloud& cloud) {
  // A counting sort: stable, so a profile's points keep their order in the cloud.
  const std::size_t n_profiles = cloud.profiles.size();
  ProfileGroups groups;
  groups.begin.assign(n_profiles + 1, 0);
  for (const auto p : cloud.profile) ++groups.begin[p + 1];
  for (std::size_t p = 0; p < n_profiles; ++p) groups.begin[p + 1] += groups.begin[p];
  groups.order.resize(cloud.size());
  std::vector<std::size_t> next(groups.begin.begin(), groups.begin.end() - 1);
  for (std::size_t i = 0; i < cloud.size(); ++i)
    groups.order[next[cloud.profile[i]]++] = static_cast<std::uint32_t>(i);
  return groups;
}

void checkOrigins(const SensorCloud& cloud, const ProfileGroups& groups) {
  for (std::size_t p = 0; p < cloud.profiles.size(); ++p)
    if (groups.count(p) > 0 && !cloud.profiles[p].origin().allFinite())
      throw Error("profile " + std::to_string(p) + " has a non-finite sensor origin");
}

ProfileGroups checkedGroups(const SensorCloud& cloud, double resolution_m) {
  checkConsistent(cloud);
  checkKeyRange(cloud, resolution_m);
  ProfileGroups groups = groupByProfile(cloud);
  checkOrigins(cloud, groups);
  return groups;
}

std::unique_ptr<octomap::OcTree> emptyTree(const OctomapOptions& options) {
  auto tree = std::make_unique<octomap::OcTree>(options.resolution_m);
  tree->setProbHit(options.prob_hit);
  tree->setProbMiss(options.prob_miss);
  tree->setClampingThresMin(options.clamping_min);
  tree->setClampingThresMax(options.clamping_max);
  tree->setOccupancyThres(options.occupancy_threshold);
  return tree;
}

void finishBuild(octomap::OcTree& tree, bool prune, double seconds_so_far,
                 OctomapInsertStats& stats) {
  const auto start = std::chrono::steady_clock::now();
  tree.updateInnerOccupancy();
  if (prune) tree.prune();
  setRate(stats,
          seconds_so_far +
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

void setRate(OctomapInsertStats& stats, double seconds) {
  stats.seconds = seconds;
  stats.points_per_second =
      seconds > 0.0 ? static_cast<double>(stats.points_inserted) / seconds : 0.0;
}

octomap::point3d sensorOrigin(const ProfileInfo& profile) {
  const Eigen::Vector3d origin = profile.origin();
  return octomap::point3d(static_cast<float>(origin.x()), static_cast<float>(origin.y()),
                          static_cast<float>(origin.z()));
}

std::size_t gatherProfile(const SensorCloud& cloud, const ProfileGroups& groups, std::size_t p,
                          double max_range, std::vector<octomap::point3d>& out) {
  const Eigen::Vector3d origin = cloud.profiles[p].origin();
  std::size_t beyond = 0;
  out.clear();
  for (std::size_t n = groups.begin[p]; n < groups.begin[p + 1]; ++n) {
    const Eigen::Vector3f& q = cloud.points[groups.order[n]];
    out.emplace_back(q.x(), q.y(), q.z());
    if (max_range > 0.0 && (q.cast<double>() - origin).norm() > max_range) ++beyond;
  }
  return beyond;
}

void countProfiles(const ProfileGroups& groups, OctomapInsertStats& stats) {
  for (std::size_t p = 0; p + 1 < groups.begin.size(); ++p) {
    if (groups.count(p) == 0) {
      ++stats.profiles_empty;
    } else {
      ++stats.profiles_inserted;
      stats.points_inserted += groups.count(p);
    }
  }
}

std::size_t threadCount(const OctomapOptions& options) {
  return options.threads > 0 ? static_cast<std::size_t>(options.threads)
                             : std::max<std::size_t>(1, std::thread::hardware_concurrency());
}

namespace {

/// One OcTree::insertPointCloud per profile.
void insertStock(const SensorCloud& cloud, const ProfileGroups& groups,
                 const OctomapOptions& options, double max_range, octomap::OcTree& tree,
                 OctomapInsertStats& stats, const OctomapProgress& progress) {
  const std::size_t n_profiles = cloud.profiles.size();
  std::vector<octomap::point3d> points;
  octomap::Pointcloud scan;
  for (std::size_t p = 0; p < n_profiles; ++p) {
    if (groups.count(p) > 0) {
      stats.points_beyond_range += gatherProfile(cloud, groups, p, max_range, points);
      scan.clear();
      scan.reserve(points.size());
      for (const octomap::point3d& q : points) scan.push_back(q);
      tree.insertPointCloud(scan, sensorOrigin(cloud.profiles[p]), max_range, options.lazy_eval,
                            options.discretize);
    }
    if (progress) progress(p + 1, n_profiles);
  }
}

/// The parallel method. Workers take the next profile not yet taken (at most `window` ahead of
/// the one being applied, so the updates waiting in memory stay bounded) and compute its updates
/// into its slot; the calling thread applies the slots in profile order, and computes a profile
/// itself while the next one to apply is not ready.
class ParallelInsert {
 public:
  ParallelInsert(const SensorCloud& cloud, const ProfileGroups& groups,
                 const OctomapOptions& options, double max_range, octomap::OcTree& tree)
      : cloud_(cloud),
        groups_(groups),
        options_(options),
        max_range_(max_range),
        tree_(tree),
        geometry_(options.resolution_m),
        threads_(threadCount(options)),
        window_(8 * threads_),
        slots_(window_) {}

  void run(OctomapInsertStats& stats, const OctomapProgress& progress) {
    const std::size_t n_profiles = cloud_.profiles.size();
    std::vector<std::thread> workers;
    // Stops and joins the workers however the loop below ends (a worker's error, or a progress
    // callback that throws).
    struct Joiner {
      ParallelInsert& self;
      std::vector<std::thread>& workers;
      ~Joiner() {
        {
          const std::lock_guard<std::mutex> lock(self.mutex_);
          self.stop_ = true;
        }
        self.space_.notify_all();
        for (std::thread& w : workers) w.join();
      }
    } joiner{*this, workers};
    for (std::size_t t = 1; t < threads_; ++t) workers.emplace_back([this] { work(); });

    ScanScratch scratch;
    TreeUpdater updater(tree_);
    for (std::size_t p = 0; p < n_profiles; ++p) {
      Slot& slot = slots_[p % window_];
      {
        std::unique_lock<std::mutex> lock(mutex_);
        while (!slot.ready) {
          if (error_) std::rethrow_exception(error_);
          if (canTake()) {
            const std::size_t q = next_compute_++;
            lock.unlock();
            compute(q, scratch);
            lock.lock();
            slots_[q % window_].ready = true;
          } else {
            ready_.wait(lock);
          }
        }
      }
      updater.apply(slot.cells);
      stats.points_beyond_range += slot.beyond_range;
      {
        const std::lock_guard<std::mutex> lock(mutex_);
        slot.ready = false;
        next_apply_ = p + 1;
      }
      space_.notify_all();
      if (progress) progress(p + 1, n_profiles);
    }
  }

 private:
  struct Slot {
    std::vector<PackedCell> cells;
    std::size_t beyond_range = 0;
    bool ready = false;  ///< guarded by mutex_
  };

  /// Whether a profile is left to compute and its slot is free (call with mutex_ held).
  bool canTake() const {
    return next_compute_ < cloud_.profiles.size() && next_compute_ < next_apply_ + window_;
  }

  void compute(std::size_t p, ScanScratch& scratch) {
    Slot& slot = slots_[p % window_];
    slot.cells.clear();
    slot.beyond_range = 0;
    if (groups_.count(p) == 0) return;
    slot.beyond_range = gatherProfile(cloud_, groups_, p, max_range_, scratch.points);
    computeScanUpdate(geometry_, scratch.points, sensorOrigin(cloud_.profiles[p]), max_range_,
                      options_.discretize, scratch, slot.cells);
  }

  void work() {
    ScanScratch scratch;
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      space_.wait(lock, [this] {
        return stop_ || error_ || next_compute_ >= cloud_.profiles.size() || canTake();
      });
      if (stop_ || error_ || next_compute_ >= cloud_.profiles.size()) return;
      const std::size_t p = next_compute_++;
      lock.unlock();
      try {
        compute(p, scratch);
      } catch (...) {
        lock.lock();
        error_ = std::current_exception();
        ready_.notify_all();
        return;
      }
      lock.lock();
      slots_[p % window_].ready = true;
      ready_.notify_all();
    }
  }

  const SensorCloud& cloud_;
  const ProfileGroups& groups_;
  const OctomapOptions& options_;
  const double max_range_;
  octomap::OcTree& tree_;
  const octomap::OcTree geometry_;  ///< asked only for keys, by every thread
  const std::size_t threads_;
  const std::size_t window_;
  std::vector<Slot> slots_;  ///< profile p's updates in slots_[p % window_]

  std::mutex mutex_;
  std::condition_variable ready_;  ///< a slot became ready, or a worker failed
  std::condition_variable space_;  ///< a slot became free, or the workers must stop
  std::size_t next_compute_ = 0;
  std::size_t next_apply_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

}  // namespace

OctomapResult buildOctree(const SensorCloud& cloud, const OctomapOptions& options,
                          const OctomapProgress& progress) {
  options.validate();
  const ProfileGroups groups = checkedGroups(cloud, options.resolution_m);
  const auto start = std::chrono::steady_clock::now();
  OctomapResult result;
  result.tree = emptyTree(options);
  octomap::OcTree& tree = *result.tree;

  const double max_range = options.max_range_m > 0.0 ? options.max_range_m : -1.0;
  auto& stats = result.stats;
  bool prune = options.prune;
  if (options.method == InsertMethod::Stock) {
    insertStock(cloud, groups, options, max_range, tree, stats, progress);
  } else if (options.method == InsertMethod::Tiled) {
    // Finishes the tree itself, tile by tile.
    insertTiled(cloud, groups, options, max_range, tree, stats, progress);
  } else {
    ParallelInsert(cloud, groups, options, max_range, tree).run(stats, progress);
    // The parallel method always evaluates lazily; OctoMap's eager updates prune as they go, so
    // the same tree needs the pruning at the end.
    prune = prune || !options.lazy_eval;
  }
  countProfiles(groups, stats);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (options.method == InsertMethod::Tiled)
    setRate(stats, seconds);
  else
    finishBuild(tree, prune, seconds, stats);
  return result;
}

}  // namespace cellmap
