#include "stages/registration/registration_stages.hpp"

#include <sstream>

namespace cellmap {

nlohmann::json toJson(const PassCorrection& c) {
  const Eigen::Vector3d t = c.T_correction.translation();
  const Eigen::Vector4d q = quaternionXYZW(c.T_correction);
  return {{"pass", c.name},
          {"reference", c.is_reference},
          {"points", c.points},
          {"source_points", c.source_points},
          {"target_points", c.target_points},
          {"translation_mm", t.norm() * 1e3},
          {"rotation_deg", rotationAngle(c.T_correction, Pose::Identity()) * 180.0 / M_PI},
          {"max_shift_mm", c.max_shift_m * 1e3},
          {"T_correction",
           {{"position", {t.x(), t.y(), t.z()}}, {"orientation", {q[0], q[1], q[2], q[3]}}}},
          {"converged", c.converged},
          {"iterations", c.iterations},
          {"fitness", c.fitness},
          {"inlier_rmse_mm", c.inlier_rmse_m * 1e3},
          {"overlap", c.overlap},
          {"weakest_constraint", c.weakest_constraint},
          {"weakest_direction",
           {c.weakest_direction.x(), c.weakest_direction.y(), c.weakest_direction.z()}},
          {"accepted", c.accepted},
          {"seconds", c.seconds}};
}

namespace {

std::vector<Port> cloudPort() { return {port<SensorCloud>("cloud")}; }

/// Below this weakest_constraint an accepted correction draws a warning: a few percent of the
/// surface normals along a direction are too few to pin the pass there.
constexpr double kWeakConstraint = 0.02;

/// The keys every aligning registration stage has.
struct RegistrationKeys {
  RegistrationOptions options;
  std::string reference = "first";
  std::string on_failure = "stop";

  void visitCommon(FieldVisitor& v) {
    v.choice("reference", reference, {"first", "sequential"},
             "align every pass to the first pass, or each to the union of those aligned before it");
    v.length("voxel", options.voxel_m,
             "both sides are averaged to voxels of this edge before aligning (0: every point)",
             Range::nonNegative());
    v.integer("max_iterations", options.max_iterations, "iterations at most (ICP/GICP: per level)",
              Range::atLeast(1));
    v.length("convergence_translation", options.convergence_translation_m,
             "converged when an update moves the pass by less than this ...", Range::positive());
    v.angle("convergence_rotation", options.convergence_rotation_rad,
            "... and turns it by less than this", Range::positive());
    v.length("inlier_distance", options.inlier_distance_m,
             "a pass's point within this of the reference is an inlier (fitness, RMSE, overlap)",
             Range::positive());
    v.number("min_fitness", options.min_fitness,
             "quality gate: fraction of the pass's points that are inliers",
             Range::closed(0.0, 1.0));
    v.length("max_rmse", options.max_rmse_m, "quality gate: point-to-plane RMSE of the inliers",
             Range::positive());
    v.choice("on_failure", on_failure, {"stop", "warn"},
             "when a pass fails the gate: stop the pipeline, or warn and keep it as recorded");
    options.reference = reference == "sequential" ? RegistrationReference::Sequential
                                                  : RegistrationReference::First;
  }
};

struct IcpKeys : RegistrationKeys {
  void visit(FieldVisitor& v) {
    visitCommon(v);
    v.length("max_correspondence", options.max_correspondence_m,
             "first level: matches farther apart are rejected", Range::positive());
    v.length("final_correspondence", options.final_correspondence_m,
             "second, fine level: matches farther apart are rejected (<= max_correspondence)",
             Range::positive());
  }
  void check(ConfigCheck& c) const { checkOptions(c, options); }
};

struct NdtKeys : RegistrationKeys {
  void visit(FieldVisitor& v) {
    visitCommon(v);
    v.length("resolution", options.ndt_resolution_m,
             "edge of the reference's normal-distribution cells", Range::positive());
    v.length("step_size", options.ndt_step_size_m, "largest step of the line search",
             Range::positive());
  }
  void check(ConfigCheck& c) const { checkOptions(c, options); }
};

/// Why a pass failed the gate.
std::string gateFailure(const PassCorrection& c, const RegistrationOptions& o) {
  std::ostringstream why;
  why << "pass '" << c.name << "' was not aligned reliably: converged "
      << (c.converged ? "yes" : "no") << " after " << c.iterations << " iterations, fitness "
      << c.fitness << " (min_fitness " << o.min_fitness << "), inlier RMSE "
      << c.inlier_rmse_m * 1e3 << " mm (max_rmse " << o.max_rmse_m * 1e3 << " mm)";
  return why.str();
}

/// registration.icp / .gicp / .ndt: one class, the method fixed by the stage name.
template <class Keys, RegistrationMethod kMethod>
class RegistrationStage final : public Stage {
 public:
  using Config = Keys;
  explicit RegistrationStage(Config config) : config_(std::move(config)) {
    config_.options.method = kMethod;
  }
  std::vector<Port> inputs() const override { return cloudPort(); }
  std::vector<Port> outputs() const override { return cloudPort(); }

  void run(StageContext& ctx) override {
    const auto& in = ctx.artifacts().get<SensorCloud>("cloud");
    if (in.empty())
      throw InputError("registration got an empty cloud: an earlier stage removed every point");
    RegistrationResult result = registerPasses(in, config_.options, ctx.progressCallback());
    nlohmann::json passes = nlohmann::json::array();
    std::vector<std::string> failures;
    for (const PassCorrection& c : result.passes) {
      passes.push_back(toJson(c));
      if (c.points == 0)
        ctx.warn("pass '" + c.name + "' has no points to align; it stays as recorded");
      else if (!c.accepted)
        failures.push_back(gateFailure(c, config_.options));
      else if (!c.is_reference && c.weakest_constraint < kWeakConstraint) {
        std::ostringstream why;
        why << "pass '" << c.name << "': its surfaces barely pin it along ("
            << c.weakest_direction.x() << ", " << c.weakest_direction.y() << ", "
            << c.weakest_direction.z() << ") (weakest_constraint " << c.weakest_constraint
            << "): few of the surfaces it shares with its reference face that way, so its "
               "correction along it is not to be trusted";
        ctx.warn(why.str());
      }
    }
    ctx.stats()["passes"] = std::move(passes);
    ctx.stats()["passes_corrected"] = result.passes.size() - failures.size();
    for (const std::string& why : failures) {
      if (config_.on_failure == "stop")
        throw InputError(why +
                         "; a misaligned pass smears the map (on_failure: warn keeps it "
                         "as recorded and goes on)");
      ctx.warn(why + "; it stays as recorded because on_failure is warn");
    }
    ctx.artifacts().put("cloud", std::move(result.cloud));
  }

 private:
  Config config_;
};

/// registration.none: the passes as recorded (the robot's poses are trusted).
class NoRegistrationStage final : public Stage {
 public:
  struct Config {
    void visit(FieldVisitor&) {}
  };
  explicit NoRegistrationStage(Config) {}
  std::vector<Port> inputs() const override { return cloudPort(); }
  std::vector<Port> outputs() const override { return cloudPort(); }
  void run(StageContext& ctx) override {
    const auto cloud = ctx.artifacts().shared<SensorCloud>("cloud");
    ctx.stats()["passes"] = cloud->passes;
    ctx.artifacts().put("cloud", cloud);
  }
};

}  // namespace

void registerRegistrationStages(Registry& registry) {
  registry.add(stageInfo<NoRegistrationStage>(
      "registration.none", "the passes as recorded: the robot's poses are trusted"));
  registry.add(stageInfo<RegistrationStage<IcpKeys, RegistrationMethod::Icp>>(
      "registration.icp",
      "each pass aligned to the first (or the ones before) by point-to-plane ICP; points and "
      "sensor poses move together"));
  registry.add(stageInfo<RegistrationStage<IcpKeys, RegistrationMethod::Gicp>>(
      "registration.gicp",
      "each pass aligned to the first (or the ones before) by Generalized-ICP; points and sensor "
      "poses move together"));
  registry.add(stageInfo<RegistrationStage<NdtKeys, RegistrationMethod::Ndt>>(
      "registration.ndt",
      "each pass aligned to the first (or the ones before) by PCL's Normal Distributions "
      "Transform; points and sensor poses move together"));
}

}  // namespace cellmap
