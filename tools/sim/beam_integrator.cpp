#include "beam_integrator.hpp"

#include <stdexcept>
#include <utility>

namespace excov::sim {

BeamModel beam_model(const gen::Config& c, const DepthNoise& noise) {
  BeamModel m;
  m.noise = {noise.enabled, noise.a, noise.b, noise.c};
  m.sigma = c.sensor.sigma;
  m.l_occ = log_odds_256(c.sensor.p_occupied);
  m.l_free = log_odds_256(c.sensor.p_free);
  m.max_range = c.camera.depth_far;
  return m;
}

VoxelMap::LogOddsLimits map_limits(const gen::Config& c) {
  return {log_odds_256(c.sensor.clamp_min), log_odds_256(c.sensor.clamp_max)};
}

DepthIntrinsics depth_intrinsics(const gen::Config& c) {
  return {c.camera.width, c.camera.height, c.camera.fx, c.camera.fy, c.camera.cx, c.camera.cy};
}

DepthFrame depth_frame(const DepthImage& image) {
  return {image.width, image.height, DepthEncoding::kFloat32Metres, image.depth.data(),
          static_cast<std::size_t>(image.width) * sizeof(float)};
}

DepthPose depth_pose(const CameraPose& pose) {
  DepthPose p;
  for (int a = 0; a < 3; ++a) {
    p.centre[a] = pose.centre[a];
    for (int b = 0; b < 3; ++b) p.R_wc[3 * a + b] = pose.R_wc(a, b);
  }
  return p;
}

namespace {
DepthIntegrator make(const gen::CameraModel& camera, const BeamModel& model) {
  std::vector<PixelRay> rays;
  rays.reserve(camera.pixel_rays().size());
  for (const auto& r : camera.pixel_rays()) rays.push_back({r.x(), r.y()});
  auto made = DepthIntegrator::from_rays(camera.width(), camera.height(), std::move(rays), model);
  if (!made) throw std::invalid_argument(made.error().message);
  return std::move(made).value();
}

std::size_t checked(Result<std::size_t> r) {
  if (!r) throw std::invalid_argument(r.error().message);
  return r.value();
}
}  // namespace

BeamIntegrator::BeamIntegrator(const gen::CameraModel& camera, BeamModel model) : integrator_(make(camera, model)) {}

std::size_t BeamIntegrator::integrate(VoxelMap& map, const DepthImage& image, const CameraPose& pose, unsigned threads) {
  return checked(integrator_.integrate(map, depth_frame(image), depth_pose(pose), threads));
}

std::size_t BeamIntegrator::integrate_reference(VoxelMap& map, const DepthImage& image, const CameraPose& pose) {
  return checked(integrator_.integrate_reference(map, depth_frame(image), depth_pose(pose)));
}

}  // namespace excov::sim
