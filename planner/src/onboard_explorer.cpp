#include "excov/planner/onboard_explorer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <span>
#include <utility>

#include "excov/planner/flown_space.hpp"

namespace excov {

namespace {

Error bad(std::string what) { return {ErrorCode::kBadArgument, "onboard explorer: " + std::move(what)}; }

// The signed difference a - b of two angles, radians, in [-pi, pi).
double angle_diff(double a, double b) {
  double d = std::fmod(a - b + std::numbers::pi, 2 * std::numbers::pi);
  if (d < 0) d += 2 * std::numbers::pi;
  return d - std::numbers::pi;
}

}  // namespace

Result<std::unique_ptr<OnboardExplorer>> OnboardExplorer::create(const Tables& tables, const OnboardOptions& o) {
  const PlannerInfo* info = find_planner(o.planner);
  if (!info) {
    std::string names;
    for (const auto& n : planner_names()) names += (names.empty() ? "" : ", ") + n;
    return bad("planner: expected one of " + names + ", got '" + o.planner + "'");
  }
  const auto& md = tables.metadata();
  if (o.camera.width != md.image_width || o.camera.height != md.image_height)
    return Error{ErrorCode::kMismatch, "onboard explorer: camera: the table's images are " + std::to_string(md.image_width) +
                                           " x " + std::to_string(md.image_height) + " pixels, the depth camera's " +
                                           std::to_string(o.camera.width) + " x " + std::to_string(o.camera.height)};
  if (!(o.arrive_m > 0) || !(o.arrive_m < 1e3) || !(o.arrive_deg > 0) || !(o.arrive_deg <= 180))
    return bad("expected arrive_m > 0 and arrive_deg in (0, 180], got " + std::to_string(o.arrive_m) + " m and " +
               std::to_string(o.arrive_deg) + " degrees");
  auto integrator = o.rays.empty() ? DepthIntegrator::pinhole(o.camera, o.beam, o.validity)
                                   : DepthIntegrator::from_rays(o.camera.width, o.camera.height, o.rays, o.beam, o.validity);
  if (!integrator) return integrator.error();
  return std::unique_ptr<OnboardExplorer>(new OnboardExplorer(tables, o, std::move(integrator).value()));
}

OnboardExplorer::OnboardExplorer(const Tables& tables, const OnboardOptions& o, DepthIntegrator integrator)
    : options_(o), lattice_(tables), integrator_(std::move(integrator)), map_(tables.voxel_size_um(), o.limits),
      planner_(find_planner(o.planner)->make(lattice_, o.settings)) {
  options_.rays = {};  // the integrator holds them
}

Result<std::size_t> OnboardExplorer::add_frame(const DepthFrame& frame, const DepthPose& camera_pose) {
  auto r = integrator_.integrate(map_, frame, camera_pose, options_.integrate_threads);
  if (r) ++frames_;
  return r;
}

LatticeState OnboardExplorer::state_of(const BodyPose& p) const {
  const double s = lattice_.voxel_size_um() / 1e6;
  const auto spacing = static_cast<std::int64_t>(std::max<std::uint32_t>(1, lattice_.tables().metadata().lattice_spacing_voxels));
  const double c[3] = {p.x / s - 0.5, p.y / s - 0.5, p.z / s - 0.5};  // voxel-centre coordinates
  const VoxelKey a = anchor_ ? *anchor_ : voxel_of(p);
  const std::int32_t av[3] = {a.x, a.y, a.z};
  std::int32_t k[3];
  for (int i = 0; i < 3; ++i)
    k[i] = av[i] + static_cast<std::int32_t>(std::llround((c[i] - av[i]) / static_cast<double>(spacing)) * spacing);
  std::size_t best = 0;
  double best_d = 1e300;
  for (std::size_t y = 0; y < lattice_.yaw_count(); ++y) {
    const double d = std::fabs(angle_diff(p.yaw, yaw_of(YawBin(static_cast<std::uint16_t>(y)))));
    if (d < best_d) best_d = d, best = y;
  }
  return {{k[0], k[1], k[2]}, YawBin(static_cast<std::uint16_t>(best))};
}

TimedState OnboardExplorer::setpoint_of(LatticeState st) const {
  const double s = lattice_.voxel_size_um() / 1e6;
  TimedState t;
  t.state = st;
  t.x = (st.position.x + 0.5) * s, t.y = (st.position.y + 0.5) * s, t.z = (st.position.z + 0.5) * s;
  t.yaw = yaw_of(st.yaw);
  return t;
}

bool OnboardExplorer::on_the_way(const BodyPose& p, LatticeState from, LatticeState to) const {
  // Within arrive_m of the move's segment, and the yaw between the two
  // ends' (a turn in place) or within arrive_deg of them.
  const TimedState a = setpoint_of(from), b = setpoint_of(to);
  const double ab[3] = {b.x - a.x, b.y - a.y, b.z - a.z}, ap[3] = {p.x - a.x, p.y - a.y, p.z - a.z};
  const double len2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
  const double u = len2 > 0 ? std::clamp((ab[0] * ap[0] + ab[1] * ap[1] + ab[2] * ap[2]) / len2, 0.0, 1.0) : 0;
  const double d = std::hypot(ap[0] - u * ab[0], ap[1] - u * ab[1], ap[2] - u * ab[2]);
  const double turn = angle_diff(b.yaw, a.yaw), off = angle_diff(p.yaw, a.yaw);
  const double tol = options_.arrive_deg * std::numbers::pi / 180;
  const bool yaw_ok = turn >= 0 ? off >= -tol && off <= turn + tol : off <= tol && off >= turn - tol;
  return d <= options_.arrive_m && yaw_ok;
}

VoxelKey OnboardExplorer::voxel_of(const BodyPose& p) const {
  const double s = lattice_.voxel_size_um() / 1e6;
  return {static_cast<std::int32_t>(std::floor(p.x / s)), static_cast<std::int32_t>(std::floor(p.y / s)),
          static_cast<std::int32_t>(std::floor(p.z / s))};
}

double OnboardExplorer::yaw_of(YawBin y) const {
  return lattice_.tables().view().yaws()[y.value()].angle_udeg * 1e-6 * std::numbers::pi / 180;
}

bool OnboardExplorer::near(const BodyPose& p, LatticeState st) const {
  const TimedState t = setpoint_of(st);
  const double d = std::hypot(p.x - t.x, p.y - t.y, p.z - t.z);
  return d <= options_.arrive_m && std::fabs(angle_diff(p.yaw, t.yaw)) <= options_.arrive_deg * std::numbers::pi / 180;
}

std::vector<TimedState> OnboardExplorer::timed(LatticeState from, const std::vector<PrimitiveId>& moves) const {
  std::vector<TimedState> out{setpoint_of(from)};
  double t = 0;
  LatticeState s = from;
  for (const PrimitiveId p : moves) {
    t += lattice_.primitive(p).cost_ms / 1000.0;
    s = lattice_.apply(s, p);
    TimedState ts = setpoint_of(s);
    ts.t_s = t;
    out.push_back(ts);
  }
  return out;
}

Result<OnboardPlan> OnboardExplorer::plan(const BodyPose& pose) {
  for (const double v : {pose.x, pose.y, pose.z, pose.yaw})
    if (!std::isfinite(v)) return bad("pose: expected finite x, y, z and yaw");
  const double s = lattice_.voxel_size_um() / 1e6, lim = 1e6;  // VoxelMap's keys span about +-2^20 voxels
  for (const double v : {pose.x, pose.y, pose.z})
    if (std::fabs(v / s) > lim) return bad("pose: outside the map's keys");
  if (!anchor_) anchor_ = voxel_of(pose);
  OnboardPlan out;
  LatticeState current = state_of(pose);
  // What the body swept to get here (flown_space.hpp): the move just
  // flown, or where a new or re-anchored MAV stands.
  std::span<const format::VoxelOffset> swept = lattice_.body();
  VoxelKey swept_from = current.position;
  if (from_) {
    if (!remaining_.empty()) {
      const LatticeState target = lattice_.apply(*from_, remaining_.front());
      if (near(pose, target)) {
        current = target;
        swept = lattice_.swath(remaining_.front());
        swept_from = from_->position;
        remaining_.erase(remaining_.begin());
      } else if (near(pose, *from_) || on_the_way(pose, *from_, target)) {
        OnboardPlan waiting = last_;
        waiting.status = OnboardStatus::kWaiting;
        waiting.replanned = waiting.reanchored = false;
        waiting.plan_ms = 0;
        return waiting;
      } else {
        out.reanchored = true;
      }
    } else if (!near(pose, *from_)) {
      out.reanchored = true;
    } else {
      current = *from_;
      swept = {};
    }
  }
  carve_flown(map_, swept, swept_from);
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t replans = planner_->replans();
  planner_->observe(map_, current);
  const std::optional<PrimitiveId> step = planner_->next(std::as_const(map_), current);
  out.plan_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  out.replanned = planner_->replans() != replans;
  from_ = current;
  if (!step) {
    remaining_.clear();
  } else if (out.replanned && !planner_->path().empty() && planner_->path().front() == *step) {
    remaining_ = planner_->path();  // from the replan's state, which is `current`
  } else if (remaining_.empty() || remaining_.front() != *step) {
    remaining_ = {*step};  // a planner that does not keep a path (or a path it left)
  }
  out.status = step ? OnboardStatus::kFlying : OnboardStatus::kDone;
  out.path = timed(current, remaining_);
  out.at = out.path.front();
  if (out.path.size() > 1) out.setpoint = out.path[1];
  last_ = out;
  return out;
}

}  // namespace excov
