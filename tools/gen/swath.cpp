#include "swath.hpp"

#include <CGAL/Gmpq.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/convex_hull_2.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>

namespace excov::gen {

namespace {
using Q = CGAL::Gmpq;
using K = CGAL::Simple_cartesian<Q>;
using P2 = K::Point_2;

// The decimal a user wrote, recovered exactly from its double: the shortest
// round-trip representation of 0.3 is "0.3", i.e. 3/10.
Q exact_decimal(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, res.ptr);
  int exp10 = 0;
  if (const auto e = s.find_first_of("eE"); e != std::string::npos) {
    exp10 = std::stoi(s.substr(e + 1));
    s.resize(e);
  }
  bool neg = false;
  if (!s.empty() && s[0] == '-') {
    neg = true;
    s.erase(0, 1);
  }
  if (const auto dot = s.find('.'); dot != std::string::npos) {
    exp10 -= static_cast<int>(s.size() - dot - 1);
    s.erase(dot, 1);
  }
  std::string num = (neg ? "-" : "") + s, den = "1";
  if (exp10 >= 0) num += std::string(static_cast<std::size_t>(exp10), '0');
  else den += std::string(static_cast<std::size_t>(-exp10), '0');
  return Q(num + "/" + den);
}

Q sq(const Q& x) { return x * x; }

Q dist2_point_square(const P2& p, int i, int j) {
  const Q zero(0);
  const Q dx = std::max({Q(i) - p.x(), zero, p.x() - Q(i + 1)});
  const Q dy = std::max({Q(j) - p.y(), zero, p.y() - Q(j + 1)});
  return sq(dx) + sq(dy);
}

Q dist2_point_segment(const P2& p, const P2& a, const P2& b) {
  const Q vx = b.x() - a.x(), vy = b.y() - a.y();
  const Q len2 = sq(vx) + sq(vy);
  Q t = len2 == 0 ? Q(0) : ((p.x() - a.x()) * vx + (p.y() - a.y()) * vy) / len2;
  t = std::clamp(t, Q(0), Q(1));
  return sq(a.x() + t * vx - p.x()) + sq(a.y() + t * vy - p.y());
}

// Squared distance between segment [a, b] and the closed square [i,i+1]x[j,j+1].
Q dist2_segment_square(const P2& a, const P2& b, int i, int j) {
  const K::Iso_rectangle_2 sqr(P2(i, j), P2(i + 1, j + 1));
  if (a == b) return dist2_point_square(a, i, j);
  if (CGAL::do_intersect(K::Segment_2(a, b), sqr)) return Q(0);
  Q d = std::min(dist2_point_square(a, i, j), dist2_point_square(b, i, j));
  for (int c = 0; c < 4; ++c) d = std::min(d, dist2_point_segment(P2(i + (c & 1), j + (c >> 1)), a, b));
  return d;
}

// Closed convex polygon (counter-clockwise hull) meets closed square: no separating axis.
bool hull_meets_square(const std::vector<P2>& hull, int i, int j) {
  Q xmin = hull[0].x(), xmax = xmin, ymin = hull[0].y(), ymax = ymin;
  for (const auto& p : hull) {
    xmin = std::min(xmin, p.x()); xmax = std::max(xmax, p.x());
    ymin = std::min(ymin, p.y()); ymax = std::max(ymax, p.y());
  }
  if (xmax < Q(i) || xmin > Q(i + 1) || ymax < Q(j) || ymin > Q(j + 1)) return false;
  for (std::size_t e = 0; e < hull.size() && hull.size() > 1; ++e) {
    const P2& a = hull[e];
    const P2& b = hull[(e + 1) % hull.size()];
    bool all_right = true;  // every square corner strictly outside this edge
    for (int c = 0; c < 4 && all_right; ++c)
      all_right = CGAL::orientation(a, b, P2(i + (c & 1), j + (c >> 1))) == CGAL::RIGHT_TURN;
    if (all_right) return false;
  }
  return true;
}
}  // namespace

std::vector<std::array<int, 3>> swath_voxels(const Config& c, const Yaw& yaw, const MotionPrimitive& p) {
  const Q s = exact_decimal(c.voxel_size);
  const Q half_h = exact_decimal(c.body.height) / (Q(2) * s);
  const bool box = c.body.shape == BodyShape::kBox;
  // Turning box: circumscribed cylinder (conservative).
  const bool use_cylinder = !box || p.kind == format::PrimitiveKind::kTurn;
  Q r2;
  if (!box) r2 = sq(exact_decimal(c.body.radius) / s);
  else r2 = (sq(exact_decimal(c.body.box_size[0]) / s) + sq(exact_decimal(c.body.box_size[1]) / s)) / Q(4);
  const double reach = std::sqrt(CGAL::to_double(r2)) + 2;
  const double hz = CGAL::to_double(half_h) + 2;
  const Q half(1, 2);
  const std::array<Q, 3> D{Q(p.offset[0]), Q(p.offset[1]), Q(p.offset[2])};

  std::vector<std::array<int, 3>> out;
  const int k0 = static_cast<int>(std::floor(std::min(0, p.offset[2]) - hz));
  const int k1 = static_cast<int>(std::ceil(std::max(0, p.offset[2]) + hz));
  const int i0 = static_cast<int>(std::floor(std::min(0, p.offset[0]) - reach)), i1 = static_cast<int>(std::ceil(std::max(0, p.offset[0]) + reach));
  const int j0 = static_cast<int>(std::floor(std::min(0, p.offset[1]) - reach)), j1 = static_cast<int>(std::ceil(std::max(0, p.offset[1]) + reach));
  for (int k = k0; k <= k1; ++k) {
    // Parameters t in [0,1] where the body's z extent meets [k, k+1].
    Q t0(0), t1(1);
    const Q lo = Q(k) - half_h - half, hi = Q(k + 1) + half_h - half;  // range of the centre's z offset
    if (D[2] == 0) {
      if (Q(0) < lo || Q(0) > hi) continue;
    } else {
      Q a = lo / D[2], b = hi / D[2];
      if (a > b) std::swap(a, b);
      t0 = std::max(t0, a);
      t1 = std::min(t1, b);
      if (t0 > t1) continue;
    }
    const P2 A(half + t0 * D[0], half + t0 * D[1]), B(half + t1 * D[0], half + t1 * D[1]);
    std::vector<P2> hull;
    if (!use_cylinder) {
      const Q cs(yaw.cos), sn(yaw.sin);  // exact values of the rounded rotation
      const Q hx = exact_decimal(c.body.box_size[0]) / (Q(2) * s), hy = exact_decimal(c.body.box_size[1]) / (Q(2) * s);
      std::vector<P2> pts;
      for (const P2& centre : {A, B})
        for (int sx : {-1, 1})
          for (int sy : {-1, 1}) {
            const Q lx = hx * Q(sx), ly = hy * Q(sy);
            pts.emplace_back(centre.x() + cs * lx - sn * ly, centre.y() + sn * lx + cs * ly);
          }
      CGAL::convex_hull_2(pts.begin(), pts.end(), std::back_inserter(hull));
    }
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const bool hit = use_cylinder ? dist2_segment_square(A, B, i, j) <= r2 : hull_meets_square(hull, i, j);
        if (hit) out.push_back({i, j, k});
      }
  }
  return out;
}

}  // namespace excov::gen
