#include <gtest/gtest.h>

#include "tool_errors.hpp"

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "config.hpp"
#include "provenance.hpp"
#include "support/tiny_table.hpp"

using excov::gen::ConfigError;
using excov::gen::parse_config;

namespace {

std::string replaced(const std::string& from, const std::string& to) {
  std::string s = excov::test::kTinyYaml;
  const auto at = s.find(from);
  if (at == std::string::npos) throw std::logic_error("test setup: '" + from + "' not in the tiny config");
  return s.replace(at, from.size(), to);
}

// The error text for a config, or "" if it parsed.
std::string error_of(const std::string& yaml) {
  try {
    parse_config(yaml, "cam.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

void expect_error(const std::string& yaml, std::initializer_list<const char*> parts) {
  const std::string e = error_of(yaml);
  ASSERT_FALSE(e.empty()) << "config was accepted:\n" << yaml;
  EXPECT_EQ(e.rfind("cam.yaml:", 0), 0u) << e;  // names the file (and line)
  for (const char* p : parts) EXPECT_NE(e.find(p), std::string::npos) << "missing '" << p << "' in: " << e;
}

// Every config shipped in data/configs/ (a new one is checked without
// editing a list here), in name order.
std::vector<std::string> shipped_configs() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(std::string(EXCOV_SOURCE_DIR) + "/data/configs"))
    if (e.path().extension() == ".yaml") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  if (out.size() < 4) throw std::logic_error("test setup: data/configs/ should hold at least the four shipped configs");
  return out;
}

}  // namespace

TEST(Config, TinyAndShippedConfigsParse) {
  const auto c = excov::test::tiny_config();
  EXPECT_EQ(c.camera.width, 64);
  EXPECT_DOUBLE_EQ(c.camera.coverage_far, 0.8);
  EXPECT_EQ(c.lattice_voxels(), 1);
  EXPECT_EQ(c.yaws.count, 16);
  for (const std::string& f : shipped_configs())
    EXPECT_NO_THROW(excov::gen::load_config(f)) << f;
}

TEST(Config, ErrorNamesLineFieldExpectedAndActual) {
  const std::string e = error_of(replaced("fx: 40", "fx: -5"));
  // fx is on line 5, column 7 of the tiny config.
  EXPECT_EQ(e, "cam.yaml:5:7: field 'camera.fx': expected a number > 0, got '-5'");
}

TEST(Config, MissingField) { expect_error(replaced("  fy: 40\n", ""), {"camera.fy", "required", "missing"}); }
TEST(Config, UnknownField) { expect_error(replaced("  fy: 40\n", "  fy: 40\n  fz: 3\n"), {"camera.fz", "unknown field 'fz'"}); }
TEST(Config, UnknownTopLevelField) { expect_error(replaced("name: tiny", "nmae: tiny"), {"nmae", "unknown field"}); }
TEST(Config, WrongType) { expect_error(replaced("width: 64", "width: wide"), {"camera.width", "a number", "'wide'"}); }
TEST(Config, NotAWholeNumber) { expect_error(replaced("width: 64", "width: 64.5"), {"camera.width", "whole number", "'64.5'"}); }
TEST(Config, WrongShape) { expect_error(replaced("depth_range: [0.15, 1.0]", "depth_range: 1.0"), {"camera.depth_range", "a list of 2 numbers"}); }
TEST(Config, VoxelSizeNotPositive) {
  expect_error(replaced("voxel_size: 0.1", "voxel_size: 0"), {"voxel_size", "> 0", "'0'"});
  expect_error(replaced("voxel_size: 0.1", "voxel_size: -0.1"), {"voxel_size", "> 0", "'-0.1'"});
}
TEST(Config, FieldOfViewOf180OrMore) {
  // A pinhole image always spans less than 180 degrees: the only ways to ask
  // for more are a principal point outside the image (which puts image
  // corners behind the camera once rotated) or a distortion model that folds.
  expect_error(replaced("cx: 31.5", "cx: 99"), {"camera.cx", "principal point inside the image", "'99'"});
}
TEST(Config, NearNotBeforeFar) {
  expect_error(replaced("depth_range: [0.15, 1.0]", "depth_range: [1.0, 1.0]"), {"camera.depth_range", "near < far"});
  expect_error(replaced("depth_range: [0.15, 1.0]", "depth_range: [2.0, 1.0]"), {"camera.depth_range", "near < far"});
}
TEST(Config, NearInsideOneVoxel) {
  expect_error(replaced("depth_range: [0.15, 1.0]", "depth_range: [0.05, 1.0]"), {"camera.depth_range", "near >= voxel_size"});
}
TEST(Config, CoverageRangeOutsideDepthRange) {
  expect_error(replaced("coverage_range: 0.8", "coverage_range: 1.5"), {"camera.coverage_range", "(near, far]"});
}
TEST(Config, LatticeNotAMultipleOfTheVoxel) {
  expect_error(replaced("lattice_spacing: 0.1", "lattice_spacing: 0.15"),
               {"lattice_spacing", "integer multiple of voxel_size 0.1", "'0.15'", "1.5"});
}
TEST(Config, ThetaMaxOutOfRange) {
  expect_error(replaced("theta_max_deg: 70", "theta_max_deg: 90"), {"coverage.theta_max_deg", "(0, 90)", "'90'"});
  expect_error(replaced("theta_max_deg: 70", "theta_max_deg: 0"), {"coverage.theta_max_deg", "(0, 90)", "'0'"});
}
TEST(Config, EmptyYawSet) {
  expect_error(replaced("  count: 16\n", "  angles_deg: []\n"), {"yaws.angles_deg", "non-empty"});
  expect_error(replaced("  count: 16\n", "  count: 6\n"), {"yaws.count", "4, 8 or 16", "'6'"});
  expect_error(replaced("yaws:\n  count: 16\n", "yaws: {}\n"), {"yaws", "exactly one of"});
  expect_error(replaced("  count: 16\n", ""), {"'yaws'", "expected a map, got nothing"});
}
TEST(Config, YawAnglesMustIncrease) {
  expect_error(replaced("  count: 16\n", "  angles_deg: [0, 90, 45]\n"), {"yaws.angles_deg[2]", "increasing", "'45'"});
}
TEST(Config, BodyShape) {
  expect_error(replaced("shape: cylinder", "shape: sphere"), {"body.shape", "'cylinder' or 'box'", "'sphere'"});
}
TEST(Config, NotYaml) {
  const std::string e = error_of("camera: [1, 2\n");
  EXPECT_NE(e.find("cam.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("not valid YAML"), std::string::npos) << e;
}
TEST(Config, MissingFileOrADirectoryIsAnIoError) {
  try {
    excov::gen::load_config("/nonexistent/cam.yaml");
    FAIL() << "no error";
  } catch (const excov::tools::IoError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/cam.yaml: cannot open config file: no such file");
  }
  try {
    excov::gen::load_config("/tmp");
    FAIL() << "no error";
  } catch (const excov::tools::IoError& e) {
    EXPECT_EQ(std::string(e.what()), "/tmp: expected a config file, got a directory");
  }
}

TEST(Config, AKeyGivenTwiceNamesBothLines) {
  // yaml-cpp keeps both and returns the first; other readers take the last.
  const std::string e = error_of("name: a\nname: b\n");
  EXPECT_NE(e.find("cam.yaml:2:1: field 'name': expected each field once, got a second 'name' (the first is on line 1)"),
            std::string::npos)
      << e;
}

TEST(Config, CanonicalYamlRoundTrips) {
  for (const std::string& f : shipped_configs()) {
    const auto a = excov::gen::load_config(f);
    const auto y = excov::gen::config_to_yaml(a);
    const auto b = parse_config(y, "roundtrip");
    EXPECT_EQ(excov::gen::config_to_yaml(b), y) << f;
    EXPECT_EQ(excov::gen::config_archive(b), excov::gen::config_archive(a)) << f;
  }
}

TEST(Config, ProvenanceArchiveRoundTrips) {
  const auto c = excov::test::tiny_config();
  const auto xml = excov::gen::provenance_archive({excov::gen::kGeneratorVersion, c});
  const auto p = excov::gen::read_provenance(xml);
  EXPECT_EQ(p.generator_version, excov::gen::kGeneratorVersion);
  EXPECT_EQ(excov::gen::config_to_yaml(p.config), excov::gen::config_to_yaml(c));
  EXPECT_THROW(excov::gen::read_provenance("<not an archive>"), std::runtime_error);
}

TEST(Config, DecimalRatioIsCorrectlyRounded) {
  EXPECT_EQ(excov::gen::decimal_ratio(0.3, 0.1), 3.0);  // plain division: 2.9999999999999996
  EXPECT_EQ(excov::gen::decimal_ratio(0.15, 0.1), 1.5);
  EXPECT_EQ(excov::gen::decimal_ratio(4.0, 0.1), 40.0);
  EXPECT_EQ(excov::gen::decimal_ratio(0.7, 0.2), 3.5);
  EXPECT_EQ(excov::gen::decimal_ratio(1.0, 3.0), 1.0 / 3.0);
}

TEST(Config, SensorModelDefaultsAndValues) {
  const auto d = excov::test::tiny_config();  // no sensor_model section: the defaults
  EXPECT_DOUBLE_EQ(d.sensor.sigma, 0.0);
  EXPECT_DOUBLE_EQ(d.sensor.p_occupied, 0.7);
  EXPECT_DOUBLE_EQ(d.sensor.p_free, 0.4);
  EXPECT_DOUBLE_EQ(d.sensor.clamp_min, 0.1192);
  EXPECT_DOUBLE_EQ(d.sensor.clamp_max, 0.971);
  const auto c = parse_config(std::string(excov::test::kTinyYaml) +
                                  "sensor_model:\n  sigma: 0.08\n  p_occupied: 0.9\n  p_free: 0.3\n  clamp: [0.2, 0.8]\n",
                              "cam.yaml");
  EXPECT_DOUBLE_EQ(c.sensor.sigma, 0.08);
  EXPECT_DOUBLE_EQ(c.sensor.p_occupied, 0.9);
  EXPECT_DOUBLE_EQ(c.sensor.p_free, 0.3);
  EXPECT_DOUBLE_EQ(c.sensor.clamp_min, 0.2);
  EXPECT_DOUBLE_EQ(c.sensor.clamp_max, 0.8);
  // Part of the canonical config: it round-trips and changes the signature.
  const auto back = parse_config(excov::gen::config_to_yaml(c), "canonical.yaml");
  EXPECT_EQ(excov::gen::config_to_yaml(back), excov::gen::config_to_yaml(c));
  EXPECT_NE(excov::gen::config_to_yaml(c), excov::gen::config_to_yaml(d));
}

TEST(Config, SensorModelOutOfRange) {
  const std::string base = excov::test::kTinyYaml;
  expect_error(base + "sensor_model:\n  sigma: -0.01\n", {"sensor_model.sigma", "[0, far", "'-0.01'"});
  expect_error(base + "sensor_model:\n  sigma: 2\n", {"sensor_model.sigma", "[0, far", "'2'"});
  expect_error(base + "sensor_model:\n  p_occupied: 0.5\n", {"sensor_model.p_occupied", "(0.5, 1)", "'0.5'"});
  expect_error(base + "sensor_model:\n  p_free: 0.5\n", {"sensor_model.p_free", "(0, 0.5)", "'0.5'"});
  expect_error(base + "sensor_model:\n  clamp: [0.6, 0.9]\n", {"sensor_model.clamp", "0 < min < 0.5 < max < 1"});
  expect_error(base + "sensor_model:\n  clamp: [0.1]\n", {"sensor_model.clamp", "a list of 2 numbers"});
  expect_error(base + "sensor_model:\n  sigmaa: 0.1\n", {"sensor_model.sigmaa", "unknown field"});
}

// The planner section: values from the PlannerConfig spec (docs/config.md).
TEST(Config, PlannerDefaults) {
  const auto p = excov::test::tiny_config().planner;  // no planner section
  EXPECT_DOUBLE_EQ(p.lambda_per_s, 0.25);
  EXPECT_DOUBLE_EQ(p.kappa, 1.5);
  EXPECT_EQ(p.samples, 40);
  EXPECT_EQ(p.solver, "heuristic");
  EXPECT_DOUBLE_EQ(p.time_limit_s, 3);
  EXPECT_DOUBLE_EQ(p.replan_fraction, 0.5);
  EXPECT_EQ(p.min_gain, 0);
  EXPECT_EQ(p.seed, 1u);
  EXPECT_EQ(p.finish_samples, 200);
  EXPECT_EQ(p.finish_min_faces, 50);
  EXPECT_TRUE(p.far_goals);
  EXPECT_EQ(p.far_min_gain, 50);
  for (const std::string& f : shipped_configs()) {  // they spell out the defaults
    const auto s = excov::gen::load_config(f).planner;
    // The one exception, named: the statue's finishing threshold is the
    // reference's 50 faces of 0.1 m as faces of its 0.4 m voxels (the same
    // 0.5 m2 of surface, docs/config.md).
    if (f.ends_with("/statue.yaml")) {
      EXPECT_EQ(s.finish_min_faces, 3) << f;
      EXPECT_DOUBLE_EQ(excov::gen::load_config(f).voxel_size, 0.4) << f;
    } else {
      EXPECT_EQ(s.finish_min_faces, p.finish_min_faces) << f;
    }
    EXPECT_DOUBLE_EQ(s.lambda_per_s, p.lambda_per_s) << f;
    EXPECT_DOUBLE_EQ(s.kappa, p.kappa) << f;
    EXPECT_EQ(s.samples, p.samples) << f;
    EXPECT_EQ(s.solver, p.solver) << f;
    EXPECT_DOUBLE_EQ(s.time_limit_s, p.time_limit_s) << f;
    EXPECT_DOUBLE_EQ(s.replan_fraction, p.replan_fraction) << f;
    EXPECT_EQ(s.min_gain, p.min_gain) << f;
    EXPECT_EQ(s.seed, p.seed) << f;
    EXPECT_EQ(s.finish_samples, p.finish_samples) << f;
    EXPECT_EQ(s.far_goals, p.far_goals) << f;
    EXPECT_EQ(s.far_min_gain, p.far_min_gain) << f;
  }
}

TEST(Config, PlannerValues) {
  const auto p = parse_config(std::string(excov::test::kTinyYaml) +
                                  "planner:\n  lambda: 0.1\n  kappa: 2\n  samples: 1000\n  solver: cbc\n"
                                  "  time_limit_s: 0.5\n  replan_fraction: 1\n  min_gain: 7\n  seed: 4294967295\n"
                                  "  finish_samples: 0\n  finish_min_faces: 1\n  far_goals: false\n  far_min_gain: 0\n",
                              "cam.yaml")
                     .planner;
  EXPECT_DOUBLE_EQ(p.lambda_per_s, 0.1);
  EXPECT_DOUBLE_EQ(p.kappa, 2);
  EXPECT_EQ(p.samples, 1000);
  EXPECT_EQ(p.solver, "cbc");
  EXPECT_DOUBLE_EQ(p.time_limit_s, 0.5);
  EXPECT_DOUBLE_EQ(p.replan_fraction, 1);
  EXPECT_EQ(p.min_gain, 7);
  EXPECT_EQ(p.seed, 4294967295u);
  EXPECT_EQ(p.finish_samples, 0);
  EXPECT_EQ(p.finish_min_faces, 1);
  EXPECT_FALSE(p.far_goals);
  EXPECT_EQ(p.far_min_gain, 0);
  // The closed ends of the ranges, and a partial section keeps the other defaults.
  const auto q = parse_config(std::string(excov::test::kTinyYaml) +
                                  "planner:\n  lambda: 0\n  kappa: 1\n  samples: 1\n  replan_fraction: 0\n  seed: 0\n",
                              "cam.yaml")
                     .planner;
  EXPECT_DOUBLE_EQ(q.lambda_per_s, 0);
  EXPECT_DOUBLE_EQ(q.kappa, 1);
  EXPECT_EQ(q.samples, 1);
  EXPECT_DOUBLE_EQ(q.replan_fraction, 0);
  EXPECT_EQ(q.seed, 0u);
  EXPECT_EQ(q.solver, "heuristic");
  EXPECT_DOUBLE_EQ(q.time_limit_s, 3);
  EXPECT_EQ(q.min_gain, 0);
}

TEST(Config, PlannerOutOfRange) {
  const std::string base = std::string(excov::test::kTinyYaml) + "planner:\n  ";
  expect_error(base + "lambda: -0.1\n", {"planner.lambda", ">= 0", "'-0.1'"});
  expect_error(base + "lambda: fast\n", {"planner.lambda", "a number", "'fast'"});
  expect_error(base + "kappa: 0.9\n", {"planner.kappa", ">= 1", "'0.9'"});
  expect_error(base + "samples: 0\n", {"planner.samples", "[1, 1000]", "'0'"});
  expect_error(base + "samples: 1001\n", {"planner.samples", "[1, 1000]", "'1001'"});
  expect_error(base + "samples: 2.5\n", {"planner.samples", "whole number", "'2.5'"});
  expect_error(base + "solver: gurobi\n", {"planner.solver", "'heuristic' or 'cbc'", "'gurobi'"});
  expect_error(base + "solver: [cbc]\n", {"planner.solver", "'heuristic' or 'cbc'", "a list of 1"});
  expect_error(base + "time_limit_s: 0\n", {"planner.time_limit_s", "> 0", "'0'"});
  expect_error(base + "replan_fraction: 1.5\n", {"planner.replan_fraction", "[0, 1]", "'1.5'"});
  expect_error(base + "replan_fraction: -0.1\n", {"planner.replan_fraction", "[0, 1]", "'-0.1'"});
  expect_error(base + "min_gain: -1\n", {"planner.min_gain", ">= 0", "'-1'"});
  expect_error(base + "seed: -1\n", {"planner.seed", "[0, 4294967295]", "'-1'"});
  expect_error(base + "seed: 4294967296\n", {"planner.seed", "[0, 4294967295]", "'4294967296'"});
  expect_error(base + "seed: 1.5\n", {"planner.seed", "whole number", "'1.5'"});
  expect_error(base + "far_min_gain: -1\n", {"planner.far_min_gain", ">= 0", "'-1'"});
  expect_error(base + "far_goals: sometimes\n", {"planner.far_goals", "true or false", "'sometimes'"});
  expect_error(base + "lamda: 0.1\n", {"planner.lamda", "unknown field 'lamda'"});
  expect_error(std::string(excov::test::kTinyYaml) + "planner: 3\n", {"'planner'", "a map", "'3'"});
}

// Planner settings are not table geometry: they must not reach the canonical
// config, its signature (a bound cache's key) or the provenance record.
TEST(Config, PlannerIsNotInTheSignatureOrProvenance) {
  const auto a = excov::test::tiny_config();
  const auto b = parse_config(std::string(excov::test::kTinyYaml) +
                                  "planner:\n  lambda: 0.1\n  kappa: 3\n  samples: 7\n  solver: cbc\n"
                                  "  time_limit_s: 9\n  replan_fraction: 0.2\n  min_gain: 5\n  seed: 42\n  far_goals: false\n  far_min_gain: 9\n",
                              "cam.yaml");
  ASSERT_EQ(b.planner.samples, 7);  // the section did parse
  EXPECT_EQ(excov::gen::config_to_yaml(a), excov::gen::config_to_yaml(b));
  EXPECT_EQ(excov::gen::config_signature(a), excov::gen::config_signature(b));
  EXPECT_EQ(excov::gen::config_archive(a), excov::gen::config_archive(b));
  EXPECT_EQ(excov::gen::provenance_archive({excov::gen::kGeneratorVersion, a}),
            excov::gen::provenance_archive({excov::gen::kGeneratorVersion, b}));
  EXPECT_EQ(excov::gen::config_to_yaml(b).find("planner"), std::string::npos);
}

TEST(Config, PlannerDoesNotChangeTheTableBytes) {
  auto a = excov::test::tiny_config();
  auto b = a;
  b.planner.lambda_per_s = 2;
  b.planner.kappa = 4;
  b.planner.samples = 3;
  b.planner.solver = "cbc";
  b.planner.time_limit_s = 0.1;
  b.planner.replan_fraction = 1;
  b.planner.min_gain = 100;
  b.planner.seed = 99;
  const auto ta = excov::test::build(a), tb = excov::test::build(b);
  ASSERT_FALSE(ta.image.empty());
  EXPECT_TRUE(ta.image == tb.image) << "table bytes differ: " << ta.image.size() << " vs " << tb.image.size() << " words";
}

// estimate_build against what the builds really hold: within a factor of two
// of the file's size (what the header claims) for the configs built here.
TEST(BuildEstimate, WithinAFactorOfTwoOfTheRealFileAndRefusesAbsurdConfigsBeforeBuilding) {
  std::vector<excov::gen::Config> configs{parse_config(excov::test::kTinyYaml, "tiny.yaml")};
  for (const std::string& f : shipped_configs())
    if (f.find("statue") != std::string::npos || f.find("stereo") != std::string::npos) configs.push_back(excov::gen::load_config(f));
  ASSERT_EQ(configs.size(), 3u);
  for (const auto& c : configs) {
    const auto e = excov::gen::estimate_build(c, 2);
    const double real = static_cast<double>(excov::gen::build_table(c, {}).image.size() * 8);
    EXPECT_GT(e.file_bytes, real / 2) << c.name;
    EXPECT_LT(e.file_bytes, real * 2) << c.name;
  }
  // A legal 16384 x 16384 camera, and a 1 mm voxel: refused with the
  // estimate, before the camera model (which alone would take 10 GiB).
  auto huge = parse_config(excov::test::kTinyYaml, "tiny.yaml");
  huge.camera.width = huge.camera.height = 16384;
  huge.camera.cx = huge.camera.cy = 8191.5;
  huge.camera.fx = huge.camera.fy = 10000;
  try {
    (void)excov::gen::build_table(huge, {});
    FAIL() << "built";
  } catch (const excov::tools::LimitError& e) {
    EXPECT_NE(std::string(e.what()).find("over the limit of 8.0 GiB"), std::string::npos) << e.what();
  }
  auto fine = parse_config(excov::test::kTinyYaml, "tiny.yaml");
  fine.voxel_size = fine.lattice_spacing = 0.001;
  EXPECT_THROW((void)excov::gen::build_table(fine, {}), excov::tools::LimitError);
  // The limit is the caller's.
  excov::gen::BuildOptions small;
  small.max_bytes = 1e5;
  EXPECT_THROW((void)excov::gen::build_table(configs[0], small), excov::tools::LimitError);
}
