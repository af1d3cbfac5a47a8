#include "tools/simulator/scene.hpp"

#include <embree3/rtcore.h>

#include <cmath>
#include <limits>

#include "pipeline/core/embree_ray.hpp"
#include "pipeline/core/error.hpp"

namespace cellmap::sim {

namespace {

struct DeviceDeleter {
  void operator()(RTCDevice d) const { rtcReleaseDevice(d); }
};
struct SceneDeleter {
  void operator()(RTCScene s) const { rtcReleaseScene(s); }
};
using DevicePtr = std::unique_ptr<RTCDeviceTy, DeviceDeleter>;
using ScenePtr = std::unique_ptr<RTCSceneTy, SceneDeleter>;

void check(RTCDevice device, const std::string& what) {
  const RTCError e = rtcGetDeviceError(device);
  if (e != RTC_ERROR_NONE)
    throw Error("Embree failed to " + what + " (error " + std::to_string(static_cast<int>(e)) +
                ")");
}

}  // namespace

struct Scene::Impl {
  DevicePtr device;
  ScenePtr scene;
  bool committed = false;
};

Scene::Scene() : impl_(std::make_unique<Impl>()) {
  impl_->device.reset(rtcNewDevice(nullptr));
  if (!impl_->device) throw Error("Embree: cannot create a device");
  impl_->scene.reset(rtcNewScene(impl_->device.get()));
  check(impl_->device.get(), "create a scene");
  rtcSetSceneBuildQuality(impl_->scene.get(), RTC_BUILD_QUALITY_HIGH);
}

Scene::~Scene() = default;
Scene::Scene(Scene&&) noexcept = default;
Scene& Scene::operator=(Scene&&) noexcept = default;

std::size_t Scene::addMesh(std::string name, const TriangleMesh& mesh, const Pose& T_world_mesh) {
  if (impl_->committed)
    throw Error(
        "a mesh was added to the simulator's scene after it was built: a bug in cellmap, please "
        "report it",
        {}, Exit::Internal);
  RTCDevice device = impl_->device.get();
  RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  check(device, "create a triangle geometry");
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0,
                                                               RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                               mesh.vertices.size()));
  auto* indices = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                              3 * sizeof(unsigned), mesh.triangles.size()));
  if (vertices == nullptr || indices == nullptr) {
    rtcReleaseGeometry(geometry);
    throw Error("Embree: cannot allocate the buffers of mesh '" + name + "'");
  }
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3d p = T_world_mesh * mesh.vertices[i].cast<double>();
    for (int k = 0; k < 3; ++k) vertices[3 * i + k] = static_cast<float>(p[k]);
  }
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) indices[3 * i + k] = static_cast<unsigned>(mesh.triangles[i][k]);
  rtcCommitGeometry(geometry);
  const auto id = static_cast<unsigned>(names_.size());
  rtcAttachGeometryByID(impl_->scene.get(), geometry, id);
  rtcReleaseGeometry(geometry);  // the scene holds its own reference
  check(device, "add mesh '" + name + "'");
  names_.push_back(std::move(name));
  return id;
}

void Scene::commit() {
  rtcCommitScene(impl_->scene.get());
  check(impl_->device.get(), "build the BVH");
  impl_->committed = true;
}

std::optional<Hit> Scene::intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                    double tmax) const {
  const Eigen::Vector3d dir = direction.normalized();
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh = embreeRay(origin, dir, 0.0, tmax);
  rtcIntersect1(impl_->scene.get(), &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  Hit hit;
  hit.distance = rh.ray.tfar;
  hit.mesh = rh.hit.geomID;
  Eigen::Vector3d n(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
  n.normalize();
  if (n.dot(dir) > 0) n = -n;
  hit.normal = n;
  return hit;
}

bool Scene::occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double tmin,
                     double tmax) const {
  const Eigen::Vector3d dir = direction.normalized();
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray = embreeRay(origin, dir, tmin, tmax).ray;
  rtcOccluded1(impl_->scene.get(), &context, &ray);
  // Embree marks an occluded ray by setting tfar to -inf.
  return ray.tfar < 0.0f;
}

std::optional<std::size_t> Scene::find(const std::string& name) const {
  for (std::size_t i = 0; i < names_.size(); ++i)
    if (names_[i] == name) return i;
  return std::nullopt;
}

}  // namespace cellmap::sim
