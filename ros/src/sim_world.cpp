// The C++20 side of excov_ros_sim_bridge (sim_world.hpp).
#include "sim_world.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "clearance.hpp"
#include "config.hpp"
#include "coverage_metric.hpp"
#include "depth_camera.hpp"
#include "two_rooms_world.hpp"
#include "yaw_set.hpp"

namespace excov_ros {

struct SimWorld::Impl {
  Impl(excov::gen::Config config, int step)
      : c(std::move(config)),
        world(excov::sim::make_two_rooms(static_cast<std::uint32_t>(std::lround(c.voxel_size * 1e6)))),
        clearance(world),
        camera(c, {}, step),
        metric(world, c),
        yaws(excov::gen::make_yaw_set(c.yaws)),
        position(world.start) {}
  excov::gen::Config c;
  excov::sim::WorldGrid world;
  excov::sim::Clearance clearance;
  excov::sim::DepthCamera camera;
  excov::sim::CoverageMetric metric;
  excov::gen::YawSet yaws;
  excov::VoxelKey position;
  std::size_t yaw = 0;
  std::uint32_t frame = 0;
};

SimWorld::SimWorld(const std::string& config_path, int pixel_step) {
  try {
    impl_ = std::make_unique<Impl>(excov::gen::load_config(config_path), pixel_step);
  } catch (const std::exception& e) {
    throw std::runtime_error(e.what());
  }
}
SimWorld::~SimWorld() = default;

int SimWorld::width() const { return impl_->c.camera.width; }
int SimWorld::height() const { return impl_->c.camera.height; }
std::array<double, 4> SimWorld::intrinsics() const {
  const auto& k = impl_->c.camera;
  return {k.fx, k.fy, k.cx, k.cy};
}

std::array<double, 6> SimWorld::volume_m() const {
  const double s = impl_->c.voxel_size;
  const auto lo = impl_->world.min(), hi = impl_->world.max();
  return {lo.x * s, lo.y * s, lo.z * s, (hi.x + 1) * s, (hi.y + 1) * s, (hi.z + 1) * s};
}

std::array<double, 3> SimWorld::mount_xyz() const { return impl_->c.camera_to_body.translation; }
std::array<double, 3> SimWorld::mount_rpy_deg() const { return impl_->c.camera_to_body.rotation_rpy_deg; }

SimPose SimWorld::pose() const {
  const double s = impl_->c.voxel_size;
  const auto& p = impl_->position;
  const auto cam = excov::sim::lattice_camera_pose(impl_->c, p, impl_->yaw);
  return {{(p.x + 0.5) * s, (p.y + 0.5) * s, (p.z + 0.5) * s},
          impl_->yaws.yaws[impl_->yaw].angle_rad,
          {cam.centre.x(), cam.centre.y(), cam.centre.z()}};
}

std::vector<float> SimWorld::render() {
  const auto cam = excov::sim::lattice_camera_pose(impl_->c, impl_->position, impl_->yaw);
  impl_->metric.observe(cam);
  return impl_->camera.render(impl_->clearance, cam, 2, impl_->frame++).depth;
}

bool SimWorld::move_to(double x, double y, double z, double yaw) {
  const double s = impl_->c.voxel_size;
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z) || !std::isfinite(yaw)) return false;
  const excov::VoxelKey k{static_cast<std::int32_t>(std::floor(x / s)), static_cast<std::int32_t>(std::floor(y / s)),
                          static_cast<std::int32_t>(std::floor(z / s))};
  if (!impl_->world.inside(k) || impl_->world.occupied(k)) return false;
  std::size_t best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < impl_->yaws.yaws.size(); ++i) {
    const double d = excov::gen::angle_between(impl_->yaws.yaws[i].angle_rad, yaw);
    if (d < best_d) best_d = d, best = i;
  }
  impl_->position = k;
  impl_->yaw = best;
  return true;
}

std::size_t SimWorld::faces_observed() const { return impl_->metric.observed_count(); }
std::size_t SimWorld::faces_exposed() const { return impl_->metric.exposed_count(); }

}  // namespace excov_ros
