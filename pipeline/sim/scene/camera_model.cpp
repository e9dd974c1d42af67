#include "sim/scene/camera_model.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "sim/scene/counter_rng.h"
#include "sim/scene/surface_texture.h"

namespace metroloc::sim {

namespace {

constexpr int kTile = 4;                  // 4 x 4 pixels are cast as one packet
constexpr float kMinLightDistance2_m2 = 0.01f;  // no singularity right at a lamp
constexpr float kSkyProbe_m = 1000.0f;    // open sky: a ray straight up finds nothing this far
constexpr int kGammaTable = 65536;
constexpr int kLightLanes = 8;            // point lights are evaluated 8 at a time
using LightLanes = Eigen::Array<float, kLightLanes, 1>;

// A standard normal approximated by the Irwin-Hall sum of four 16-bit uniforms (|x| < 3.5).
inline float fastNormal(std::uint64_t h) {
  const float sum = static_cast<float>((h & 0xFFFF) + ((h >> 16) & 0xFFFF) + ((h >> 32) & 0xFFFF) + (h >> 48));
  return (sum * (1.0f / 65536.0f) - 2.0f) * 1.7320508f;
}

// Everything about the light of one frame, relative to the camera position.
struct Lighting {
  Eigen::Vector3d camera;
  struct Block {  // kLightLanes point lights
    LightLanes x, y, z, intensity;
  };
  std::vector<Block> blocks;
  struct Spot {
    Eigen::Vector3f position, axis;
    float intensity, cos_inner, cos_outer;
  };
  std::vector<Spot> spots;
  std::array<float, kSectionKindCount> ambient_lux{};
  float sky_cd_m2 = 0.0f;
  float up_share = 0.0f;
  std::uint32_t texture_seed = 0;
  float footprint_per_m = 0.0f;  // pixel footprint per metre of distance, 1 / focal length
};

Lighting frameLighting(const SceneWindow& scene, const CameraConfig& config, const Eigen::Vector3d& camera,
                       const std::vector<SpotLight>& spot_lights, std::uint64_t seed) {
  const SceneSpec& spec = scene.spec();
  Lighting L;
  L.camera = camera;
  const std::vector<PointLight> lights = scene.lightsNear(camera, config.light_radius_m, config.max_point_lights);
  for (std::size_t j = 0; j < lights.size(); j += kLightLanes) {
    Lighting::Block block;
    for (int k = 0; k < kLightLanes; ++k) {
      const bool real = j + k < lights.size();  // pad with dark lights far away
      const Eigen::Vector3f p = real ? Eigen::Vector3f((lights[j + k].position_world - camera).cast<float>())
                                     : Eigen::Vector3f(1e6f, 0.0f, 0.0f);
      block.x(k) = p.x();
      block.y(k) = p.y();
      block.z(k) = p.z();
      block.intensity(k) = real ? static_cast<float>(lights[j + k].intensity_cd) : 0.0f;
    }
    L.blocks.push_back(block);
  }
  for (const SpotLight& s : spot_lights) {
    L.spots.push_back({(s.position_world - camera).cast<float>(), s.axis_world.normalized().cast<float>(),
                       static_cast<float>(s.intensity_cd), static_cast<float>(std::cos(s.inner_half_angle_rad)),
                       static_cast<float>(std::cos(s.outer_half_angle_rad))});
  }
  L.ambient_lux[static_cast<int>(SectionKind::kOutdoor)] = static_cast<float>(spec.outdoor.ambient_lux);
  L.ambient_lux[static_cast<int>(SectionKind::kShieldTunnel)] = static_cast<float>(spec.fixtures.tunnel_ambient_lux);
  L.ambient_lux[static_cast<int>(SectionKind::kBoxTunnel)] = static_cast<float>(spec.fixtures.tunnel_ambient_lux);
  L.ambient_lux[static_cast<int>(SectionKind::kStation)] = static_cast<float>(spec.station.ambient_lux);
  L.ambient_lux[static_cast<int>(SectionKind::kCrossover)] = static_cast<float>(spec.crossover.ambient_lux);
  const bool open_sky = !scene.castRay(camera, Eigen::Vector3f::UnitZ(), kSkyProbe_m).hit();
  L.sky_cd_m2 = open_sky ? static_cast<float>(spec.outdoor.sky_luminance_cd_m2) : 0.0f;
  L.up_share = static_cast<float>(config.ambient_up_share);
  L.texture_seed = static_cast<std::uint32_t>(counterHash(seed, RngStream::kTexture, 0));
  L.footprint_per_m = static_cast<float>(1.0 / std::min(config.fx, config.fy));
  return L;
}

// Luminance (cd/m^2) of what a ray from the camera along `dir` sees.
float shade(const Lighting& L, const RayHit& hit, const Eigen::Vector3f& dir) {
  if (!hit.hit()) return L.sky_cd_m2;
  const MaterialProperties& m = materialProperties(hit.tag.material);
  const Eigen::Vector3f q = dir * hit.distance_m;  // hit point relative to the camera
  const Eigen::Vector3f& n = hit.normal_world;
  float E = L.ambient_lux[static_cast<int>(hit.tag.zone)] * (1.0f - L.up_share + L.up_share * n.z());
  // Point lights, kLightLanes at a time in SIMD lanes (blocks padded with dark lights).
  LightLanes sum = LightLanes::Zero();
  for (const Lighting::Block& b : L.blocks) {
    const LightLanes dx = b.x - q.x(), dy = b.y - q.y(), dz = b.z - q.z();
    const LightLanes d2 = (dx * dx + dy * dy + dz * dz).max(kMinLightDistance2_m2);
    const LightLanes dot = (n.x() * dx + n.y() * dy + n.z() * dz).max(0.0f);
    sum += b.intensity * dot / (d2 * d2.sqrt());
  }
  E += sum.sum();
  for (const Lighting::Spot& s : L.spots) {
    const Eigen::Vector3f l = s.position - q;
    const float d2 = std::max(l.squaredNorm(), kMinLightDistance2_m2), d = std::sqrt(d2);
    const float cosn = n.dot(l) / d, cosa = -s.axis.dot(l) / d;
    if (cosn <= 0.0f || cosa <= s.cos_outer) continue;
    float t = std::min(1.0f, (cosa - s.cos_outer) / std::max(s.cos_inner - s.cos_outer, 1e-6f));
    t = t * t * (3.0f - 2.0f * t);
    E += s.intensity * t * cosn / d2;
  }
  const Eigen::Vector3d p = L.camera + q.cast<double>();
  float albedo = m.albedo * textureFactor(m, p, L.texture_seed, hit.distance_m * L.footprint_per_m);
  if (hit.decal) albedo = decalAlbedo(*hit.decal, p, albedo);
  return albedo * E * static_cast<float>(M_1_PI) + m.emission_cd_m2;
}

}  // namespace

std::string validateCameraConfig(const CameraConfig& c) {
  std::ostringstream out;
  auto bad = [&](const char* field, double value, const char* what) {
    out << field << ": " << what << " (" << value << ")";
    return out.str();
  };
  if (!(c.width >= 8 && c.width <= 8192)) return bad("width", c.width, "must be in [8, 8192]");
  if (!(c.height >= 8 && c.height <= 8192)) return bad("height", c.height, "must be in [8, 8192]");
  if (!(c.fx > 0)) return bad("fx", c.fx, "must be positive");
  if (!(c.fy > 0)) return bad("fy", c.fy, "must be positive");
  if (!std::isfinite(c.cx)) return bad("cx", c.cx, "must be finite");
  if (!std::isfinite(c.cy)) return bad("cy", c.cy, "must be finite");
  if (!(c.exposure_s > 0 && c.exposure_s <= 1)) return bad("exposure_s", c.exposure_s, "must be in (0, 1]");
  if (!(c.gain > 0)) return bad("gain", c.gain, "must be positive");
  if (!(c.sensitivity_e_per_cd_m2_s > 0)) return bad("sensitivity_e_per_cd_m2_s", c.sensitivity_e_per_cd_m2_s, "must be positive");
  if (!(c.full_well_e > 0)) return bad("full_well_e", c.full_well_e, "must be positive");
  if (!(c.read_noise_e >= 0)) return bad("read_noise_e", c.read_noise_e, "must be zero or positive");
  if (!(c.gamma >= 1 && c.gamma <= 4)) return bad("gamma", c.gamma, "must be in [1, 4]");
  if (!(c.max_distance_m > 0)) return bad("max_distance_m", c.max_distance_m, "must be positive");
  if (!(c.light_radius_m >= 0)) return bad("light_radius_m", c.light_radius_m, "must be zero or positive");
  if (!(c.max_point_lights >= 0 && c.max_point_lights <= 256)) return bad("max_point_lights", c.max_point_lights, "must be in [0, 256]");
  if (!(c.ambient_up_share >= 0 && c.ambient_up_share <= 0.5)) return bad("ambient_up_share", c.ambient_up_share, "must be in [0, 0.5]");
  if (!(c.target_fill > 0 && c.target_fill < 1)) return bad("target_fill", c.target_fill, "must be in (0, 1)");
  if (!(c.highlight_percentile > 0.5 && c.highlight_percentile <= 1))
    return bad("highlight_percentile", c.highlight_percentile, "must be in (0.5, 1]");
  if (!(c.highlight_fill > c.target_fill && c.highlight_fill <= 1))
    return bad("highlight_fill", c.highlight_fill, "must be in (target_fill, 1]");
  if (!(c.min_exposure_s > 0 && c.min_exposure_s <= c.max_exposure_s)) return bad("min_exposure_s", c.min_exposure_s, "must be in (0, max_exposure_s]");
  if (!(c.max_exposure_s <= 1)) return bad("max_exposure_s", c.max_exposure_s, "must be at most 1");
  if (!(c.max_gain >= 1)) return bad("max_gain", c.max_gain, "must be at least 1");
  if (!(c.metering_step_px >= 1 && c.metering_step_px <= 64)) return bad("metering_step_px", c.metering_step_px, "must be in [1, 64]");
  return "";
}

SpotLight headLight(const Eigen::Isometry3d& T_world_light, const HeadLightSpec& spec) {
  constexpr double kDeg = M_PI / 180.0;
  SpotLight s;
  s.position_world = T_world_light.translation();
  s.axis_world = T_world_light.linear().col(0).normalized();
  s.intensity_cd = spec.intensity_cd;
  s.inner_half_angle_rad = spec.inner_half_angle_deg * kDeg;
  s.outer_half_angle_rad = spec.outer_half_angle_deg * kDeg;
  return s;
}

CameraRenderer::CameraRenderer(const CameraConfig& config) : config_(config) {
  const std::string error = validateCameraConfig(config);
  if (!error.empty()) throw std::invalid_argument(error);
  const CameraConfig& c = config_;
  directions_.resize(static_cast<std::size_t>(c.width) * c.height);
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u)
      directions_[static_cast<std::size_t>(v) * c.width + u] =
          Eigen::Vector3d((u - c.cx) / c.fx, (v - c.cy) / c.fy, 1.0).normalized().cast<float>();
  gamma_.resize(kGammaTable);
  for (int i = 0; i < kGammaTable; ++i)
    gamma_[i] = static_cast<std::uint8_t>(std::lround(255.0 * std::pow(i / double(kGammaTable - 1), 1.0 / c.gamma)));
}

CameraFrame CameraRenderer::renderFrame(const SceneWindow& scene, const Eigen::Isometry3d& T_world_camera,
                                        const std::vector<SpotLight>& spot_lights, std::uint64_t frame,
                                        std::uint64_t seed) const {
  const CameraConfig& c = config_;
  const Lighting L = frameLighting(scene, c, T_world_camera.translation(), spot_lights, seed);
  const Eigen::Matrix3f R = T_world_camera.linear().cast<float>();
  CameraFrame out;
  out.exposure_s = c.exposure_s;
  out.gain = c.gain;
  if (c.auto_exposure) {
    // Meter: the median luminance of a sparse grid of pixels, cast in packets.
    std::vector<Eigen::Vector3f> grid;
    for (int v = c.metering_step_px / 2; v < c.height; v += c.metering_step_px)
      for (int u = c.metering_step_px / 2; u < c.width; u += c.metering_step_px)
        grid.push_back(R * directions_[static_cast<std::size_t>(v) * c.width + u]);
    std::vector<float> metered(grid.size());
    tbb::parallel_for(std::size_t(0), (grid.size() + SceneWindow::kPacketSize - 1) / SceneWindow::kPacketSize,
                      [&](std::size_t p) {
                        const std::size_t first = p * SceneWindow::kPacketSize;
                        const int count = static_cast<int>(std::min<std::size_t>(SceneWindow::kPacketSize, grid.size() - first));
                        Eigen::Vector3d origins[SceneWindow::kPacketSize];
                        RayHit hits[SceneWindow::kPacketSize];
                        for (int i = 0; i < count; ++i) origins[i] = L.camera;
                        scene.castPacket(origins, &grid[first], count, static_cast<float>(c.max_distance_m), hits, false);
                        for (int i = 0; i < count; ++i) metered[first + i] = shade(L, hits[i], grid[first + i]);
                      });
    std::nth_element(metered.begin(), metered.begin() + metered.size() / 2, metered.end());
    const double median = std::max<double>(metered[metered.size() / 2], 1e-6);
    const std::size_t hk = std::min(metered.size() - 1, static_cast<std::size_t>(c.highlight_percentile * metered.size()));
    std::nth_element(metered.begin(), metered.begin() + hk, metered.end());
    const double highlight = std::max<double>(metered[hk], 1e-6);
    // Exposure first, then gain, to put the median at target_fill of the full well, unless that
    // would saturate the highlights.
    const double product = std::min(c.target_fill * c.full_well_e / (median * c.sensitivity_e_per_cd_m2_s),
                                    c.highlight_fill * c.full_well_e / (highlight * c.sensitivity_e_per_cd_m2_s));
    out.exposure_s = std::clamp(product, c.min_exposure_s, c.max_exposure_s);
    out.gain = std::clamp(product / out.exposure_s, 1.0, c.max_gain);
  }
  const float to_signal = static_cast<float>(out.exposure_s * c.sensitivity_e_per_cd_m2_s);
  const float full = static_cast<float>(c.full_well_e), read2 = static_cast<float>(c.read_noise_e * c.read_noise_e);
  const float to_unit = static_cast<float>(out.gain / c.full_well_e);
  const std::uint64_t noise_key = counterHash(seed, RngStream::kCameraNoise, frame);

  std::vector<std::uint8_t>& image = out.image;
  image.resize(static_cast<std::size_t>(c.width) * c.height);
  const int tiles_x = (c.width + kTile - 1) / kTile, tiles_y = (c.height + kTile - 1) / kTile;
  tbb::parallel_for(tbb::blocked_range<int>(0, tiles_y), [&](const tbb::blocked_range<int>& rows) {
    Eigen::Vector3d origins[SceneWindow::kPacketSize];
    Eigen::Vector3f dirs[SceneWindow::kPacketSize];
    RayHit hits[SceneWindow::kPacketSize];
    int pu[SceneWindow::kPacketSize], pv[SceneWindow::kPacketSize];
    for (int i = 0; i < SceneWindow::kPacketSize; ++i) origins[i] = L.camera;
    for (int ty = rows.begin(); ty < rows.end(); ++ty) {
      for (int tx = 0; tx < tiles_x; ++tx) {
        int count = 0;
        for (int j = 0; j < kTile; ++j)
          for (int i = 0; i < kTile; ++i) {
            const int u = tx * kTile + i, v = ty * kTile + j;
            if (u >= c.width || v >= c.height) continue;
            dirs[count] = R * directions_[static_cast<std::size_t>(v) * c.width + u];
            pu[count] = u;
            pv[count] = v;
            ++count;
          }
        scene.castPacket(origins, dirs, count, static_cast<float>(c.max_distance_m), hits, true);
        for (int k = 0; k < count; ++k) {
          const std::size_t pixel = static_cast<std::size_t>(pv[k]) * c.width + pu[k];
          const float signal = shade(L, hits[k], dirs[k]) * to_signal;  // electrons
          // Shot (Poisson, as Gaussian) and read noise together: variance signal + read^2.
          const float noisy = signal + std::sqrt(signal + read2) * fastNormal(mix64(noise_key ^ pixel));
          const float x = std::clamp(std::min(noisy, full) * to_unit, 0.0f, 1.0f);
          image[pixel] = gamma_[static_cast<int>(x * (kGammaTable - 1) + 0.5f)];
        }
      }
    }
  });
  return out;
}

double CameraRenderer::luminance(const SceneWindow& scene, const Eigen::Isometry3d& T_world_camera,
                                 const std::vector<SpotLight>& spot_lights, int u, int v, std::uint64_t seed) const {
  const CameraConfig& c = config_;
  const Lighting L = frameLighting(scene, c, T_world_camera.translation(), spot_lights, seed);
  const Eigen::Vector3f dir = T_world_camera.linear().cast<float>() * directions_[static_cast<std::size_t>(v) * c.width + u];
  return shade(L, scene.castRay(L.camera, dir, static_cast<float>(c.max_distance_m)), dir);
}

}  // namespace metroloc::sim
