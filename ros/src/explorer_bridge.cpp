// The C++20 side of the ROS node (explorer_bridge.hpp): excov's types in,
// plain structs out.
#include "explorer_bridge.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <utility>

#include "excov/planner/onboard_explorer.hpp"
#include "excov/runtime/depth_integrator.hpp"
#include "excov/runtime/tables.hpp"

namespace excov_ros {

namespace {

std::array<double, 9> mul(const std::array<double, 9>& a, const std::array<double, 9>& b) {
  std::array<double, 9> r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) r[3 * i + j] += a[3 * i + k] * b[3 * k + j];
  return r;
}

std::array<double, 9> rot_x(double a) { return {1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a)}; }
std::array<double, 9> rot_y(double a) { return {std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a)}; }
std::array<double, 9> rot_z(double a) { return {std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1}; }

Setpoint setpoint(const excov::TimedState& s) { return {s.x, s.y, s.z, s.yaw, s.t_s}; }

// The distortion of one normalised point: the radial factor and the
// tangential offsets (OpenCV's model; k4..k6 zero for plumb_bob).
struct Distortion {
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0, k4 = 0, k5 = 0, k6 = 0;
  [[nodiscard]] double radial(double r2) const {
    return (1 + ((k3 * r2 + k2) * r2 + k1) * r2) / (1 + ((k6 * r2 + k5) * r2 + k4) * r2);
  }
  [[nodiscard]] std::array<double, 2> apply(double x, double y) const {
    const double r2 = x * x + y * y, c = radial(r2);
    return {x * c + 2 * p1 * x * y + p2 * (r2 + 2 * x * x), y * c + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y};
  }
};

}  // namespace

Transform camera_to_body(const std::array<double, 3>& xyz, const std::array<double, 3>& rpy_deg) {
  constexpr double deg = 3.14159265358979323846 / 180;
  // The optical frame looking along body +x: its x is body -y, its y body -z, its z body x.
  const std::array<double, 9> R_bo{0, 0, 1, -1, 0, 0, 0, -1, 0};
  const auto R_mount = mul(mul(rot_z(rpy_deg[2] * deg), rot_y(rpy_deg[1] * deg)), rot_x(rpy_deg[0] * deg));
  return {xyz, mul(R_mount, R_bo)};
}

Transform body_pose(const std::array<double, 3>& p, const std::array<double, 4>& q) {
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  const double n = x * x + y * y + z * z + w * w;
  const double s = n > 0 ? 2 / n : 0;  // unnormalised quaternions too; a zero one (the node refuses it) is the identity
  return {p,
          {1 - s * (y * y + z * z), s * (x * y - z * w), s * (x * z + y * w), s * (x * y + z * w), 1 - s * (x * x + z * z),
           s * (y * z - x * w), s * (x * z - y * w), s * (y * z + x * w), 1 - s * (x * x + y * y)}};
}

Transform compose(const Transform& a, const Transform& b) {
  Transform r;
  r.R = mul(a.R, b.R);
  for (int i = 0; i < 3; ++i) r.t[i] = a.t[i] + a.R[3 * i] * b.t[0] + a.R[3 * i + 1] * b.t[1] + a.R[3 * i + 2] * b.t[2];
  return r;
}

double yaw_of(const std::array<double, 4>& q) {
  return std::atan2(2 * (q[3] * q[2] + q[0] * q[1]), 1 - 2 * (q[1] * q[1] + q[2] * q[2]));
}

bool distorted(const Settings& s) {
  for (const double d : s.D)
    if (d != 0) return true;
  return false;
}

bool camera_rays(const Settings& s, std::vector<Ray>* rays, std::string* error) {
  rays->clear();
  rays->reserve(static_cast<std::size_t>(std::max(0, s.width)) * static_cast<std::size_t>(std::max(0, s.height)));
  if (!distorted(s)) {
    for (int v = 0; v < s.height; ++v)
      for (int u = 0; u < s.width; ++u) rays->push_back({(u - s.cx) / s.fx, (v - s.cy) / s.fy});
    return true;
  }
  const std::size_t n = s.distortion_model == "plumb_bob" ? 5 : s.distortion_model == "rational_polynomial" ? 8 : 0;
  if (n == 0) {
    *error = "camera_info: distortion model '" + s.distortion_model +
             "' with non-zero coefficients (expected plumb_bob or rational_polynomial, or D all zero for rectified images)";
    return false;
  }
  if (s.D.size() != n) {
    *error = "camera_info: distortion model '" + s.distortion_model + "' has " + std::to_string(n) +
             " coefficients, D has " + std::to_string(s.D.size());
    return false;
  }
  for (const double d : s.D)
    if (!std::isfinite(d)) {
      *error = "camera_info: a distortion coefficient that is not finite";
      return false;
    }
  Distortion k{s.D[0], s.D[1], s.D[2], s.D[3], s.D[4]};
  if (n == 8) k.k4 = s.D[5], k.k5 = s.D[6], k.k6 = s.D[7];
  // The iteration stops where it no longer moves; a pixel it leaves off its
  // ray's image (distortion not one-to-one there) is refused, not guessed.
  constexpr int kMaxIterations = 1000;
  constexpr double kMaxPixelError = 1e-6;
  for (int v = 0; v < s.height; ++v)
    for (int u = 0; u < s.width; ++u) {
      const double xd = (u - s.cx) / s.fx, yd = (v - s.cy) / s.fy;
      double x = xd, y = yd;
      for (int i = 0; i < kMaxIterations; ++i) {
        const double r2 = x * x + y * y, c = 1 / k.radial(r2);
        const double nx = (xd - (2 * k.p1 * x * y + k.p2 * (r2 + 2 * x * x))) * c;
        const double ny = (yd - (k.p1 * (r2 + 2 * y * y) + 2 * k.p2 * x * y)) * c;
        const bool still = nx == x && ny == y;
        x = nx, y = ny;
        if (still || !std::isfinite(x) || !std::isfinite(y)) break;
      }
      const auto back = k.apply(x, y);
      if (!std::isfinite(x) || !std::isfinite(y) || std::abs(back[0] * s.fx + s.cx - u) > kMaxPixelError ||
          std::abs(back[1] * s.fy + s.cy - v) > kMaxPixelError) {
        *error = "camera_info: the " + s.distortion_model + " distortion does not invert at pixel (" + std::to_string(u) +
                 ", " + std::to_string(v) + ")";
        return false;
      }
      rays->push_back({x, y});
    }
  return true;
}

struct Explorer::Impl {
  explicit Impl(excov::Tables t) : tables(std::move(t)) {}
  excov::Tables tables;
  std::unique_ptr<excov::OnboardExplorer> ex;
  excov::KeyBox volume{};
};

Explorer::Explorer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Explorer::~Explorer() = default;

std::unique_ptr<Explorer> Explorer::open(const std::string& path, std::string* error) {
  auto t = excov::Tables::open(path);
  if (!t) {
    *error = t.error().message;
    return nullptr;
  }
  return std::unique_ptr<Explorer>(new Explorer(std::make_unique<Impl>(std::move(t.value()))));
}

int Explorer::image_width() const { return impl_->tables.metadata().image_width; }
int Explorer::image_height() const { return impl_->tables.metadata().image_height; }
double Explorer::voxel_size_m() const { return impl_->tables.metadata().voxel_size_um * 1e-6; }
bool Explorer::started() const { return impl_->ex != nullptr; }
std::size_t Explorer::frames() const { return impl_->ex ? impl_->ex->frames() : 0; }

bool Explorer::start(const Settings& s, std::string* error) {
  const double v = voxel_size_m();
  // The voxels whose centres lie in the box.
  excov::KeyBox box{};
  std::int32_t* lo[3] = {&box.min.x, &box.min.y, &box.min.z};
  std::int32_t* hi[3] = {&box.max.x, &box.max.y, &box.max.z};
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(s.volume_m[a]) || !std::isfinite(s.volume_m[a + 3]) || std::abs(s.volume_m[a]) > 1e5 ||
        std::abs(s.volume_m[a + 3]) > 1e5) {
      *error = "the volume's bounds must be finite metres within 100 km";
      return false;
    }
    *lo[a] = static_cast<std::int32_t>(std::ceil(s.volume_m[a] / v - 0.5));
    *hi[a] = static_cast<std::int32_t>(std::floor(s.volume_m[a + 3] / v - 0.5));
    if (*hi[a] < *lo[a]) {
      *error = "the volume holds no voxel centre on axis " + std::string(1, "xyz"[a]) + " (expected min < max, " +
               std::to_string(s.volume_m[a]) + " to " + std::to_string(s.volume_m[a + 3]) + " m)";
      return false;
    }
  }
  excov::OnboardOptions o;
  o.planner = s.planner;
  o.settings.volume = box;
  o.settings.seed = s.seed;
  o.settings.trace = true;  // the last replan's candidates and samples, for replan_view (recorded, not acted on)
  o.camera = {s.width, s.height, s.fx, s.fy, s.cx, s.cy};
  if (distorted(s)) {
    std::vector<Ray> rays;
    if (!camera_rays(s, &rays, error)) return false;
    o.rays.reserve(rays.size());
    for (const Ray& r : rays) o.rays.push_back({r.x, r.y});
  }
  o.beam.l_occ = excov::log_odds_256(s.p_occupied);
  o.beam.l_free = excov::log_odds_256(s.p_free);
  o.beam.max_range = s.max_range > 0 ? s.max_range : impl_->tables.metadata().depth_far_um * 1e-6;
  o.limits = {excov::log_odds_256(s.clamp_min), excov::log_odds_256(s.clamp_max)};
  auto made = excov::OnboardExplorer::create(impl_->tables, o);
  if (!made) {
    *error = made.error().message;
    return false;
  }
  impl_->ex = std::move(made.value());
  impl_->volume = box;
  return true;
}

bool Explorer::add_frame(const Image& im, const Transform& cam, double* ms, std::string* error) {
  if (!impl_->ex) {
    *error = "not started";
    return false;
  }
  const excov::DepthFrame f{im.width, im.height,
                            im.encoding == Encoding::kFloat32Metres ? excov::DepthEncoding::kFloat32Metres
                                                                    : excov::DepthEncoding::kUint16Millimetres,
                            im.data, im.step_bytes};
  excov::DepthPose p;
  p.centre = cam.t;
  p.R_wc = cam.R;
  const auto t0 = std::chrono::steady_clock::now();
  auto r = impl_->ex->add_frame(f, p);
  *ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!r) {
    *error = r.error().message;
    return false;
  }
  return true;
}

bool Explorer::plan(double x, double y, double z, double yaw, Plan* out, std::string* error) {
  if (!impl_->ex) {
    *error = "not started";
    return false;
  }
  auto r = impl_->ex->plan({x, y, z, yaw});
  if (!r) {
    *error = r.error().message;
    return false;
  }
  const auto& p = r.value();
  out->status = p.status == excov::OnboardStatus::kFlying    ? Status::kFlying
                : p.status == excov::OnboardStatus::kWaiting ? Status::kWaiting
                                                             : Status::kDone;
  out->at = setpoint(p.at);
  out->path.clear();
  for (const auto& s : p.path) out->path.push_back(setpoint(s));
  out->has_setpoint = p.setpoint.has_value();
  if (p.setpoint) out->setpoint = setpoint(*p.setpoint);
  out->replanned = p.replanned;
  out->reanchored = p.reanchored;
  out->plan_ms = p.plan_ms;
  out->stop = p.status == excov::OnboardStatus::kDone ? impl_->ex->planner().stop().text : std::string();
  return true;
}

std::vector<Voxel> Explorer::occupied() const { return map_view().occupied; }

MapView Explorer::map_view() const {
  MapView out;
  if (!impl_->ex) return out;
  const excov::KeyBox& b = impl_->volume;
  const std::int64_t nx = b.max.x - b.min.x + 1, ny = b.max.y - b.min.y + 1, nz = b.max.z - b.min.z + 1;
  std::vector<std::uint8_t> cells(static_cast<std::size_t>(nx * ny * nz));
  impl_->ex->map().gather(b, cells.data());
  const auto occupied = [&](std::int64_t x, std::int64_t y, std::int64_t z) {
    return x >= 0 && y >= 0 && z >= 0 && x < nx && y < ny && z < nz &&
           static_cast<excov::Label>(cells[static_cast<std::size_t>((z * ny + y) * nx + x)] & 3u) == excov::Label::kOccupied;
  };
  const double v = voxel_size_m();
  std::size_t i = 0;
  for (std::int64_t z = 0; z < nz; ++z)
    for (std::int64_t y = 0; y < ny; ++y)
      for (std::int64_t x = 0; x < nx; ++x, ++i) {
        if (!occupied(x, y, z)) continue;
        const Voxel c{(b.min.x + static_cast<double>(x) + 0.5) * v, (b.min.y + static_cast<double>(y) + 0.5) * v,
                      (b.min.z + static_cast<double>(z) + 0.5) * v};
        out.occupied.push_back(c);
        const unsigned seen = cells[i] >> 2;  // bits 2-7: the observed faces, FaceDir order
        for (unsigned d = 0; d < 6; ++d) {
          const excov::VoxelKey s = excov::kFaceSteps[d];
          if (occupied(x + s.x, y + s.y, z + s.z)) continue;
          const Voxel f{c.x + 0.5 * v * s.x, c.y + 0.5 * v * s.y, c.z + 0.5 * v * s.z};
          (seen >> d & 1u ? out.faces_observed : out.faces_unobserved).push_back(f);
        }
      }
  return out;
}

ReplanView Explorer::replan_view() const {
  ReplanView out;
  if (!impl_->ex) return out;
  const excov::ReplanTrace* t = impl_->ex->planner().trace();
  if (!t) return out;
  const auto centre = [&](excov::LatticeState s) {
    const auto p = impl_->ex->setpoint_of(s);
    return Voxel{p.x, p.y, p.z};
  };
  for (const auto& c : t->candidates) out.candidates.push_back(centre(c.state));
  for (const auto& s : t->coverage.samples) out.samples.push_back(centre(s));
  return out;
}

}  // namespace excov_ros
