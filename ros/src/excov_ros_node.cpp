// excov_ros: the ROS 1 node that drives excov's OnboardExplorer (docs/ros.md).
// Depth images, the camera's intrinsics and the body's odometry in; the
// planned path, the next setpoint, the timed trajectory, a status line and
// markers out. All the ROS code is here: a ROS 2 port replaces this file
// and keeps explorer_bridge.hpp. C++17 (Debian 12's ROS headers are not
// C++20 clean); excov is reached through explorer_bridge.hpp alone.
#include <ros/ros.h>

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Transform.h>
#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/image_encodings.h>
#include <std_msgs/String.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <trajectory_msgs/MultiDOFJointTrajectory.h>
#include <visualization_msgs/MarkerArray.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <deque>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "explorer_bridge.hpp"
#include "json_string.hpp"

namespace {

geometry_msgs::Quaternion yaw_quaternion(double yaw) {
  geometry_msgs::Quaternion q;
  q.z = std::sin(yaw / 2);
  q.w = std::cos(yaw / 2);
  return q;
}

geometry_msgs::Pose pose_of(const excov_ros::Setpoint& s) {
  geometry_msgs::Pose p;
  p.position.x = s.x;
  p.position.y = s.y;
  p.position.z = s.z;
  p.orientation = yaw_quaternion(s.yaw);
  return p;
}

// A pose (odometry's or TF's) the node can use: finite, a non-zero quaternion.
template <class P, class Q>
bool finite(const P& p, const Q& q) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(q.x) && std::isfinite(q.y) &&
         std::isfinite(q.z) && std::isfinite(q.w) && q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w > 1e-6;
}

// This thread's CPU time, ms: the node's own cost, not the machine's load.
double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

template <class P, class Q>
excov_ros::Transform transform_of(const P& p, const Q& q) {
  return excov_ros::body_pose({p.x, p.y, p.z}, {q.x, q.y, q.z, q.w});
}

class Node {
 public:
  explicit Node(ros::NodeHandle& pnh) : pnh_(pnh) {}

  // False (and the reason logged) when it cannot run. `live`: subscribe to
  // the topics; otherwise the messages come from replay().
  bool init(ros::NodeHandle& nh, bool live) {
    std::string table;
    if (!pnh_.getParam("table", table) || table.empty()) {
      ROS_FATAL("excov_ros: parameter ~table (the table file) is not set");
      return false;
    }
    std::string error;
    explorer_ = excov_ros::Explorer::open(table, &error);
    if (!explorer_) {
      ROS_FATAL("excov_ros: the table does not verify: %s", error.c_str());
      return false;
    }
    pnh_.param<std::string>("planner", settings_.planner, "coverage");
    pnh_.param<std::string>("frame_id", frame_id_, "map");
    pnh_.param("max_odom_age", max_odom_age_, 0.2);
    pnh_.param("use_tf", use_tf_, false);
    pnh_.param<std::string>("body_frame", body_frame_, "base_link");
    pnh_.param("tf_timeout", tf_timeout_, 0.1);
    pnh_.param("p_occupied", settings_.p_occupied, settings_.p_occupied);
    pnh_.param("p_free", settings_.p_free, settings_.p_free);
    pnh_.param("clamp_min", settings_.clamp_min, settings_.clamp_min);
    pnh_.param("clamp_max", settings_.clamp_max, settings_.clamp_max);
    pnh_.param("max_range", settings_.max_range, 0.0);
    int seed = 1;
    pnh_.param("seed", seed, 1);
    settings_.seed = static_cast<unsigned>(seed);
    std::vector<double> volume, xyz{0.1, 0, 0}, rpy{0, 0, 0};
    if (!numbers("volume", 6, &volume) || volume.empty()) {
      ROS_FATAL("excov_ros: parameter ~volume must be 6 numbers, metres: xmin ymin zmin xmax ymax zmax");
      return false;
    }
    for (int i = 0; i < 6; ++i) settings_.volume_m[i] = volume[i];
    if (!numbers("camera_to_body_xyz", 3, &xyz) || !numbers("camera_to_body_rpy_deg", 3, &rpy)) {
      ROS_FATAL("excov_ros: ~camera_to_body_xyz and ~camera_to_body_rpy_deg must be 3 numbers each");
      return false;
    }
    camera_to_body_ = excov_ros::camera_to_body({xyz[0], xyz[1], xyz[2]}, {rpy[0], rpy[1], rpy[2]});
    ROS_INFO("excov_ros: table %s (%d x %d images, %.3f m voxels), planner %s, frame %s, poses from %s", table.c_str(),
             explorer_->image_width(), explorer_->image_height(), explorer_->voxel_size_m(), settings_.planner.c_str(),
             frame_id_.c_str(), use_tf_ ? ("TF " + frame_id_ + " -> " + body_frame_).c_str() : "odom");
    if (use_tf_) {
      tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
      // Its own spinner thread fills the buffer while a depth callback waits
      // in a lookup. A replay fills it from the bag, in order: no waiting.
      if (live) tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_);
      else tf_timeout_ = 0;
    }

    path_pub_ = pnh_.advertise<nav_msgs::Path>("path", 1, true);
    setpoint_pub_ = pnh_.advertise<geometry_msgs::PoseStamped>("setpoint", 1, true);
    trajectory_pub_ = pnh_.advertise<trajectory_msgs::MultiDOFJointTrajectory>("trajectory", 1, true);
    status_pub_ = pnh_.advertise<std_msgs::String>("status", 10, true);
    markers_pub_ = pnh_.advertise<visualization_msgs::MarkerArray>("markers", 1, true);
    if (!live) return true;
    depth_sub_ = nh.subscribe("depth", 2, &Node::on_depth, this);
    info_sub_ = nh.subscribe("camera_info", 2, &Node::on_info, this);
    if (!use_tf_) odom_sub_ = nh.subscribe("odom", 50, &Node::on_odom, this);
    return true;
  }

  // The bag's messages on the topics the node would subscribe to (and /tf,
  // /tf_static with ~use_tf), in time order, through the live callbacks;
  // then the final status on stdout. 0, or 1 for a bag rosbag cannot read.
  int replay(ros::NodeHandle& nh, const std::string& file) {
    const std::string depth = nh.resolveName("depth"), info = nh.resolveName("camera_info"),
                      odom = nh.resolveName("odom");
    std::vector<std::string> topics{depth, info};
    if (use_tf_) topics.insert(topics.end(), {"/tf", "/tf_static"});
    else topics.push_back(odom);
    std::size_t read = 0;
    try {
      rosbag::Bag bag(file, rosbag::bagmode::Read);
      rosbag::View view(bag, rosbag::TopicQuery(topics));
      for (const rosbag::MessageInstance& m : view) {
        if (!ros::ok()) break;
        const std::string& t = m.getTopic();
        bool typed = false;
        if (t == depth) typed = deliver<sensor_msgs::Image>(m, &Node::on_depth);
        else if (t == info) typed = deliver<sensor_msgs::CameraInfo>(m, &Node::on_info);
        else if (t == odom) typed = deliver<nav_msgs::Odometry>(m, &Node::on_odom);
        else if (auto tf = m.instantiate<tf2_msgs::TFMessage>()) {
          typed = true;
          for (const auto& x : tf->transforms) tf_buffer_->setTransform(x, "bag", t == "/tf_static");
        }
        if (!typed)
          once("bag-type-" + t, "bag: " + t + " holds " + m.getDataType() + " messages, not the expected type: skipped");
        ++read;
      }
    } catch (const std::exception& e) {  // rosbag's exceptions, and a message that does not deserialise
      ROS_FATAL("excov_ros: cannot read the bag %s: %s", file.c_str(), e.what());
      return 1;
    }
    try_pending(true);  // the last frame, if no odometry came after it
    std::string names;
    for (const auto& t : topics) names += (names.empty() ? "" : ", ") + t;
    ROS_INFO("excov_ros: bag %s: %zu messages on %s replayed", file.c_str(), read, names.c_str());
    std::printf("excov_ros: bag %s: final status %s\n", file.c_str(),
                last_status_.empty() ? "none (no frame planned)" : last_status_.c_str());
    std::fflush(stdout);
    return 0;
  }

 private:
  // A parameter of `count` numbers: a list, or a string of numbers separated
  // by spaces or commas (what `_name:=...` on the command line gives).
  // Unset leaves `out` as it is; false for anything else.
  bool numbers(const std::string& name, std::size_t count, std::vector<double>* out) {
    XmlRpc::XmlRpcValue v;
    if (!pnh_.getParam(name, v)) return true;
    std::vector<double> r;
    if (v.getType() == XmlRpc::XmlRpcValue::TypeArray) {
      for (int i = 0; i < v.size(); ++i) {
        if (v[i].getType() == XmlRpc::XmlRpcValue::TypeDouble) r.push_back(static_cast<double>(v[i]));
        else if (v[i].getType() == XmlRpc::XmlRpcValue::TypeInt) r.push_back(static_cast<int>(v[i]));
        else return false;
      }
    } else if (v.getType() == XmlRpc::XmlRpcValue::TypeString) {
      std::string text = static_cast<std::string>(v);
      for (char& c : text)
        if (c == ',' || c == '[' || c == ']') c = ' ';
      std::istringstream in(text);
      double d;
      while (in >> d) r.push_back(d);
      if (!in.eof()) return false;
    } else {
      return false;
    }
    if (r.size() != count) return false;
    *out = r;
    return true;
  }

  // A bag message to the callback its topic's subscriber has; false when it is not of that type.
  template <class M>
  bool deliver(const rosbag::MessageInstance& m, void (Node::*callback)(const typename M::ConstPtr&)) {
    const auto p = m.instantiate<M>();
    if (p) (this->*callback)(p);
    return p != nullptr;
  }

  // Each distinct complaint once: a bad stream would flood the log.
  void once(const std::string& key, const std::string& text) {
    if (logged_.insert(key).second) ROS_WARN("excov_ros: %s", text.c_str());
  }

  void on_info(const sensor_msgs::CameraInfo::ConstPtr& m) {
    const int w = static_cast<int>(m->width), h = static_cast<int>(m->height);
    if (w != explorer_->image_width() || h != explorer_->image_height()) {
      camera_ok_ = false;
      once("info-size", "camera_info is " + std::to_string(w) + " x " + std::to_string(h) + ", the table's images " +
                            std::to_string(explorer_->image_width()) + " x " + std::to_string(explorer_->image_height()) +
                            ": depth frames are ignored");
      return;
    }
    camera_ok_ = true;
    if (explorer_->started()) return;
    settings_.width = w;
    settings_.height = h;
    settings_.fx = m->K[0];
    settings_.fy = m->K[4];
    settings_.cx = m->K[2];
    settings_.cy = m->K[5];
    settings_.distortion_model = m->distortion_model;
    settings_.D = m->D;
    std::string error;
    if (!explorer_->start(settings_, &error)) {
      once("start", "cannot start the explorer: " + error);
      return;
    }
    ROS_INFO("excov_ros: started (fx %.1f fy %.1f cx %.1f cy %.1f, %s)", settings_.fx, settings_.fy, settings_.cx,
             settings_.cy,
             excov_ros::distorted(settings_) ? ("undistorted " + settings_.distortion_model + " rays").c_str()
                                              : "pinhole rays");
  }

  // The CPU time of one depth or odometry callback less the explorer's
  // calls inside it, added to the node's own overhead when it ends.
  struct CallbackClock {
    explicit CallbackClock(Node& n) : node(n), t0(thread_cpu_ms()), explorer0(n.explorer_cpu_ms_) {}
    ~CallbackClock() { node.node_cpu_ms_ += (thread_cpu_ms() - t0) - (node.explorer_cpu_ms_ - explorer0); }
    CallbackClock(const CallbackClock&) = delete;
    CallbackClock& operator=(const CallbackClock&) = delete;
    Node& node;
    double t0, explorer0;
  };

  void on_odom(const nav_msgs::Odometry::ConstPtr& m) {
    const CallbackClock clock(*this);
    if (!finite(m->pose.pose.position, m->pose.pose.orientation)) {
      once("odom-nan", "an odometry pose that is not finite (or a zero quaternion): ignored");
      return;
    }
    odoms_.push_back(m);
    while (odoms_.size() > 200) odoms_.pop_front();
    try_pending();
  }

  void on_depth(const sensor_msgs::Image::ConstPtr& m) {
    const CallbackClock clock(*this);
    if (!camera_ok_ || !explorer_->started()) {
      once("no-camera", "depth before a camera_info of the table's size: frames are ignored until one arrives");
      return;
    }
    if (m->encoding != sensor_msgs::image_encodings::TYPE_32FC1 &&
        m->encoding != sensor_msgs::image_encodings::TYPE_16UC1) {
      once("enc-" + m->encoding, "refusing depth encoding '" + m->encoding + "' (expected 32FC1 metres or 16UC1 millimetres)");
      return;
    }
    if (m->is_bigendian) {
      once("big-endian", "refusing a big-endian depth image");
      return;
    }
    if (use_tf_) {
      excov_ros::Transform body, mount;
      double yaw = 0;
      if (lookup(frame_id_, body_frame_, m->header.stamp, "tf-body", &body, &yaw) &&
          lookup(body_frame_, m->header.frame_id, m->header.stamp, "tf-camera", &mount, nullptr))
        process(*m, body, yaw, mount);
      return;
    }
    if (pending_) try_pending(true);  // no odometry after it came: the nearest before will do
    pending_ = m;
    try_pending();
  }

  // The pending frame waits for an odometry at or after its stamp (the two
  // topics race), then goes with the odometry nearest in time; `now` takes
  // the nearest there is (a newer frame has come).
  void try_pending(bool now = false) {
    if (!pending_) return;
    if (!now && (odoms_.empty() || odoms_.back()->header.stamp < pending_->header.stamp)) return;
    auto frame = pending_;
    pending_.reset();
    nav_msgs::Odometry::ConstPtr best;
    double best_dt = 1e18;
    for (const auto& o : odoms_) {
      const double dt = std::abs((o->header.stamp - frame->header.stamp).toSec());
      if (dt < best_dt) best_dt = dt, best = o;
    }
    if (!best || best_dt > max_odom_age_) {
      once("odom-old", "no odometry within ~max_odom_age (" + std::to_string(max_odom_age_) +
                           " s) of a depth frame: frames skipped until there is");
      return;
    }
    const auto& q = best->pose.pose.orientation;
    process(*frame, transform_of(best->pose.pose.position, q), excov_ros::yaw_of({q.x, q.y, q.z, q.w}), camera_to_body_);
  }

  // `target` <- `source` at `stamp` from TF (the transform that maps source
  // coordinates into target's), and its yaw when asked; false, logged once
  // per kind, when TF has none or it is not finite.
  bool lookup(const std::string& target, const std::string& source, const ros::Time& stamp, const std::string& kind,
              excov_ros::Transform* out, double* yaw) {
    geometry_msgs::TransformStamped ts;
    try {
      ts = tf_buffer_->lookupTransform(target, source, stamp, ros::Duration(tf_timeout_));
    } catch (const tf2::TransformException& e) {
      once(kind, "no TF from '" + target + "' to '" + source + "' at a depth frame's stamp (" + e.what() +
                     "): frames skipped until there is");
      return false;
    }
    const auto& t = ts.transform.translation;
    const auto& q = ts.transform.rotation;
    if (!finite(t, q)) {
      once(kind + "-nan", "a TF transform '" + target + "' -> '" + source + "' that is not finite (or a zero quaternion): frames skipped");
      return false;
    }
    *out = transform_of(t, q);
    if (yaw) *yaw = excov_ros::yaw_of({q.x, q.y, q.z, q.w});
    return true;
  }

  // One frame from the body's pose in the world and the camera's in the body.
  void process(const sensor_msgs::Image& img, const excov_ros::Transform& body, double yaw,
               const excov_ros::Transform& mount) {
    excov_ros::Image im;
    im.width = static_cast<int>(img.width);
    im.height = static_cast<int>(img.height);
    im.encoding = img.encoding == sensor_msgs::image_encodings::TYPE_32FC1 ? excov_ros::Encoding::kFloat32Metres
                                                                           : excov_ros::Encoding::kUint16Millimetres;
    im.step_bytes = img.step;
    const std::size_t bpp = im.encoding == excov_ros::Encoding::kFloat32Metres ? 4 : 2;
    if (img.step < img.width * bpp || img.data.size() < static_cast<std::size_t>(img.step) * img.height) {
      once("short", "a depth image whose data is shorter than its rows: skipped");
      return;
    }
    im.data = img.data.data();
    std::string error;
    double frame_ms = 0;
    const excov_ros::Transform camera = excov_ros::compose(body, mount);
    double t0 = thread_cpu_ms();
    const bool added = explorer_->add_frame(im, camera, &frame_ms, &error);
    explorer_cpu_ms_ += thread_cpu_ms() - t0;
    if (!added) {
      once("frame", "depth frame refused: " + error);
      return;
    }
    excov_ros::Plan plan;
    t0 = thread_cpu_ms();
    const bool planned = explorer_->plan(body.t[0], body.t[1], body.t[2], yaw, &plan, &error);
    explorer_cpu_ms_ += thread_cpu_ms() - t0;
    if (!planned) {
      once("plan", "no plan from this pose: " + error);
      return;
    }
    ++planned_;
    replans_ += plan.replanned;
    publish(img.header.stamp, plan, frame_ms);
  }

  void publish(const ros::Time& stamp, const excov_ros::Plan& plan, double frame_ms) {
    std_msgs::Header h;
    h.stamp = stamp;
    h.frame_id = frame_id_;
    nav_msgs::Path path;
    path.header = h;
    trajectory_msgs::MultiDOFJointTrajectory traj;
    traj.header = h;
    traj.joint_names.push_back("base_link");
    for (const auto& s : plan.path) {
      geometry_msgs::PoseStamped ps;
      ps.header = h;
      ps.pose = pose_of(s);
      path.poses.push_back(ps);
      trajectory_msgs::MultiDOFJointTrajectoryPoint pt;
      geometry_msgs::Transform tf;
      tf.translation.x = s.x;
      tf.translation.y = s.y;
      tf.translation.z = s.z;
      tf.rotation = yaw_quaternion(s.yaw);
      pt.transforms.push_back(tf);
      pt.time_from_start = ros::Duration(s.t_s);
      traj.points.push_back(pt);
    }
    path_pub_.publish(path);
    trajectory_pub_.publish(traj);
    const bool fly = plan.status != excov_ros::Status::kDone && plan.has_setpoint;
    if (fly) {
      geometry_msgs::PoseStamped sp;
      sp.header = h;
      sp.pose = pose_of(plan.setpoint);
      setpoint_pub_.publish(sp);
    }
    const char* st = plan.status == excov_ros::Status::kFlying    ? "flying"
                     : plan.status == excov_ros::Status::kWaiting ? "waiting"
                                                                  : "done";
    std::ostringstream js;
    js.precision(3);
    js << std::fixed << "{\"status\": \"" << st << "\", \"stop\": " << excov::tools::json_str(plan.stop)
       << ", \"frames\": " << explorer_->frames() << ", \"replans\": " << replans_ << ", \"plan_ms\": " << plan.plan_ms
       << ", \"frame_ms\": " << frame_ms << ", \"node_ms\": " << node_ms() << ", \"stamp\": " << stamp.toSec() << "}";
    std_msgs::String s;
    s.data = last_status_ = js.str();
    status_pub_.publish(s);
    if (plan.status == excov_ros::Status::kDone && !done_logged_) {
      done_logged_ = true;
      ROS_INFO("excov_ros: done after %zu frames, %zu replans: %s", explorer_->frames(), replans_, plan.stop.c_str());
    }
    publish_markers(h, plan, fly);
  }

  // A list marker (CUBE_LIST, POINTS, LINE_STRIP) of these points; DELETE
  // when there are none, so rviz drops the last list of that namespace.
  template <class Points>
  static visualization_msgs::Marker list_marker(const std_msgs::Header& h, const char* ns, int id, int type, double size,
                                                std::array<float, 4> rgba, const Points& points) {
    visualization_msgs::Marker m;
    m.header = h;
    m.ns = ns;
    m.id = id;
    m.type = type;
    m.action = points.empty() ? visualization_msgs::Marker::DELETE : visualization_msgs::Marker::ADD;
    m.pose.orientation.w = 1;
    m.scale.x = m.scale.y = m.scale.z = size;
    m.color.r = rgba[0], m.color.g = rgba[1], m.color.b = rgba[2], m.color.a = rgba[3];
    for (const auto& v : points) {
      geometry_msgs::Point p;
      p.x = v.x, p.y = v.y, p.z = v.z;
      m.points.push_back(p);
    }
    return m;
  }

  void publish_markers(const std_msgs::Header& h, const excov_ros::Plan& plan, bool fly) {
    visualization_msgs::MarkerArray arr;
    const ros::WallTime now = ros::WallTime::now();
    // The map's lists at most once a second, and only for a subscriber:
    // each is the whole volume's (or the whole last replan's) every time.
    if (markers_pub_.getNumSubscribers() > 0 && (now - last_map_marker_).toSec() >= 1.0) {
      last_map_marker_ = now;
      using M = visualization_msgs::Marker;
      const double v = explorer_->voxel_size_m();
      const auto map = explorer_->map_view();
      const auto replan = explorer_->replan_view();
      arr.markers.push_back(list_marker(h, "occupied", 0, M::CUBE_LIST, v, {0.3f, 0.5f, 0.9f, 1.0f}, map.occupied));
      arr.markers.push_back(list_marker(h, "faces_observed", 3, M::POINTS, v / 3, {0.1f, 0.9f, 0.2f, 1.0f}, map.faces_observed));
      arr.markers.push_back(
          list_marker(h, "faces_unobserved", 4, M::POINTS, v / 3, {0.9f, 0.1f, 0.1f, 1.0f}, map.faces_unobserved));
      arr.markers.push_back(list_marker(h, "frontier", 5, M::CUBE_LIST, v / 2, {1.0f, 0.9f, 0.1f, 0.8f}, replan.candidates));
      arr.markers.push_back(
          list_marker(h, "coverage_samples", 6, M::POINTS, v / 2, {0.8f, 0.3f, 0.9f, 1.0f}, replan.samples));
      arr.markers.push_back(list_marker(h, "path", 7, M::LINE_STRIP, v / 4, {1.0f, 1.0f, 1.0f, 1.0f}, plan.path));
    }
    visualization_msgs::Marker g;
    g.header = h;
    g.ns = "setpoint";
    g.id = 1;
    g.type = visualization_msgs::Marker::ARROW;
    g.action = fly ? visualization_msgs::Marker::ADD : visualization_msgs::Marker::DELETE;
    g.pose = pose_of(fly ? plan.setpoint : plan.at);
    g.scale.x = 0.3, g.scale.y = 0.05, g.scale.z = 0.05;
    g.color.r = 1.0f, g.color.g = 0.5f, g.color.a = 1.0f;
    arr.markers.push_back(g);
    if (!plan.path.empty()) {
      visualization_msgs::Marker e;
      e.header = h;
      e.ns = "goal";
      e.id = 2;
      e.type = visualization_msgs::Marker::SPHERE;
      e.action = visualization_msgs::Marker::ADD;
      e.pose = pose_of(plan.path.back());
      e.scale.x = e.scale.y = e.scale.z = 0.2;
      e.color.g = 0.9f, e.color.a = 0.8f;
      arr.markers.push_back(e);
    }
    markers_pub_.publish(arr);
  }

  // The node's own CPU time per planned frame, ms: its depth and odometry
  // callbacks less the explorer's add_frame and plan, over the frames
  // planned; the callback that publishes this is counted from the next.
  [[nodiscard]] double node_ms() const {
    return planned_ > 1 ? node_cpu_ms_ / static_cast<double>(planned_ - 1) : 0.0;
  }

  ros::NodeHandle pnh_;
  std::unique_ptr<excov_ros::Explorer> explorer_;
  double node_cpu_ms_ = 0, explorer_cpu_ms_ = 0;
  std::size_t planned_ = 0;
  excov_ros::Settings settings_;
  excov_ros::Transform camera_to_body_;
  std::string frame_id_, body_frame_;
  double max_odom_age_ = 0.2, tf_timeout_ = 0.1;
  bool use_tf_ = false, camera_ok_ = false, done_logged_ = false;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::size_t replans_ = 0;
  std::set<std::string> logged_;
  std::string last_status_;
  std::deque<nav_msgs::Odometry::ConstPtr> odoms_;
  sensor_msgs::Image::ConstPtr pending_;
  ros::WallTime last_map_marker_;
  ros::Publisher path_pub_, setpoint_pub_, trajectory_pub_, status_pub_, markers_pub_;
  ros::Subscriber depth_sub_, info_sub_, odom_sub_;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "excov_ros");
  ros::NodeHandle nh, pnh("~");
  // ~bag: replay a recorded run instead of subscribing (docs/ros.md, "Bags").
  std::string bag;
  pnh.param<std::string>("bag", bag, "");
  Node node(pnh);
  if (!node.init(nh, bag.empty())) return 1;
  if (!bag.empty()) return node.replay(nh, bag);
  ros::spin();
  return 0;
}
