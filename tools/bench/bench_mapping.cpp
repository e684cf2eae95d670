// Depth rendering and map integration at full 640x480 resolution on the
// default office world, with OctoMap's insertPointCloud on the same images
// at the same resolution as the baseline, in the same run.
//   ./build/tools/bench_mapping
#include <Eigen/Geometry>
#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include <memory>

#include "beam_integrator.hpp"
#include "clearance.hpp"
#include "config.hpp"
#include "coverage_metric.hpp"
#include "depth_camera.hpp"
#include "office_world.hpp"

namespace {
using namespace excov;

struct Scene {
  gen::Config config = gen::load_config(std::string(EXCOV_SOURCE_DIR) + "/data/configs/reference.yaml");
  sim::WorldGrid world = sim::make_office({});
  sim::Clearance clearance{world};
  sim::DepthCamera camera{config};
  std::vector<sim::CameraPose> poses;
  std::vector<sim::DepthImage> images;
  static Scene& get() {
    static std::unique_ptr<Scene> s = [] {
      auto p = std::make_unique<Scene>();
      for (std::size_t yaw = 0; yaw < 16; ++yaw) {
        p->poses.push_back(sim::lattice_camera_pose(p->config, p->world.start, yaw));
        p->images.push_back(p->camera.render(p->clearance, p->poses.back(), 2));
      }
      return p;
    }();
    return *s;
  }
};

void BM_RenderDepth(benchmark::State& st) {
  auto& s = Scene::get();
  std::size_t i = 0;
  for (auto _ : st) {
    auto img = s.camera.render(s.clearance, s.poses[i++ % 16], static_cast<unsigned>(st.range(0)));
    benchmark::DoNotOptimize(img.depth.data());
  }
}
BENCHMARK(BM_RenderDepth)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// One image's rays on one core, cell by cell (the reference) and jumping over
// the clearance's free cubes (what render() does): the same depths.
template <bool kFast>
void BM_TraceImage(benchmark::State& st) {
  auto& s = Scene::get();
  const auto& rays = s.camera.model().pixel_rays();
  std::size_t i = 0;
  double sum = 0;
  for (auto _ : st) {
    const auto& pose = s.poses[i++ % 16];
    const Eigen::Vector3d o = sim::camera_centre_voxels(pose, s.world.voxel_size());
    for (const auto& r : rays) {
      const Eigen::Vector3d d = pose.R_wc * Eigen::Vector3d(r.x(), r.y(), 1.0);
      sum += kFast ? sim::trace_depth_voxels(s.clearance, o, d, s.camera.range().far)
                   : sim::trace_depth_voxels_stepwise(s.world, o, d, s.camera.range().far);
    }
  }
  benchmark::DoNotOptimize(sum);
}
BENCHMARK(BM_TraceImage<false>)->Name("BM_TraceImageStepwise")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_TraceImage<true>)->Name("BM_TraceImageClearance")->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_IntegrateBeamModel(benchmark::State& st) {
  auto& s = Scene::get();
  VoxelMap map(s.world.voxel_size_um());
  sim::BeamIntegrator integ(s.camera.model(), {});
  std::size_t i = 0, updated = 0;
  for (auto _ : st) {
    updated += integ.integrate(map, s.images[i % 16], s.poses[i % 16], static_cast<unsigned>(st.range(0)));
    ++i;
  }
  st.counters["voxels_updated"] = double(updated) / double(st.iterations());
  st.counters["Hz"] = benchmark::Counter(double(st.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_IntegrateBeamModel)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same images from a camera pitched 0.01 rad down: not level, so every
// beam steps its own x and y crossings (the integrator's path for any pose).
void BM_IntegrateBeamModelTilted(benchmark::State& st) {
  auto& s = Scene::get();
  VoxelMap map(s.world.voxel_size_um());
  sim::BeamIntegrator integ(s.camera.model(), {});
  std::vector<sim::CameraPose> tilted = s.poses;
  for (auto& p : tilted) p.R_wc = p.R_wc * Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitX()).toRotationMatrix();
  std::size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(integ.integrate(map, s.images[i % 16], tilted[i % 16]));
    ++i;
  }
}
BENCHMARK(BM_IntegrateBeamModelTilted)->Unit(benchmark::kMillisecond)->UseRealTime();

// The per-beam reference the fast path must agree with (tests/sim/test_sensor).
void BM_IntegrateBeamModelReference(benchmark::State& st) {
  auto& s = Scene::get();
  VoxelMap map(s.world.voxel_size_um());
  sim::BeamIntegrator integ(s.camera.model(), {});
  std::size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(integ.integrate_reference(map, s.images[i % 16], s.poses[i % 16]));
    ++i;
  }
  st.counters["Hz"] = benchmark::Counter(double(st.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_IntegrateBeamModelReference)->Unit(benchmark::kMillisecond);

void BM_OctoMapInsertPointCloud(benchmark::State& st) {
  auto& s = Scene::get();
  // The same beams as points in the world frame; beams without a return get
  // a point at the 4 m range so that OctoMap clears the same free space.
  std::vector<octomap::Pointcloud> clouds(16);
  const auto& rays = s.camera.model().pixel_rays();
  for (std::size_t k = 0; k < 16; ++k)
    for (std::size_t i = 0; i < rays.size(); ++i) {
      const float zi = s.images[k].depth[i];
      if (zi == sim::kTooClose) continue;
      const double z = std::isinf(zi) ? 4.0 : zi;
      const Eigen::Vector3d p = s.poses[k].centre + s.poses[k].R_wc * Eigen::Vector3d(rays[i].x(), rays[i].y(), 1.0) * z;
      clouds[k].push_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
    }
  octomap::OcTree tree(s.world.voxel_size());
  std::size_t i = 0;
  for (auto _ : st) {
    const auto& c = s.poses[i % 16].centre;
    tree.insertPointCloud(clouds[i % 16], octomap::point3d(static_cast<float>(c.x()), static_cast<float>(c.y()),
                                                           static_cast<float>(c.z())), 4.0);
    ++i;
  }
  st.counters["Hz"] = benchmark::Counter(double(st.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_OctoMapInsertPointCloud)->Unit(benchmark::kMillisecond);

// The independent metric's renderer: one pose of the office.
void BM_CoverageMetricObserve(benchmark::State& st) {
  auto& s = Scene::get();
  sim::CoverageMetric m(s.world, s.config);
  std::size_t i = 0;
  for (auto _ : st) benchmark::DoNotOptimize(m.faces_seen(s.poses[i++ % 16]).size());
  st.counters["exposed_faces"] = double(m.exposed_count());
}
BENCHMARK(BM_CoverageMetricObserve)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
