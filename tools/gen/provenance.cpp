#include "provenance.hpp"

#include <boost/archive/xml_iarchive.hpp>
#include <boost/archive/xml_oarchive.hpp>
#include <boost/serialization/array.hpp>
#include <boost/serialization/nvp.hpp>
#include <boost/serialization/string.hpp>
#include <boost/serialization/vector.hpp>
#include <boost/serialization/version.hpp>

#include <charconv>

#include "excov/format/writer.hpp"
#include <sstream>
#include <stdexcept>

namespace boost::serialization {
using boost::serialization::make_nvp;

template <class A>
void serialize(A& a, excov::gen::CameraConfig& c, unsigned) {
  a& make_nvp("width", c.width) & make_nvp("height", c.height) & make_nvp("fx", c.fx) & make_nvp("fy", c.fy) &
      make_nvp("cx", c.cx) & make_nvp("cy", c.cy) & make_nvp("distortion", c.distortion) &
      make_nvp("depth_near", c.depth_near) & make_nvp("depth_far", c.depth_far) &
      make_nvp("coverage_far", c.coverage_far);
}
template <class A>
void serialize(A& a, excov::gen::CameraMount& m, unsigned) {
  a& make_nvp("translation", m.translation) & make_nvp("rotation_rpy_deg", m.rotation_rpy_deg);
}
template <class A>
void serialize(A& a, excov::gen::BodyConfig& b, unsigned) {
  int shape = static_cast<int>(b.shape);
  a& make_nvp("shape", shape) & make_nvp("radius", b.radius) & make_nvp("height", b.height) &
      make_nvp("box_size", b.box_size);
  b.shape = static_cast<excov::gen::BodyShape>(shape);
}
template <class A>
void serialize(A& a, excov::gen::MotionConfig& m, unsigned) {
  a& make_nvp("speed", m.speed) & make_nvp("yaw_rate_deg", m.yaw_rate_deg) &
      make_nvp("vertical_moves", m.vertical_moves) & make_nvp("max_step", m.max_step);
}
template <class A>
void serialize(A& a, excov::gen::YawConfig& y, unsigned) {
  a& make_nvp("count", y.count) & make_nvp("angles_deg", y.angles_deg);
}
template <class A>
void serialize(A& a, excov::gen::SensorModelConfig& m, unsigned) {
  a& make_nvp("sigma", m.sigma) & make_nvp("p_occupied", m.p_occupied) & make_nvp("p_free", m.p_free) &
      make_nvp("clamp_min", m.clamp_min) & make_nvp("clamp_max", m.clamp_max);
}
template <class A>
void serialize(A& a, excov::gen::Config& c, unsigned version) {
  a& make_nvp("name", c.name) & make_nvp("camera", c.camera) & make_nvp("camera_to_body", c.camera_to_body) &
      make_nvp("voxel_size", c.voxel_size) & make_nvp("lattice_spacing", c.lattice_spacing) &
      make_nvp("yaws", c.yaws) & make_nvp("body", c.body) & make_nvp("motion", c.motion) &
      make_nvp("theta_max_deg", c.theta_max_deg) & make_nvp("min_face_pixels", c.min_face_pixels);
  if (version >= 1) a& make_nvp("sensor_model", c.sensor);  // files written before it keep reading
  // c.planner is left out on purpose: planner settings are not table geometry.
}
template <class A>
void serialize(A& a, excov::gen::Provenance& p, unsigned) {
  a& make_nvp("generator_version", p.generator_version) & make_nvp("config", p.config);
}
}  // namespace boost::serialization
// Version 1 adds the sensor model.
BOOST_CLASS_VERSION(excov::gen::Config, 1)

namespace excov::gen {

namespace {
// No archive header: Boost writes its own library version there, which would
// make the provenance bytes (and so the file) depend on the Boost release.
constexpr unsigned kArchiveFlags = boost::archive::no_header;

std::string num(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}
template <class V>
std::string list(const V& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v[i]);
  return s + "]";
}
}  // namespace

template <class T>
std::string xml_archive(const char* root, T value) {
  std::ostringstream os;
  {
    boost::archive::xml_oarchive oa(os, kArchiveFlags);
    oa << boost::serialization::make_nvp(root, value);
  }  // the archive closes its root element on destruction
  return os.str();
}

std::string config_archive(const Config& c) { return xml_archive("config", c); }
std::string provenance_archive(const Provenance& p) { return xml_archive("provenance", p); }

Provenance read_provenance(const std::string& xml) {
  Provenance p;
  try {
    std::istringstream is(xml);
    boost::archive::xml_iarchive ia(is, kArchiveFlags);
    ia >> boost::serialization::make_nvp("provenance", p);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("provenance section is not a readable config archive: ") + e.what());
  }
  return p;
}

std::uint64_t config_signature(const Config& c) { return format::fnv1a64(config_to_yaml(c)); }

std::string config_to_yaml(const Config& c) {
  // No planner section: tuning the planner must not change the signature
  // (the table's bytes, a bound cache's key).
  std::ostringstream y;
  y << "name: " << (c.name.empty() ? "\"\"" : c.name) << "\n";
  y << "camera:\n  width: " << c.camera.width << "\n  height: " << c.camera.height << "\n  fx: " << num(c.camera.fx)
    << "\n  fy: " << num(c.camera.fy) << "\n  cx: " << num(c.camera.cx) << "\n  cy: " << num(c.camera.cy) << "\n";
  if (!c.camera.distortion.empty()) y << "  distortion: " << list(c.camera.distortion) << "\n";
  y << "  depth_range: [" << num(c.camera.depth_near) << ", " << num(c.camera.depth_far) << "]\n";
  y << "  coverage_range: " << num(c.camera.coverage_far) << "\n";
  y << "camera_to_body:\n  translation: " << list(c.camera_to_body.translation)
    << "\n  rotation_rpy_deg: " << list(c.camera_to_body.rotation_rpy_deg) << "\n";
  y << "voxel_size: " << num(c.voxel_size) << "\nlattice_spacing: " << num(c.lattice_spacing) << "\n";
  if (c.yaws.count > 0) y << "yaws:\n  count: " << c.yaws.count << "\n";
  else y << "yaws:\n  angles_deg: " << list(c.yaws.angles_deg) << "\n";
  if (c.body.shape == BodyShape::kCylinder)
    y << "body:\n  shape: cylinder\n  radius: " << num(c.body.radius) << "\n  height: " << num(c.body.height) << "\n";
  else
    y << "body:\n  shape: box\n  size: " << list(c.body.box_size) << "\n";
  y << "motion:\n  speed: " << num(c.motion.speed) << "\n  yaw_rate_deg: " << num(c.motion.yaw_rate_deg)
    << "\n  vertical_moves: " << (c.motion.vertical_moves ? "true" : "false") << "\n  max_step: " << c.motion.max_step << "\n";
  y << "coverage:\n  theta_max_deg: " << num(c.theta_max_deg) << "\n  min_pixels: " << c.min_face_pixels << "\n";
  y << "sensor_model:\n  sigma: " << num(c.sensor.sigma) << "\n  p_occupied: " << num(c.sensor.p_occupied)
    << "\n  p_free: " << num(c.sensor.p_free) << "\n  clamp: [" << num(c.sensor.clamp_min) << ", " << num(c.sensor.clamp_max) << "]\n";
  return y.str();
}

}  // namespace excov::gen
