// How the coordinates of a world file become excov's world frame (metres,
// z up). One transform, applied once to every point, vertex and octree
// leaf, in this order (docs/sim.md, "Placing a world file"):
//   1. up         the file's up axis (x, y, z, -x, -y, -z) turned to +z by a
//                 quarter or half turn: coordinates permuted and negated,
//                 so exact (most mesh tools write y up)
//   2. units      the file's length unit (m, cm, mm, in) or a scale factor;
//                 cm and mm divide by 100 and 1000, so a coordinate of the
//                 file becomes the nearest double to its value in metres
//   3. rotate     roll, pitch, yaw in degrees: about x, then y, then z
//   4. yaw        about z, degrees
//   5. translate  metres
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace excov::sim {

struct WorldTransform {
  using P3 = std::array<double, 3>;
  // Which axis of the file points up: "x", "y", "z", "-x", "-y" or "-z".
  std::string up = "z";
  // Metres per file unit: p * unit_scale / unit_divisor.
  double unit_scale = 1, unit_divisor = 1;
  std::array<double, 3> rotate_deg{};  // roll, pitch, yaw
  double yaw_deg = 0;
  P3 translate{};

  // The file's unit by name (m, cm, mm, in); false for another name.
  bool set_units(const std::string& name);
  // The point in the world frame.
  [[nodiscard]] P3 apply(const P3& p) const;
  // A length (an octree leaf's edge) in metres.
  [[nodiscard]] double scale_length(double l) const { return l * unit_scale / unit_divisor; }
  // Whether axis-aligned cubes stay axis-aligned (every rotation a multiple
  // of 90 degrees): octree leaves are expanded exactly only then.
  [[nodiscard]] bool axis_aligned() const;
  [[nodiscard]] bool identity() const;
};

inline const std::vector<std::string> kUpAxes{"x", "y", "z", "-x", "-y", "-z"};
inline const std::vector<std::string> kLengthUnits{"m", "cm", "mm", "in"};

// A one-line warning when a world's extent (metres, the largest side of its
// box) is absurd for a building (over 1 km or under 0.5 m), naming the unit
// it was likely written in; nothing otherwise. `sizes` are the box's sides.
std::optional<std::string> unit_hint(const std::array<double, 3>& sizes);

}  // namespace excov::sim
