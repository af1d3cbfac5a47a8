#include "stages/localization/model.hpp"

#include <embree3/rtcore.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/surface/convex_hull.h>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <tuple>

#include "pipeline/core/embree_ray.hpp"
#include "pipeline/core/error.hpp"
#include "pipeline/io/mesh.hpp"

namespace cellmap {

TriangleModel loadModel(const std::filesystem::path& path, double scale) {
  if (!(std::isfinite(scale) && scale > 0.0))
    throw ConfigError("must be a positive finite number, got " + std::to_string(scale),
                      Location{path.string(), std::nullopt, "scale"});
  io::Mesh mesh = io::readMesh(path);
  TriangleModel model;
  model.vertices = std::move(mesh.vertices);
  model.triangles = std::move(mesh.triangles);
  model.file = path.string();
  for (Eigen::Vector3d& v : model.vertices) v *= scale;
  return model;
}

void checkModel(const TriangleModel& model) {
  const Location at{model.file, std::nullopt, {}};
  const auto n = static_cast<long long>(model.vertices.size());
  for (std::size_t f = 0; f < model.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k)
      if (model.triangles[f][k] < 0 || model.triangles[f][k] >= n)
        throw InputError("triangle " + std::to_string(f) + " indexes vertex " +
                             std::to_string(model.triangles[f][k]) + ", which does not exist (" +
                             std::to_string(n) + " vertices)",
                         at);
  for (std::size_t i = 0; i < model.vertices.size(); ++i)
    if (!model.vertices[i].allFinite())
      throw InputError("vertex " + std::to_string(i) + " is not finite", at);
}

namespace {

/// Edges used by exactly one triangle, with vertices welded where they coincide to within
/// `weld_m` (an STL stores every triangle's corners apart); positions taken from `corner` (the
/// bounding box's, so that the weld grid's indices stay within the model's size over weld_m).
std::size_t openEdges(const TriangleModel& model, const Eigen::Vector3d& corner, double weld_m) {
  std::map<std::tuple<long long, long long, long long>, int> ids;
  std::vector<int> welded;
  welded.reserve(model.vertices.size());
  for (const Eigen::Vector3d& p : model.vertices) {
    const Eigen::Vector3d v = p - corner;
    const auto key = std::make_tuple(std::llround(v.x() / weld_m), std::llround(v.y() / weld_m),
                                     std::llround(v.z() / weld_m));
    welded.push_back(ids.emplace(key, static_cast<int>(ids.size())).first->second);
  }
  std::map<std::pair<int, int>, int> uses;
  for (const Eigen::Vector3i& t : model.triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = welded[t[k]], b = welded[t[(k + 1) % 3]];
      if (a != b) ++uses[std::minmax(a, b)];
    }
  return static_cast<std::size_t>(
      std::count_if(uses.begin(), uses.end(), [](const auto& e) { return e.second == 1; }));
}

struct DeviceDeleter {
  void operator()(RTCDevice d) const { rtcReleaseDevice(d); }
};
struct SceneDeleter {
  void operator()(RTCScene s) const { rtcReleaseScene(s); }
};

/// The model's triangles in one Embree scene, to find the first triangle a ray meets.
class FirstHit {
 public:
  explicit FirstHit(const TriangleModel& model) : device_(rtcNewDevice(nullptr)) {
    if (!device_) throw Error("Embree: cannot create a device");
    scene_.reset(rtcNewScene(device_.get()));
    RTCGeometry geometry = rtcNewGeometry(device_.get(), RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vertices = static_cast<float*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                3 * sizeof(float), model.vertices.size()));
    auto* indices = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(unsigned), model.triangles.size()));
    if (vertices == nullptr || indices == nullptr) {
      rtcReleaseGeometry(geometry);
      throw Error("Embree: cannot allocate the mesh's buffers");
    }
    for (std::size_t i = 0; i < model.vertices.size(); ++i)
      for (int k = 0; k < 3; ++k) vertices[3 * i + k] = static_cast<float>(model.vertices[i][k]);
    for (std::size_t i = 0; i < model.triangles.size(); ++i)
      for (int k = 0; k < 3; ++k) indices[3 * i + k] = static_cast<unsigned>(model.triangles[i][k]);
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(scene_.get(), geometry);
    rtcReleaseGeometry(geometry);
    rtcCommitScene(scene_.get());
    if (rtcGetDeviceError(device_.get()) != RTC_ERROR_NONE)
      throw Error("Embree: cannot build the mesh's BVH");
  }

  /// The index of the first triangle on origin + t * direction, t in (0, tmax], or -1.
  [[nodiscard]] long long operator()(const Eigen::Vector3d& origin,
                                     const Eigen::Vector3d& direction, double tmax) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh = embreeRay(origin, direction, 0.0, tmax);
    rtcIntersect1(scene_.get(), &context, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return -1;
    return rh.hit.primID;
  }

 private:
  std::unique_ptr<RTCDeviceTy, DeviceDeleter> device_;
  std::unique_ptr<RTCSceneTy, SceneDeleter> scene_;
};

Eigen::Vector3d unitNormal(const TriangleModel& model, const Eigen::Vector3i& t) {
  const Eigen::Vector3d n = (model.vertices[t[1]] - model.vertices[t[0]])
                                .cross(model.vertices[t[2]] - model.vertices[t[0]]);
  const double length = n.norm();
  return length > 0.0 ? Eigen::Vector3d(n / length) : Eigen::Vector3d::Zero();
}

}  // namespace

TriangleModel fillOpenings(const TriangleModel& model, double cell_m, OpeningFill* report,
                           const std::string& key) {
  if (!(std::isfinite(cell_m) && cell_m > 0.0))
    throw ConfigError("must be > 0, got " + std::to_string(cell_m),
                      Location{"", std::nullopt, "fill_openings cell"});
  checkModel(model);
  if (model.triangles.size() > kMaxFillTriangles)
    throw ConfigError("the mesh's " + std::to_string(model.triangles.size()) +
                          " triangles are more than the " + std::to_string(kMaxFillTriangles) +
                          " whose openings cellmap closes: close the mesh in CAD, or decimate it",
                      Location{model.file, std::nullopt, key});
  OpeningFill fill;
  TriangleModel closed = model;
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& v : model.vertices) box.extend(v);
  const double diameter = box.isEmpty() ? 0.0 : box.diagonal().norm();
  // A hull of diameter d has at most pi d^2 of surface: with pieces of d / 256 or more, at most
  // about 1.6 million of them.
  cell_m = std::max(cell_m, diameter / 256.0);
  fill.open_edges =
      openEdges(model, box.isEmpty() ? Eigen::Vector3d(Eigen::Vector3d::Zero()) : box.min(),
                1e-7 * diameter + std::numeric_limits<double>::min());
  // Hull and rays in float about the box's centre: a part far from its file's origin keeps its
  // precision.
  const Eigen::Vector3d origin =
      box.isEmpty() ? Eigen::Vector3d(Eigen::Vector3d::Zero()) : Eigen::Vector3d(box.center());
  TriangleModel centred = model;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (Eigen::Vector3d& v : centred.vertices) {
    v -= origin;
    scatter += v * v.transpose();
  }
  // A flat mesh (in any orientation) has no inside, and qhull cannot make its hull.
  const double thinnest =
      model.vertices.empty()
          ? 0.0
          : std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(
                                        scatter / static_cast<double>(model.vertices.size()))
                                        .eigenvalues()
                                        .minCoeff()));
  if (fill.open_edges == 0 || !(thinnest > 1e-6 * diameter)) {
    if (report) *report = fill;
    return closed;
  }

  pcl::PointCloud<pcl::PointXYZ>::Ptr points(new pcl::PointCloud<pcl::PointXYZ>);
  for (const Eigen::Vector3d& v : centred.vertices)
    points->push_back(pcl::PointXYZ(static_cast<float>(v.x()), static_cast<float>(v.y()),
                                    static_cast<float>(v.z())));
  pcl::ConvexHull<pcl::PointXYZ> qhull;
  qhull.setDimension(3);
  qhull.setInputCloud(points);
  pcl::PointCloud<pcl::PointXYZ> hull_points;
  std::vector<pcl::Vertices> facets;
  qhull.reconstruct(hull_points, facets);
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& p : hull_points) centre += p.getVector3fMap().cast<double>();
  if (!hull_points.empty()) centre /= static_cast<double>(hull_points.size());
  const auto corner = [&](const pcl::Vertices& facet, int k) -> Eigen::Vector3d {
    return hull_points[facet.vertices[static_cast<std::size_t>(k)]].getVector3fMap().cast<double>();
  };

  const FirstHit first_hit(centred);
  const double offset = 1e-5 * diameter;
  std::vector<std::array<Eigen::Vector3d, 3>> pending;
  std::size_t pieces = 0;
  for (const pcl::Vertices& facet : facets) {
    if (facet.vertices.size() != 3) continue;
    Eigen::Vector3d a = corner(facet, 0), b = corner(facet, 1), c = corner(facet, 2);
    Eigen::Vector3d normal = (b - a).cross(c - a);
    if (!(normal.norm() > 0.0)) continue;
    normal.normalize();
    if (normal.dot((a + b + c) / 3.0 - centre) < 0.0) {
      std::swap(b, c);
      normal = -normal;
    }
    pending.assign(1, {a, b, c});
    while (!pending.empty()) {
      std::array<Eigen::Vector3d, 3> t = pending.back();
      pending.pop_back();
      // Split the longest edge at its middle, keeping the winding: (p, q, r) -> (p, m, r),
      // (m, q, r) with the longest edge p-q.
      int longest = 0;
      double length = 0.0;
      for (int k = 0; k < 3; ++k)
        if (const double l = (t[(k + 1) % 3] - t[k]).norm(); l > length) {
          length = l;
          longest = k;
        }
      if (length > cell_m) {
        const Eigen::Vector3d& p = t[longest];
        const Eigen::Vector3d& q = t[(longest + 1) % 3];
        const Eigen::Vector3d& r = t[(longest + 2) % 3];
        const Eigen::Vector3d m = 0.5 * (p + q);
        pending.push_back({m, q, r});
        pending.push_back({p, m, r});
        continue;
      }
      if (++pieces > kMaxFillPieces)
        throw ConfigError("would cut the mesh's convex hull into more than " +
                              std::to_string(kMaxFillPieces) +
                              " pieces: close the mesh in CAD, or decimate it",
                          Location{model.file, std::nullopt, key});
      const Eigen::Vector3d mid = (t[0] + t[1] + t[2]) / 3.0;
      const long long hit = first_hit(mid + offset * normal, -normal, 2.0 * diameter + offset);
      // Meeting nothing, the ray went through a hole of the part (a pipe's end): left open.
      if (hit < 0) continue;
      // Seen from behind: the ray, going in, meets a face whose outside points further in.
      if (unitNormal(model, model.triangles[static_cast<std::size_t>(hit)]).dot(-normal) <= 0.0)
        continue;
      const int base = static_cast<int>(closed.vertices.size());
      for (const Eigen::Vector3d& v : t) closed.vertices.push_back(v + origin);
      closed.triangles.emplace_back(base, base + 1, base + 2);
      ++fill.added_triangles;
      fill.added_area_m2 += 0.5 * (t[1] - t[0]).cross(t[2] - t[0]).norm();
    }
  }
  if (report) *report = fill;
  return closed;
}

void SamplingOptions::validate() const {
  if (!(std::isfinite(spacing_m) && spacing_m > 0.0))
    throw ConfigError("must be > 0, got " + std::to_string(spacing_m),
                      Location{"", std::nullopt, spacing_key});
  if (view_directions) {
    if (view_directions->empty())
      throw ConfigError("must hold at least one direction when set",
                        Location{"", std::nullopt, "sampling.view_directions"});
    for (const Eigen::Vector3d& d : *view_directions)
      if (!d.allFinite() || d.norm() == 0.0)
        throw ConfigError("every direction must be finite and non-zero",
                          Location{"", std::nullopt, "sampling.view_directions"});
  }
}

SampledModel sampleSurface(const TriangleModel& model, const SamplingOptions& options) {
  options.validate();
  checkModel(model);

  // The faces to sample, with their cumulative area for area-weighted selection.
  std::vector<int> faces;
  std::vector<Eigen::Vector3d> face_normals;
  std::vector<double> cumulative_area;
  double area = 0.0;
  for (std::size_t f = 0; f < model.triangles.size(); ++f) {
    const Eigen::Vector3i& t = model.triangles[f];
    const Eigen::Vector3d cross = (model.vertices[t[1]] - model.vertices[t[0]])
                                      .cross(model.vertices[t[2]] - model.vertices[t[0]]);
    const double twice_area = cross.norm();
    if (!(twice_area > 0.0)) continue;
    const Eigen::Vector3d normal = cross / twice_area;
    if (options.view_directions) {
      const auto& rays = *options.view_directions;
      const bool seen = std::any_of(rays.begin(), rays.end(), [&](const Eigen::Vector3d& ray) {
        return normal.dot(ray) < 0.0;
      });
      if (!seen) continue;
    }
    area += 0.5 * twice_area;
    faces.push_back(static_cast<int>(f));
    face_normals.push_back(normal);
    cumulative_area.push_back(area);
  }

  // The count before anything is allocated: a fine spacing on a large mesh would make billions.
  const double planned = std::round(area / (options.spacing_m * options.spacing_m));
  if (!(planned <= static_cast<double>(kMaxModelSamples))) {
    char text[256];
    std::snprintf(text, sizeof text,
                  "%g m on the mesh's %g m^2 would make %.3g surface samples, more than the %zu "
                  "cellmap makes: choose a larger spacing (or check the mesh's units)",
                  options.spacing_m, area, planned, kMaxModelSamples);
    throw ConfigError(text, Location{model.file, std::nullopt, options.spacing_key});
  }
  SampledModel samples;
  samples.area_m2 = area;
  const auto count = static_cast<std::size_t>(planned);
  samples.points.reserve(count);
  samples.normals.reserve(count);
  std::mt19937 rng(options.seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (std::size_t i = 0; i < count; ++i) {
    const double a = uniform(rng) * area;
    const auto k = static_cast<std::size_t>(std::min<std::ptrdiff_t>(
        std::upper_bound(cumulative_area.begin(), cumulative_area.end(), a) -
            cumulative_area.begin(),
        static_cast<std::ptrdiff_t>(faces.size()) - 1));
    const Eigen::Vector3i& t = model.triangles[faces[k]];
    // Uniform on the triangle: the square-root warp of two uniforms.
    const double r1 = std::sqrt(uniform(rng));
    const double r2 = uniform(rng);
    samples.points.push_back((1.0 - r1) * model.vertices[t[0]] +
                             r1 * (1.0 - r2) * model.vertices[t[1]] +
                             r1 * r2 * model.vertices[t[2]]);
    samples.normals.push_back(face_normals[k]);
  }
  return samples;
}

}  // namespace cellmap
