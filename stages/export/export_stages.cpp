#include "stages/export/export_stages.hpp"

#include <algorithm>

#include "stages/export/cloud_writer.hpp"
#include "stages/export/octree_writer.hpp"
#include "stages/mapping/mapping_stages.hpp"

namespace cellmap {
namespace {

/// Output names are plain names inside the output folder, with one of the allowed extensions.
void checkFiles(ConfigCheck& c, const std::vector<std::string>& files,
                const std::vector<std::string>& extensions) {
  c.require(!files.empty(), "files", "must name at least one file");
  for (const auto& f : files) {
    const std::filesystem::path p(f);
    c.require(!p.empty() && p.is_relative() && p.lexically_normal().string().rfind("..", 0) != 0,
              "files", "'" + f + "' must be a file name inside the output folder");
    const auto ext = p.extension().string();
    std::string list;
    for (const auto& e : extensions) list += (list.empty() ? "" : ", ") + e;
    c.require(std::find(extensions.begin(), extensions.end(), ext) != extensions.end(), "files",
              "'" + f + "' must end in one of " + list);
  }
}

class CloudExportStage final : public Stage {
 public:
  struct Config {
    std::vector<std::string> files{"cloud.pcd"};
    void visit(FieldVisitor& v) {
      v.textList("files", files,
                 "files to write in the output folder: .pcd (binary compressed) and/or .ply");
    }
    void check(ConfigCheck& c) const { checkFiles(c, files, {".pcd", ".ply"}); }
  };
  explicit CloudExportStage(Config config) : config_(std::move(config)) {}
  std::vector<Port> inputs() const override { return {port<SensorCloud>("cloud")}; }
  std::vector<Port> outputs() const override { return {}; }
  void run(StageContext& ctx) override {
    const auto& cloud = ctx.artifacts().get<SensorCloud>("cloud");
    if (cloud.empty())
      throw InputError("export.cloud got an empty cloud; refusing to write an empty file");
    for (const auto& f : config_.files) writeCloud(cloud, ctx.output(f), ctx.progressCallback());
  }

 private:
  Config config_;
};

class OctreeExportStage final : public Stage {
 public:
  struct Config {
    std::vector<std::string> files{"map.bt", "map.ot"};
    void visit(FieldVisitor& v) {
      v.textList("files", files,
                 "files to write in the output folder: .bt (binary, max-likelihood) and/or .ot "
                 "(full probabilities)");
    }
    void check(ConfigCheck& c) const { checkFiles(c, files, {".bt", ".ot"}); }
  };
  explicit OctreeExportStage(Config config) : config_(std::move(config)) {}
  std::vector<Port> inputs() const override { return {port<octomap::OcTree>("octree")}; }
  std::vector<Port> outputs() const override { return {}; }
  void run(StageContext& ctx) override {
    const auto& tree = ctx.artifacts().get<octomap::OcTree>("octree");
    for (const auto& f : config_.files) writeOctree(tree, ctx.output(f), ctx.progressCallback());
  }

 private:
  Config config_;
};

}  // namespace

void registerExportStages(Registry& registry) {
  registry.add(stageInfo<CloudExportStage>(
      "export.cloud", "writes the cloud as .pcd / .ply, each point with its sensor origin"));
  registry.add(stageInfo<OctreeExportStage>("export.octree", "writes the octree as .bt / .ot"));
}

}  // namespace cellmap
