// The camera renderer: lighting by section kind and head light, the head light's physical scaling,
// shot and read noise of the configured size, and determinism across thread counts.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <algorithm>
#include <numeric>

#include "sim/scene/camera_model.h"
#include "test_scenes.h"
#include "test_tracks.h"

namespace metroloc::sim {
namespace {

using testing::CircularTrack;
using testing::singleSection;
using testing::StraightTrack;

// A forward-looking camera (optical frame: x right, y down, z forward) above the track.
Eigen::Isometry3d cameraOnTrack(const TrackGeometry& track, double s, double height_m = 2.2) {
  Eigen::Isometry3d T = trackPose(track, s);
  T.translate(Eigen::Vector3d(0.3, 0, height_m));
  Eigen::Matrix3d R_track_camera;
  R_track_camera.col(0) = -Eigen::Vector3d::UnitY();
  R_track_camera.col(1) = -Eigen::Vector3d::UnitZ();
  R_track_camera.col(2) = Eigen::Vector3d::UnitX();
  T.rotate(R_track_camera);
  return T;
}

std::vector<SpotLight> headLightsAt(const TrackGeometry& track, double s, double intensity_cd = 40000.0) {
  HeadLightSpec spec;
  spec.intensity_cd = intensity_cd;
  Eigen::Isometry3d T = trackPose(track, s);
  T.translate(Eigen::Vector3d(0.5, 0, 1.2));
  return {headLight(T, spec)};
}

double mean(const std::vector<std::uint8_t>& image) {
  return std::accumulate(image.begin(), image.end(), 0.0) / image.size();
}

CameraConfig smallCamera() {
  CameraConfig c;
  c.width = 320;
  c.height = 180;
  c.fx = c.fy = 233.3;
  c.cx = 160;
  c.cy = 90;
  c.auto_exposure = false;  // fixed exposure: images compare scene light directly
  return c;
}

double median(std::vector<std::uint8_t> image) {
  std::nth_element(image.begin(), image.begin() + image.size() / 2, image.end());
  return image[image.size() / 2];
}

TEST(CameraRenderer, TunnelIsDarkWithoutHeadLightAndStationIsBright) {
  const CircularTrack track(600, 300, 0.03);
  SceneSpec spec;
  spec.sections = {{SectionKind::kShieldTunnel, 50, 300}, {SectionKind::kStation, 300, 440},
                   {SectionKind::kShieldTunnel, 440, 600}};
  SceneWindow scene(spec, track, 1);
  const CameraRenderer camera(smallCamera());
  for (std::uint64_t seed : {1, 2, 3}) {
    SCOPED_TRACE(seed);
    const double s_tunnel = 150 + 10 * seed, s_station = 330 + 10 * seed;
    scene.prepare(s_tunnel - 5, s_tunnel + 150);
    const double dark = mean(camera.render(scene, cameraOnTrack(track, s_tunnel), {}, 0, seed));
    const double lit = mean(camera.render(scene, cameraOnTrack(track, s_tunnel), headLightsAt(track, s_tunnel), 0, seed));
    scene.prepare(s_station - 5, s_station + 150);
    const double station = mean(camera.render(scene, cameraOnTrack(track, s_station), {}, 0, seed));
    EXPECT_GT(lit, dark + 25);
    EXPECT_GT(station, dark + 60);
    EXPECT_LT(station, 250);  // bright, not blown out
  }
}

TEST(CameraRenderer, TunnelWithoutAnyLampIsNearlyBlack) {
  const StraightTrack track(400);
  SceneSpec spec = singleSection(SectionKind::kShieldTunnel, 50, 350);
  const CameraRenderer camera(smallCamera());
  const double with_lamps = [&] {
    SceneWindow scene(spec, track, 1);
    scene.prepare(140, 300);
    return mean(camera.render(scene, cameraOnTrack(track, 150), {}, 0, 1));
  }();
  spec.fixtures.lamp_intensity_cd = 0.0;
  SceneWindow scene(spec, track, 1);
  scene.prepare(140, 300);
  const double without = mean(camera.render(scene, cameraOnTrack(track, 150), {}, 0, 1));
  EXPECT_LT(without, 15);  // stray light only, lenses still glowing
  EXPECT_GT(with_lamps, without + 10);
}

TEST(CameraRenderer, HeadLightAddsLightInProportionToItsIntensity) {
  const StraightTrack track(400);
  SceneWindow scene(singleSection(SectionKind::kShieldTunnel, 50, 350), track, 2);
  scene.prepare(140, 300);
  const CameraRenderer camera(smallCamera());
  const Eigen::Isometry3d T = cameraOnTrack(track, 150);
  int lit_pixels = 0;
  for (int v = 20; v < 180; v += 20)
    for (int u = 10; u < 320; u += 30) {
      const double off = camera.luminance(scene, T, {}, u, v, 1);
      const double once = camera.luminance(scene, T, headLightsAt(track, 150, 20000), u, v, 1) - off;
      const double twice = camera.luminance(scene, T, headLightsAt(track, 150, 40000), u, v, 1) - off;
      EXPECT_NEAR(twice, 2 * once, 1e-3 * twice + 1e-5);
      lit_pixels += once > 0.1;
    }
  EXPECT_GT(lit_pixels, 30);
}

TEST(CameraRenderer, NoiseIsShotPlusReadNoise) {
  const StraightTrack track(400);
  SceneWindow scene(singleSection(SectionKind::kStation, 50, 350), track, 2);
  scene.prepare(140, 300);
  for (double read_noise : {5.0, 40.0}) {
    CameraConfig c = smallCamera();
    c.gamma = 1.0;  // linear output: DN = 255 * gain * electrons / full well
    c.read_noise_e = read_noise;
    c.exposure_s = 0.005;
    const CameraRenderer camera(c);
    const Eigen::Isometry3d T = cameraOnTrack(track, 150);
    const std::vector<std::uint8_t> a = camera.render(scene, T, {}, 1, 7), b = camera.render(scene, T, {}, 2, 7);
    const double dn_per_e = 255.0 * c.gain / c.full_well_e;
    double sum2 = 0;
    int n = 0;
    for (int v = 3; v < c.height; v += 4)
      for (int u = 3; u < c.width; u += 4) {
        const double electrons = camera.luminance(scene, T, {}, u, v, 7) * c.exposure_s * c.sensitivity_e_per_cd_m2_s;
        if (electrons < 100 || electrons > 0.8 * c.full_well_e) continue;  // away from black and saturation
        const std::size_t i = static_cast<std::size_t>(v) * c.width + u;
        // Difference of two frames: twice the noise variance, plus the rounding of each.
        const double sigma2 = 2 * (dn_per_e * dn_per_e * (electrons + read_noise * read_noise) + 1.0 / 12);
        sum2 += (double(a[i]) - double(b[i])) * (double(a[i]) - double(b[i])) / sigma2;
        ++n;
      }
    SCOPED_TRACE(read_noise);
    ASSERT_GT(n, 1000);
    EXPECT_NEAR(std::sqrt(sum2 / n), 1.0, 0.1);
  }
}

double percentile(std::vector<std::uint8_t> v, double q) {
  const std::size_t k = static_cast<std::size_t>(q * (v.size() - 1));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

TEST(CameraRenderer, AutoExposurePutsTheMedianAtMidGreyWithinItsLimits) {
  const StraightTrack track(600);
  SceneSpec spec;
  spec.sections = {{SectionKind::kShieldTunnel, 200, 600}};
  SceneWindow scene(spec, track, 1);
  CameraConfig c = smallCamera();
  c.auto_exposure = true;
  const CameraRenderer camera(c);
  const double mid_grey = 255.0 * std::pow(c.target_fill, 1.0 / c.gamma);
  for (std::uint64_t seed : {1, 2, 3}) {
    SCOPED_TRACE(seed);
    // Daylight on the approach: a short exposure, not blown out.
    scene.prepare(40, 250);
    const double s_out = 50 + 20 * seed;
    const CameraFrame day = camera.renderFrame(scene, cameraOnTrack(track, s_out), {}, 0, seed);
    EXPECT_LT(day.exposure_s, 0.001);
    EXPECT_EQ(day.gain, 1.0);
    EXPECT_NEAR(median(day.image), mid_grey, 20);
    // In the tunnel with the head light: the highlights (the head light's spot) are kept below
    // saturation, so the median is at most mid grey, and the image is not black.
    scene.prepare(290, 500);
    const double s_in = 300 + 20 * seed;
    const CameraFrame lit = camera.renderFrame(scene, cameraOnTrack(track, s_in), headLightsAt(track, s_in), 0, seed);
    EXPECT_GT(lit.exposure_s, 10 * day.exposure_s);
    EXPECT_LE(median(lit.image), mid_grey + 20);
    EXPECT_GT(median(lit.image), 40);
    EXPECT_LT(percentile(lit.image, 0.95), 250);
  }
  // Without head light and tunnel lamps the camera runs out of exposure and gain: the image stays dark.
  spec.fixtures.lamp_intensity_cd = 0.0;
  SceneWindow unlit(spec, track, 1);
  unlit.prepare(290, 500);
  const CameraFrame dark = camera.renderFrame(unlit, cameraOnTrack(track, 320), {}, 0, 1);
  EXPECT_EQ(dark.exposure_s, c.max_exposure_s);
  EXPECT_EQ(dark.gain, c.max_gain);
  EXPECT_LT(median(dark.image), mid_grey - 30);
}

std::vector<std::uint8_t> renderWithThreads(int threads, const TrackGeometry& track) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  SceneWindow scene(singleSection(SectionKind::kShieldTunnel, 50, 350), track, 5);
  scene.prepare(140, 300);
  return CameraRenderer(CameraConfig{}).render(scene, cameraOnTrack(track, 150), headLightsAt(track, 150), 3, 11);
}

TEST(CameraRenderer, IsBitIdenticalWithOneAndTwoThreads) {
  const CircularTrack track(400, 300, 0.03);
  const std::vector<std::uint8_t> one = renderWithThreads(1, track), two = renderWithThreads(2, track);
  ASSERT_EQ(one.size(), 960u * 540u);
  EXPECT_TRUE(one == two);
  EXPECT_GT(mean(one), 5.0);
}

}  // namespace
}  // namespace metroloc::sim
