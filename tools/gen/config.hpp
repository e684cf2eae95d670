// The camera + MAV configuration excov-gen builds a table from.
// docs/config.md documents every field; load_config() enforces it and throws
// ConfigError naming the file, line, field, what was expected and what was found;
// a file that cannot be read throws tools::IoError.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace excov::gen {

struct CameraConfig {
  int width = 0, height = 0;          // pixels
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::vector<double> distortion;     // OpenCV order k1 k2 p1 p2 [k3 [k4 k5 k6]]; empty = none
  double depth_near = 0, depth_far = 0;  // metres, along the optical axis
  double coverage_far = 0;            // metres, <= depth_far; faces counted only nearer than this
};

struct CameraMount {
  std::array<double, 3> translation{};   // camera centre in the body frame (x fwd, y left, z up), m
  std::array<double, 3> rotation_rpy_deg{};  // roll, pitch, yaw from looking straight along body +x
};

enum class BodyShape { kCylinder, kBox };

struct BodyConfig {
  BodyShape shape = BodyShape::kCylinder;
  double radius = 0, height = 0;          // cylinder, metres
  std::array<double, 3> box_size{};       // box: length (x), width (y), height (z), metres
};

struct MotionConfig {
  double speed = 0;          // m/s for straight moves
  double yaw_rate_deg = 0;   // deg/s for turns on the spot
  bool vertical_moves = false;
  int max_step = 1;          // straight moves reach lattice points up to this many steps (Chebyshev)
};

struct YawConfig {
  int count = 0;                     // integer-vector headings: 4, 8 or 16
  std::vector<double> angles_deg;    // or an explicit list (then count == 0)
};

// The beam-based inverse sensor model of the simulator's mapping (the
// paper's section III): not used by the tables, only by excov-sim.
struct SensorModelConfig {
  double sigma = 0;          // m: the least band behind a return marked occupied (the band also follows the depth noise)
  double p_occupied = 0.7;   // update probability of an occupied voxel, in (0.5, 1)
  double p_free = 0.4;       // and of a free one, in (0, 0.5)
  double clamp_min = 0.1192, clamp_max = 0.971;  // probability clamping, as OctoMap's defaults
};

// The exploration and coverage planner's settings (excov-sim; the paper's
// Section II-B/C). Not table geometry: they are not in the table, its config
// signature, its provenance, or a bound cache's key, so tuning the planner
// never changes a table's bytes or invalidates a cache.
struct PlannerConfig {
  double lambda_per_s = 0.25;        // U1's lambda, per second of flight, >= 0
  double kappa = 1.5;                // coverage budget B = kappa * l_min(a, b), >= 1
  int samples = 40;                  // N sampled states for the coverage path, in [1, 1000]
  std::string solver = "heuristic";  // "heuristic" | "cbc"
  double time_limit_s = 3;           // the solver's time budget, > 0
  double replan_fraction = 0.5;      // replan when I(goal) drops below this fraction of its value at selection, [0, 1]
  int min_gain = 0;                  // stop when no candidate goal has I(s) > min_gain, >= 0
  std::uint32_t seed = 1;            // sampling seed
  // Finishing, the coverage planner's last phase (our extension): once no
  // candidate has I(s) > min_gain, fly to states that see unobserved good
  // faces, drawing `finish_samples` reachable states per replan, until none
  // sees `finish_min_faces`. 0 samples: stop when exploration is done (the paper).
  int finish_samples = 200;          // [0, 100000]
  int finish_min_faces = 50;         // >= 1
  // Far goals, the coverage planner's phase between exploration and
  // finishing (our extension): once no frontier candidate has I(s) >
  // min_gain, any reachable state that sees more than `far_min_gain`
  // unknown voxels is a goal. false: the paper's candidates only.
  bool far_goals = true;
  int far_min_gain = 50;             // >= 0
};

struct Config {
  std::string name;
  CameraConfig camera;
  CameraMount camera_to_body;
  double voxel_size = 0;       // metres
  double lattice_spacing = 0;  // metres, an integer multiple of voxel_size
  YawConfig yaws;
  BodyConfig body;
  MotionConfig motion;
  double theta_max_deg = 0;    // viewing-angle limit of a good face
  int min_face_pixels = 0;     // p: pixel-area limit of a good face
  SensorModelConfig sensor;    // optional section `sensor_model`
  PlannerConfig planner;       // optional section `planner` (not table geometry, see above)

  [[nodiscard]] int lattice_voxels() const;  // lattice spacing in voxels
};

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// a / b for two decimals as written in a config, correctly rounded: 0.3 / 0.1
// is exactly 3, where plain double division gives 2.9999999999999996. Used
// wherever a config length is compared with voxel coordinates, so that a
// voxel centre lying exactly on the near plane is decided as the maths says.
double decimal_ratio(double a, double b);

// Reads and validates a YAML config. Throws ConfigError on any problem.
Config load_config(const std::filesystem::path& path);
// Same, from text (`origin` names it in errors).
Config parse_config(const std::string& yaml_text, const std::string& origin);

}  // namespace excov::gen
