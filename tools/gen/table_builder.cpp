#include "table_builder.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <thread>

#include "camera_model.hpp"
#include "depth_range.hpp"
#include "excov/format/writer.hpp"
#include "face_footprint.hpp"
#include "motion_primitives.hpp"
#include "occlusion.hpp"
#include "provenance.hpp"
#include "swath.hpp"
#include "tool_errors.hpp"
#include "view_frustum.hpp"
#include "yaw_set.hpp"

namespace excov::gen {

namespace {
namespace fmt = excov::format;

// Runs fn(begin, end) over [0, n) in chunks on `threads` threads; `done(k)`
// after each chunk with the number of items finished so far.
template <class Fn, class Done>
void parallel_chunks(std::size_t n, std::size_t chunk, unsigned threads, Fn&& fn, Done&& done) {
  std::atomic<std::size_t> next{0}, finished{0};
  std::mutex m;
  auto work = [&] {
    for (;;) {
      const std::size_t b = next.fetch_add(chunk);
      if (b >= n) return;
      const std::size_t e = std::min(n, b + chunk);
      fn(b, e);
      const std::size_t f = finished.fetch_add(e - b) + (e - b);
      std::lock_guard<std::mutex> lock(m);
      done(f);
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
}

std::uint32_t um(double metres) { return static_cast<std::uint32_t>(std::llround(metres * 1e6)); }
std::int32_t udeg(double rad) {
  auto v = static_cast<std::int32_t>(std::llround(rad * 180.0 / M_PI * 1e6));
  return v >= 360'000'000 ? v - 360'000'000 : v;
}

// Percent reporter for one step: a line per 25% to `progress`, and the
// whole build's fraction done to `fraction`, the step being [from, to) of it.
class Progress {
 public:
  Progress(const BuildOptions& o, std::string what, std::size_t total, double from, double to)
      : o_(o), what_(std::move(what)), total_(total), from_(from), to_(to) {}
  void operator()(std::size_t done) {
    if (total_ == 0) return;
    if (o_.fraction) o_.fraction(from_ + (to_ - from_) * static_cast<double>(done) / static_cast<double>(total_));
    const int q = static_cast<int>(done * 4 / total_);
    if (o_.progress && q > last_) {
      last_ = q;
      o_.progress(what_ + " " + std::to_string(q * 25) + "%");
    }
  }

 private:
  const BuildOptions& o_;
  std::string what_;
  std::size_t total_;
  double from_, to_;
  int last_ = 0;
};
}  // namespace

BuildEstimate estimate_build(const Config& c, unsigned threads) {
  BuildEstimate e;
  const double s = c.voxel_size, near = c.camera.depth_near, far = c.camera.depth_far;
  const double w = c.camera.width, h = c.camera.height;
  // V_psi: the pinhole pyramid from the near to the far plane, and about a
  // tenth more for the occluder shell.
  const double volume = w * h / (c.camera.fx * c.camera.fy) * (far * far * far - near * near * near) / 3;
  e.frustum_voxels = 1.1 * volume / (s * s * s);
  // Each voxel hides about one voxel a layer behind it; the faces put about
  // 1.5 pixels a layer on every image pixel, in spans as long as a voxel's
  // image at three quarters of the range.
  const double layers = std::max(1.0, (far - near) / s);
  e.occlusion_pairs = 1.1 * e.frustum_voxels * layers;
  const double pixels = 1.5 * w * h * layers;
  e.spans = pixels / std::max(1.0, c.camera.fx * s / (0.75 * far));
  e.stored_frustums = static_cast<double>(make_yaw_set(c.yaws).canonical.size());
  const double faces = 2.3 * e.frustum_voxels;
  e.file_bytes = e.stored_frustums * (sizeof(fmt::VoxelRecord) * e.frustum_voxels + 4 * e.occlusion_pairs +
                                      sizeof(fmt::FaceRecord) * faces + sizeof(fmt::SpanRecord) * e.spans);
  // The build holds the sections, their image and the writer's copy, the
  // camera's rays (40 bytes a pixel) and each worker's (64 bytes a pixel).
  e.ram_bytes = 3 * e.file_bytes + w * h * (40 + 64.0 * std::max(1u, threads));
  return e;
}

BuildResult build_table(const Config& c, const BuildOptions& opt) {
  const unsigned threads = opt.threads ? opt.threads : std::max(1u, std::thread::hardware_concurrency());
  {
    // Before the camera model, which alone holds 40 bytes a pixel.
    const BuildEstimate e = estimate_build(c, threads);
    if (!(e.ram_bytes <= opt.max_bytes) || !(e.frustum_voxels < 2e9) || !(e.occlusion_pairs < 4e9) || !(e.spans < 4e9)) {
      char b[600];
      std::snprintf(b, sizeof b,
                    "the table would hold about %s voxels, %s occlusion pairs and %s spans a stored frustum (%g frustums, "
                    "a file of about %s) and take about %s of RAM to build on %u threads, over the limit of %s "
                    "(and the format's 32-bit counts): a coarser voxel_size, a smaller image or depth range, or "
                    "--max-memory GIB",
                    tools::human_count(e.frustum_voxels).c_str(),
                    tools::human_count(e.occlusion_pairs).c_str(), tools::human_count(e.spans).c_str(), e.stored_frustums,
                    tools::human_bytes(e.file_bytes).c_str(), tools::human_bytes(e.ram_bytes).c_str(), threads,
                    tools::human_bytes(opt.max_bytes).c_str());
      throw tools::LimitError(b);
    }
  }
  const CameraModel cam(c.camera);
  const YawSet ys = make_yaw_set(c.yaws);
  const double s = c.voxel_size;
  fmt::TableWriter writer(config_signature(c));
  BuildResult result;

  fmt::TableMetadata meta{};
  meta.voxel_size_um = um(s);
  meta.lattice_spacing_voxels = static_cast<std::uint32_t>(c.lattice_voxels());
  meta.image_width = static_cast<std::uint16_t>(c.camera.width);
  meta.image_height = static_cast<std::uint16_t>(c.camera.height);
  meta.yaw_count = static_cast<std::uint16_t>(ys.yaws.size());
  meta.frustum_count = static_cast<std::uint16_t>(ys.canonical.size());
  meta.depth_near_um = um(c.camera.depth_near);
  meta.depth_far_um = um(c.camera.depth_far);
  meta.coverage_far_um = um(c.camera.coverage_far);
  meta.theta_max_udeg = static_cast<std::uint32_t>(std::llround(c.theta_max_deg * 1e6));
  meta.min_face_pixels = static_cast<std::uint32_t>(c.min_face_pixels);
  std::array<int, 3> box_lo{INT16_MAX, INT16_MAX, INT16_MAX}, box_hi{INT16_MIN, INT16_MIN, INT16_MIN};

  std::vector<fmt::FrustumRecord> frecs;
  struct FrustumSections {
    std::vector<fmt::VoxelRecord> voxels;
    std::vector<fmt::OccludedIndex> occlusion;
    std::vector<fmt::FaceRecord> faces;
    std::vector<fmt::SpanRecord> spans;
  };
  std::vector<FrustumSections> per_frustum;
  const std::size_t nf = ys.canonical.size();
  for (std::size_t fi = 0; fi < nf; ++fi) {
    const Yaw& yaw = ys.yaws[static_cast<std::size_t>(ys.canonical[fi])];
    const std::string tag = "frustum " + std::to_string(fi + 1) + "/" + std::to_string(nf) + " (yaw " +
                            std::to_string(yaw.angle_rad * 180 / M_PI).substr(0, 6) + " deg):";
    const CameraPose pose = camera_pose(c, yaw);
    const ViewFrustum frustum(c, cam, pose);
    const std::vector<FrustumVoxel> all = frustum_voxels(frustum);
    if (all.size() >= (1u << 31)) throw std::runtime_error("frustum has too many voxels for the format (voxel_size too small?)");
    const DepthRange range = depth_range_voxels(c);
    std::size_t all_cov = 0;
    while (all_cov < all.size() && range.in_coverage(all[all_cov].distance2)) ++all_cov;

    std::vector<std::vector<std::uint32_t>> occ(all.size());
    {
      Progress p(opt, tag + " occlusion", all.size(), 0.95 * static_cast<double>(fi) / static_cast<double>(nf),
                 0.95 * (static_cast<double>(fi) + 0.5) / static_cast<double>(nf));
      parallel_chunks(all.size(), 512, threads, [&](std::size_t b, std::size_t e) {
        auto part = occluder_sets(all, pose.centre, b, e);
        for (std::size_t i = b; i < e; ++i) occ[i] = std::move(part[i - b]);
      }, p);
    }
    std::vector<std::vector<FaceFootprint>> all_faces(all_cov);
    {
      Progress p(opt, tag + " faces", all_cov, 0.95 * (static_cast<double>(fi) + 0.5) / static_cast<double>(nf),
                 0.95 * static_cast<double>(fi + 1) / static_cast<double>(nf));
      parallel_chunks(all_cov, 256, threads, [&](std::size_t b, std::size_t e) {
        auto part = face_footprints(all, b, e, pose, cam, c);
        for (std::size_t i = b; i < e; ++i) all_faces[i] = std::move(part[i - b]);
      }, p);
    }
    // An occluder candidate is kept when it matters: it hides a V_psi voxel
    // or shows a face pixel. The others only touch the view volume's
    // boundary (or miss it: the candidate test is conservative).
    std::vector<char> hides_something(all.size(), 0);
    for (std::size_t u = 0; u < all.size(); ++u)
      for (std::uint32_t v : occ[u]) hides_something[v] = 1;
    std::vector<std::uint32_t> new_index(all.size(), UINT32_MAX);
    std::vector<FrustumVoxel> vox;
    std::vector<std::vector<FaceFootprint>> faces;
    std::size_t ncov = 0;
    for (std::size_t i = 0; i < all.size(); ++i) {
      const bool has_faces = i < all_cov && !all_faces[i].empty();
      if (all[i].occluder && !hides_something[i] && !has_faces) continue;
      new_index[i] = static_cast<std::uint32_t>(vox.size());
      vox.push_back(all[i]);
      if (i < all_cov) {
        faces.push_back(std::move(all_faces[i]));
        ++ncov;
      }
    }
    const std::size_t n = vox.size();
    // The file stores the paper's forward lists O(v) = {u : v occludes u}.
    std::vector<std::vector<std::uint32_t>> hides(n);
    for (std::size_t u = 0; u < all.size(); ++u)
      for (std::uint32_t v : occ[u]) hides[new_index[v]].push_back(new_index[u]);

    FrustumStats st;
    st.dropped_candidates = static_cast<std::uint32_t>(all.size() - n);
    std::vector<fmt::VoxelRecord> vrec(n);
    std::vector<fmt::OccludedIndex> orec;
    std::vector<fmt::FaceRecord> facerec;
    std::vector<fmt::SpanRecord> srec;
    for (std::size_t u = 0; u < n; ++u) {
      auto& v = vrec[u];
      v.dx = static_cast<std::int16_t>(vox[u].offset[0]);
      v.dy = static_cast<std::int16_t>(vox[u].offset[1]);
      v.dz = static_cast<std::int16_t>(vox[u].offset[2]);
      v.flags = vox[u].occluder ? fmt::kVoxelOccluder : 0;
      st.occluders += vox[u].occluder;
      v.distance_um = um(std::sqrt(vox[u].distance2) * s);
      orec.insert(orec.end(), hides[u].begin(), hides[u].end());
      v.occluded_end = static_cast<std::uint32_t>(orec.size());
      st.occlusion_pairs += hides[u].size();
      if (u < ncov)
        for (const auto& f : faces[u]) {
          fmt::FaceRecord r{};
          r.dir = f.dir;
          r.flags = f.good ? fmt::kFaceGood : 0;
          srec.insert(srec.end(), f.spans.begin(), f.spans.end());
          r.span_end = static_cast<std::uint32_t>(srec.size());
          r.pixel_count = f.pixels;
          facerec.push_back(r);
          st.good_faces += f.good;
          st.pixels += f.pixels;
        }
      v.face_end = static_cast<std::uint32_t>(facerec.size());
      // Offset box over this frustum and its quarter turns.
      int x = vox[u].offset[0], y = vox[u].offset[1];
      for (int t = 0; t < 4; ++t) {
        box_lo = {std::min(box_lo[0], x), std::min(box_lo[1], y), std::min(box_lo[2], vox[u].offset[2])};
        box_hi = {std::max(box_hi[0], x), std::max(box_hi[1], y), std::max(box_hi[2], vox[u].offset[2])};
        std::tie(x, y) = std::pair{-y, x};
      }
    }
    st.voxels = static_cast<std::uint32_t>(n);
    st.coverage_voxels = static_cast<std::uint32_t>(ncov);
    st.faces = facerec.size();
    st.spans = srec.size();
    result.frustums.push_back(st);

    fmt::FrustumRecord fr{};
    fr.voxel_count = st.voxels;
    fr.coverage_voxel_count = st.coverage_voxels;
    fr.occlusion_count = static_cast<std::uint32_t>(orec.size());
    fr.face_count = static_cast<std::uint32_t>(facerec.size());
    fr.span_count = static_cast<std::uint32_t>(srec.size());
    fr.occluder_count = st.occluders;
    const Eigen::Vector3d cam_off = (pose.centre - Eigen::Vector3d(0.5, 0.5, 0.5)) * s;
    for (int a = 0; a < 3; ++a) fr.camera_um[a] = static_cast<std::int32_t>(std::llround(cam_off[a] * 1e6));
    frecs.push_back(fr);
    meta.max_frustum_voxels = std::max(meta.max_frustum_voxels, st.voxels - st.occluders);
    meta.max_voxel_records = std::max(meta.max_voxel_records, st.voxels);
    per_frustum.push_back({std::move(vrec), std::move(orec), std::move(facerec), std::move(srec)});
  }
  if (box_lo[0] > box_hi[0]) box_lo = box_hi = {0, 0, 0};  // no frustum voxels at all
  for (int a = 0; a < 3; ++a) {
    meta.offset_min[a] = static_cast<std::int16_t>(box_lo[a]);
    meta.offset_max[a] = static_cast<std::int16_t>(box_hi[a]);
  }

  // Primitives and swaths.
  auto prims = make_primitives(c, cam, ys);
  {
    Progress p(opt, "primitives: swaths", prims.size(), 0.95, 1.0);
    parallel_chunks(prims.size(), 4, threads, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i)
        prims[i].swath = swath_voxels(c, ys.yaws[static_cast<std::size_t>(prims[i].start_yaw)], prims[i]);
    }, p);
  }
  std::vector<fmt::YawRecord> yrec;
  std::vector<fmt::PrimitiveRecord> prec;
  std::vector<fmt::VoxelOffset> swrec;
  std::size_t pi = 0;
  for (std::size_t k = 0; k < ys.yaws.size(); ++k) {
    const Yaw& y = ys.yaws[k];
    for (; pi < prims.size() && prims[pi].start_yaw == static_cast<int>(k); ++pi) {
      const auto& p = prims[pi];
      fmt::PrimitiveRecord r{};
      r.start_yaw = static_cast<std::uint16_t>(p.start_yaw);
      r.end_yaw = static_cast<std::uint16_t>(p.end_yaw);
      r.dx = static_cast<std::int16_t>(p.offset[0]);
      r.dy = static_cast<std::int16_t>(p.offset[1]);
      r.dz = static_cast<std::int16_t>(p.offset[2]);
      r.kind = static_cast<std::uint8_t>(p.kind);
      r.cost_ms = p.cost_ms;
      r.length_um = p.length_um;
      for (const auto& v : p.swath)
        swrec.push_back({static_cast<std::int16_t>(v[0]), static_cast<std::int16_t>(v[1]), static_cast<std::int16_t>(v[2]), 0});
      r.swath_end = static_cast<std::uint32_t>(swrec.size());
      prec.push_back(r);
    }
    fmt::YawRecord yr{};
    yr.angle_udeg = udeg(y.angle_rad);
    yr.heading_x = static_cast<std::int16_t>(y.heading_x);
    yr.heading_y = static_cast<std::int16_t>(y.heading_y);
    yr.frustum = static_cast<std::uint16_t>(y.frustum);
    yr.quarter_turns = static_cast<std::uint8_t>(y.quarter_turns);
    yr.primitive_end = static_cast<std::uint32_t>(prec.size());
    yrec.push_back(yr);
  }
  meta.primitive_count = static_cast<std::uint32_t>(prec.size());
  meta.swath_voxel_count = static_cast<std::uint32_t>(swrec.size());
  result.primitives = prec.size();
  result.swath_voxels = swrec.size();

  writer.add(fmt::SectionType::kMetadata, 0, std::vector<fmt::TableMetadata>{meta});
  writer.add_bytes(static_cast<std::uint32_t>(fmt::SectionType::kProvenance), 0,
                   provenance_archive(Provenance{kGeneratorVersion, c}));
  writer.add(fmt::SectionType::kYaws, 0, yrec);
  writer.add(fmt::SectionType::kPrimitives, 0, prec);
  writer.add(fmt::SectionType::kSwathVoxels, 0, swrec);
  writer.add(fmt::SectionType::kFrustums, 0, frecs);
  // Small global sections first, then each frustum's sections together.
  for (std::size_t fi = 0; fi < per_frustum.size(); ++fi) {
    const auto idx = static_cast<std::uint32_t>(fi);
    writer.add(fmt::SectionType::kFrustumVoxels, idx, per_frustum[fi].voxels);
    writer.add(fmt::SectionType::kFrustumOcclusion, idx, per_frustum[fi].occlusion);
    writer.add(fmt::SectionType::kFrustumFaces, idx, per_frustum[fi].faces);
    writer.add(fmt::SectionType::kFrustumSpans, idx, per_frustum[fi].spans);
  }
  result.image = writer.build();
  return result;
}

}  // namespace excov::gen
