// SceneWindow on Embree 3: one Embree scene per chunk (built once, in chunk-local coordinates),
// instanced into a top-level scene whose coordinates are relative to the window origin.
#include "sim/scene/scene_window.h"

#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <stdexcept>
#include <string>

#include "sim/scene/closest_point.h"

namespace metroloc::sim {

namespace {

struct LoadedChunk {
  SceneChunk data;
  RTCScene scene = nullptr;  // nullptr for a chunk without triangles
  unsigned instance = RTC_INVALID_GEOMETRY_ID;
};

void checkDevice(RTCDevice device, const char* what) {
  const RTCError error = rtcGetDeviceError(device);
  if (error != RTC_ERROR_NONE) throw std::runtime_error(std::string("embree: ") + what + " failed (error " +
                                                        std::to_string(static_cast<int>(error)) + ")");
}

}  // namespace

struct SceneWindow::Impl {
  SceneSpec spec;
  const TrackGeometry& track;
  std::uint64_t seed;
  RTCDevice device = nullptr;
  RTCScene top = nullptr;
  std::map<int, std::unique_ptr<LoadedChunk>> chunks;
  std::vector<const LoadedChunk*> by_instance;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // the window's float coordinates are relative to this

  Impl(const SceneSpec& s, const TrackGeometry& t, std::uint64_t sd) : spec(s), track(t), seed(sd) {}

  RTCScene commitChunk(const SceneChunk& chunk) {
    if (chunk.triangles.empty()) return nullptr;
    RTCScene scene = rtcNewScene(device);
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);  // built once, cast through thousands of times
    RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                                 3 * sizeof(float), chunk.vertices.size()));
    auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                   3 * sizeof(unsigned), chunk.triangles.size()));
    checkDevice(device, "allocating chunk buffers");
    std::memcpy(vertices, chunk.vertices.data(), chunk.vertices.size() * 3 * sizeof(float));
    std::memcpy(indices, chunk.triangles.data(), chunk.triangles.size() * 3 * sizeof(unsigned));
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(scene, geometry);
    rtcReleaseGeometry(geometry);
    rtcCommitScene(scene);
    checkDevice(device, "building a chunk");
    return scene;
  }

  void setInstanceTransform(const LoadedChunk& chunk) {
    RTCGeometry instance = rtcGetGeometry(top, chunk.instance);
    const Eigen::Vector3f t = (chunk.data.origin_world - origin).cast<float>();
    const float xfm[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, t.x(), t.y(), t.z()};  // 3x4 column major
    rtcSetGeometryTransform(instance, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
    rtcCommitGeometry(instance);
  }

  void release(LoadedChunk& chunk) {
    if (chunk.instance != RTC_INVALID_GEOMETRY_ID) rtcDetachGeometry(top, chunk.instance);
    if (chunk.scene) rtcReleaseScene(chunk.scene);
  }

  RayHit toHit(float tfar, unsigned geom, unsigned inst, unsigned prim, float nx, float ny, float nz,
               const Eigen::Vector3f& dir) const {
    RayHit hit;
    if (geom == RTC_INVALID_GEOMETRY_ID) return hit;
    const LoadedChunk& chunk = *by_instance[inst];
    hit.distance_m = tfar;
    Eigen::Vector3f n(nx, ny, nz);
    n.normalize();
    hit.normal_world = n.dot(dir) > 0 ? -n : n;
    hit.tag = chunk.data.tags[prim];
    if (hit.tag.decal >= 0) hit.decal = &chunk.data.decals[hit.tag.decal];
    return hit;
  }
};

SceneWindow::SceneWindow(const SceneSpec& spec, const TrackGeometry& track, std::uint64_t seed)
    : impl_(std::make_unique<Impl>(spec, track, seed)) {
  const std::string error = validateSceneSpec(spec);
  if (!error.empty()) throw std::invalid_argument(error);
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device) throw std::runtime_error("embree: cannot create a device");
  impl_->top = rtcNewScene(impl_->device);
  rtcSetSceneFlags(impl_->top, RTC_SCENE_FLAG_ROBUST);
  rtcCommitScene(impl_->top);
  checkDevice(impl_->device, "creating the scene");
}

SceneWindow::~SceneWindow() {
  for (auto& [index, chunk] : impl_->chunks) impl_->release(*chunk);
  if (impl_->top) rtcReleaseScene(impl_->top);
  if (impl_->device) rtcReleaseDevice(impl_->device);
}

void SceneWindow::prepare(double s_min_m, double s_max_m) {
  Impl& m = *impl_;
  const int k0 = chunkIndexAt(m.spec, m.track, s_min_m - kChunkOverhang_m);
  const int k1 = chunkIndexAt(m.spec, m.track, std::max(s_min_m, s_max_m));
  for (auto it = m.chunks.begin(); it != m.chunks.end();) {
    if (it->first < k0 || it->first > k1) {
      m.release(*it->second);
      it = m.chunks.erase(it);
    } else {
      ++it;
    }
  }
  std::vector<int> missing;
  for (int k = k0; k <= k1; ++k)
    if (!m.chunks.count(k)) missing.push_back(k);
  // Chunk geometry is independent per chunk: build it in parallel; Embree builds each BVH in parallel itself.
  std::vector<std::unique_ptr<LoadedChunk>> built(missing.size());
  tbb::parallel_for(std::size_t(0), missing.size(), [&](std::size_t i) {
    built[i] = std::make_unique<LoadedChunk>();
    built[i]->data = buildSceneChunk(m.spec, m.track, m.seed, missing[i]);
  });
  for (std::size_t i = 0; i < missing.size(); ++i) {
    built[i]->scene = m.commitChunk(built[i]->data);
    m.chunks[missing[i]] = std::move(built[i]);
  }

  // Re-centre the window on its first chunk and (re)attach the instances.
  m.origin = m.chunks.empty() ? Eigen::Vector3d::Zero() : m.chunks.begin()->second->data.origin_world;
  for (auto& [index, chunk] : m.chunks) {
    if (!chunk->scene) continue;
    if (chunk->instance == RTC_INVALID_GEOMETRY_ID) {
      RTCGeometry instance = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_INSTANCE);
      rtcSetGeometryInstancedScene(instance, chunk->scene);
      chunk->instance = rtcAttachGeometry(m.top, instance);
      rtcReleaseGeometry(instance);
    }
    if (m.by_instance.size() <= chunk->instance) m.by_instance.resize(chunk->instance + 1, nullptr);
    m.by_instance[chunk->instance] = chunk.get();
    m.setInstanceTransform(*chunk);
  }
  rtcCommitScene(m.top);
  checkDevice(m.device, "building the window");
}

RayHit SceneWindow::castRay(const Eigen::Vector3d& origin, const Eigen::Vector3f& direction, float max_distance_m) const {
  RayHit hit;
  castPacket(&origin, &direction, 1, max_distance_m, &hit, false);
  return hit;
}

void SceneWindow::castPacket(const Eigen::Vector3d* origins, const Eigen::Vector3f* directions, int count,
                             float max_distance_m, RayHit* hits, bool coherent) const {
  const Impl& m = *impl_;
  alignas(64) RTCRayHit16 packet;
  alignas(64) int valid[kPacketSize];
  for (int i = 0; i < kPacketSize; ++i) {
    const bool on = i < count;
    valid[i] = on ? -1 : 0;
    const Eigen::Vector3f o = on ? Eigen::Vector3f((origins[i] - m.origin).cast<float>()) : Eigen::Vector3f::Zero();
    const Eigen::Vector3f d = on ? directions[i] : Eigen::Vector3f(Eigen::Vector3f::UnitX());
    packet.ray.org_x[i] = o.x();
    packet.ray.org_y[i] = o.y();
    packet.ray.org_z[i] = o.z();
    packet.ray.dir_x[i] = d.x();
    packet.ray.dir_y[i] = d.y();
    packet.ray.dir_z[i] = d.z();
    packet.ray.tnear[i] = 0.0f;
    packet.ray.tfar[i] = max_distance_m;
    packet.ray.time[i] = 0.0f;
    packet.ray.mask[i] = 0xFFFFFFFFu;
    packet.ray.id[i] = static_cast<unsigned>(i);
    packet.ray.flags[i] = 0;
    packet.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    packet.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
  }
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  rtcIntersect16(valid, m.top, &context, &packet);
  for (int i = 0; i < count; ++i) {
    hits[i] = m.toHit(packet.ray.tfar[i], packet.hit.geomID[i], packet.hit.instID[0][i], packet.hit.primID[i],
                      packet.hit.Ng_x[i], packet.hit.Ng_y[i], packet.hit.Ng_z[i], directions[i]);
  }
}

namespace {

struct PointQueryState {
  const SceneChunk* chunk;
  Eigen::Vector3d p_local;  // the query point relative to the chunk origin, double precision
  double best_m;
  Eigen::Vector3d best_local;
  unsigned best_prim = RTC_INVALID_GEOMETRY_ID;
};

bool closestTriangle(RTCPointQueryFunctionArguments* args) {
  auto* state = static_cast<PointQueryState*>(args->userPtr);
  const auto& tri = state->chunk->triangles[args->primID];
  const auto& v = state->chunk->vertices;
  const Eigen::Vector3d q = closestPointOnTriangle(state->p_local, v[tri[0]].cast<double>(), v[tri[1]].cast<double>(),
                                                   v[tri[2]].cast<double>());
  const double d = (q - state->p_local).norm();
  if (d >= state->best_m) return false;
  state->best_m = d;
  state->best_local = q;
  state->best_prim = args->primID;
  args->query->radius = static_cast<float>(d);
  return true;
}

}  // namespace

std::optional<SurfacePoint> SceneWindow::nearestSurface(const Eigen::Vector3d& p, double max_radius_m) const {
  std::optional<SurfacePoint> best;
  double radius = max_radius_m;
  for (const auto& [index, chunk] : impl_->chunks) {
    if (!chunk->scene || chunk->data.bounds_world.exteriorDistance(p) > radius) continue;
    PointQueryState state{&chunk->data, p - chunk->data.origin_world, radius, Eigen::Vector3d::Zero()};
    RTCPointQuery query;
    query.x = static_cast<float>(state.p_local.x());
    query.y = static_cast<float>(state.p_local.y());
    query.z = static_cast<float>(state.p_local.z());
    query.time = 0.0f;
    query.radius = static_cast<float>(radius);
    RTCPointQueryContext context;
    rtcInitPointQueryContext(&context);
    rtcPointQuery(chunk->scene, &query, &context, closestTriangle, &state);
    if (state.best_prim == RTC_INVALID_GEOMETRY_ID) continue;
    radius = state.best_m;
    best = SurfacePoint{state.best_m, chunk->data.origin_world + state.best_local, chunk->data.tags[state.best_prim]};
  }
  return best;
}

double SceneWindow::distanceToSurface(const Eigen::Vector3d& p, double max_radius_m) const {
  const std::optional<SurfacePoint> s = nearestSurface(p, max_radius_m);
  return s ? s->distance_m : std::numeric_limits<double>::infinity();
}

std::vector<PointLight> SceneWindow::lightsNear(const Eigen::Vector3d& p, double radius_m, std::size_t max_count) const {
  std::vector<std::pair<double, PointLight>> found;
  for (const auto& [index, chunk] : impl_->chunks)
    for (const PointLight& light : chunk->data.lights) {
      const double d = (light.position_world - p).norm();
      if (d <= radius_m) found.push_back({d, light});
    }
  std::stable_sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<PointLight> out;
  for (std::size_t i = 0; i < found.size() && i < max_count; ++i) out.push_back(found[i].second);
  return out;
}

const SceneSpec& SceneWindow::spec() const { return impl_->spec; }
const TrackGeometry& SceneWindow::track() const { return impl_->track; }

std::vector<int> SceneWindow::loadedChunks() const {
  std::vector<int> out;
  for (const auto& [index, chunk] : impl_->chunks) out.push_back(index);
  return out;
}

const SceneChunk* SceneWindow::chunk(int index) const {
  auto it = impl_->chunks.find(index);
  return it == impl_->chunks.end() ? nullptr : &it->second->data;
}

std::size_t SceneWindow::triangleCount() const {
  std::size_t n = 0;
  for (const auto& [index, chunk] : impl_->chunks) n += chunk->data.triangles.size();
  return n;
}

}  // namespace metroloc::sim
