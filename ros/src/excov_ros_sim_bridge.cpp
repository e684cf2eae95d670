// excov_ros_sim_bridge: the simulator as a robot for excov_ros (docs/ros.md).
// It flies the MAV of the procedural two rooms: renders depth at the MAV's
// lattice state, publishes it (32FC1) with camera_info and odometry (the
// state's voxel centre and yaw), and on each setpoint of the node moves the
// MAV to the state the setpoint names and renders again, until the node's
// status says done or the step limit. Prints a line per state flown (its
// position, yaw and the faces seen so far) and one summary line.
//
//   excov_ros_sim_bridge --config FILE [--steps N] [--pixel-step K]
//                        [--bad-input] [--millimetres] [--tf] [--timeout S]
//                        [--record FILE.bag]
//   excov_ros_sim_bridge --config FILE --print-volume    (no ROS: the world's box, metres)
//
// --bad-input first sends what the node must refuse, each once: a
// camera_info of another size, an odometry of NaNs and a mono8 image.
// --millimetres sends 16UC1 millimetres instead of 32FC1 metres (no return
// and no information both 0 there, as REP 118 has it).
// --tf also publishes the poses on TF (REP 105): map -> base_link each
// frame, base_link -> camera_optical_frame (the config's mount) static,
// for a node with ~use_tf; the odometry is still sent.
// --record writes everything it publishes to the node (camera_info, odom,
// depth, and /tf, /tf_static with --tf) to a bag as it publishes it, for a
// node's ~bag replay.
// C++17 like the node; the simulator is reached through sim_world.hpp.
#include <ros/ros.h>

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/image_encodings.h>
#include <std_msgs/String.h>
#include <tf2/LinearMath/Matrix3x3.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "explorer_bridge.hpp"
#include "sim_world.hpp"

namespace {

struct Args {
  std::string config, record;
  long steps = 400;
  int pixel_step = 2;
  bool bad_input = false, millimetres = false, print_volume = false, tf = false;
  double timeout = 20;
};

bool parse(int argc, char** argv, Args* a) {
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    const bool has = i + 1 < argc;
    if (k == "--config" && has) a->config = argv[++i];
    else if (k == "--steps" && has) a->steps = std::atol(argv[++i]);
    else if (k == "--pixel-step" && has) a->pixel_step = std::atoi(argv[++i]);
    else if (k == "--timeout" && has) a->timeout = std::atof(argv[++i]);
    else if (k == "--record" && has) a->record = argv[++i];
    else if (k == "--bad-input") a->bad_input = true;
    else if (k == "--millimetres") a->millimetres = true;
    else if (k == "--tf") a->tf = true;
    else if (k == "--print-volume") a->print_volume = true;
    else if (k.rfind("__", 0) == 0 || k.find(":=") != std::string::npos) continue;  // ROS remappings
    else {
      std::fprintf(stderr, "excov_ros_sim_bridge: unknown option '%s'\n", k.c_str());
      return false;
    }
  }
  if (a->config.empty() || a->steps < 1 || a->pixel_step < 1 || !(a->timeout > 0)) {
    std::fprintf(stderr, "usage: excov_ros_sim_bridge --config FILE [--steps N>=1] [--pixel-step K>=1] [--bad-input] [--millimetres] "
                         "[--tf] [--timeout S] [--record FILE.bag] | --config FILE --print-volume\n");
    return false;
  }
  return true;
}

geometry_msgs::Quaternion yaw_quaternion(double yaw) {
  geometry_msgs::Quaternion q;
  q.z = std::sin(yaw / 2);
  q.w = std::cos(yaw / 2);
  return q;
}

double yaw_of(const geometry_msgs::Quaternion& q) {
  return std::atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z));
}

// The camera's optical frame in the body, as the node's default mount (the
// same function) builds it from the config's numbers.
geometry_msgs::TransformStamped mount_transform(const excov_ros::SimWorld& w, const ros::Time& stamp) {
  const auto m = excov_ros::camera_to_body(w.mount_xyz(), w.mount_rpy_deg());
  tf2::Quaternion q;
  tf2::Matrix3x3(m.R[0], m.R[1], m.R[2], m.R[3], m.R[4], m.R[5], m.R[6], m.R[7], m.R[8]).getRotation(q);
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = "base_link";
  t.child_frame_id = "camera_optical_frame";
  t.transform.translation.x = m.t[0];
  t.transform.translation.y = m.t[1];
  t.transform.translation.z = m.t[2];
  t.transform.rotation.x = q.x();
  t.transform.rotation.y = q.y();
  t.transform.rotation.z = q.z();
  t.transform.rotation.w = q.w();
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  // ros::init strips its own arguments; parse after it, except for --print-volume.
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--print-volume") == 0) {
      if (!parse(argc, argv, &a)) return 2;
      try {
        const excov_ros::SimWorld w(a.config, 1);
        const auto v = w.volume_m();
        std::printf("%g %g %g %g %g %g\n", v[0], v[1], v[2], v[3], v[4], v[5]);
        return 0;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "excov_ros_sim_bridge: %s\n", e.what());
        return 2;
      }
    }
  ros::init(argc, argv, "excov_ros_sim_bridge");
  if (!parse(argc, argv, &a)) return 2;
  std::unique_ptr<excov_ros::SimWorld> world;
  try {
    world = std::make_unique<excov_ros::SimWorld>(a.config, a.pixel_step);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "excov_ros_sim_bridge: %s\n", e.what());
    return 2;
  }
  // What the node is sent, in the order it is sent: each message's bag time
  // is the wall clock, made strictly increasing (a replay reads by time).
  rosbag::Bag bag;
  ros::Time last_recorded;
  if (!a.record.empty()) {
    try {
      bag.open(a.record, rosbag::bagmode::Write);
      bag.setCompression(rosbag::compression::LZ4);  // every other pixel of the frames is 0
    } catch (const rosbag::BagException& e) {
      std::fprintf(stderr, "excov_ros_sim_bridge: cannot write the bag %s: %s\n", a.record.c_str(), e.what());
      return 2;
    }
  }
  const auto record = [&](const std::string& topic, const auto& msg) {
    if (!bag.isOpen()) return;
    ros::Time t = ros::Time::now();
    if (t <= last_recorded) t = last_recorded + ros::Duration(0, 1);
    last_recorded = t;
    bag.write(topic, t, msg);
  };
  ros::NodeHandle nh;
  auto depth_pub = nh.advertise<sensor_msgs::Image>("depth", 2);
  auto info_pub = nh.advertise<sensor_msgs::CameraInfo>("camera_info", 1, true);
  auto odom_pub = nh.advertise<nav_msgs::Odometry>("odom", 10);
  // /tf by hand rather than a TransformBroadcaster: the wait below needs its subscriber count.
  ros::Publisher tf_pub;
  std::unique_ptr<tf2_ros::StaticTransformBroadcaster> static_tf;
  if (a.tf) {
    tf_pub = nh.advertise<tf2_msgs::TFMessage>("/tf", 10);
    static_tf = std::make_unique<tf2_ros::StaticTransformBroadcaster>();
  }

  // The reply to the frame of stamp `sent`: its setpoint, or a done status.
  ros::Time sent;
  bool got_setpoint = false, done = false;
  geometry_msgs::PoseStamped setpoint;
  std::string last_status;
  std::size_t statuses = 0;
  double frame_ms = 0, plan_ms = 0;  // sums over the statuses
  const auto number = [](const std::string& js, const char* key) {
    const auto at = js.find(key);
    return at == std::string::npos ? 0.0 : std::atof(js.c_str() + at + std::strlen(key));
  };
  auto sp_sub = nh.subscribe<geometry_msgs::PoseStamped>("setpoint", 10, [&](const geometry_msgs::PoseStamped::ConstPtr& m) {
    if (m->header.stamp == sent) got_setpoint = true, setpoint = *m;
  });
  auto st_sub = nh.subscribe<std_msgs::String>("status", 10, [&](const std_msgs::String::ConstPtr& m) {
    last_status = m->data;
    ++statuses;
    frame_ms += number(m->data, "\"frame_ms\": ");
    plan_ms += number(m->data, "\"plan_ms\": ");
    if (m->data.find("\"status\": \"done\"") != std::string::npos) done = true;
  });

  // A fresh publisher's first messages are lost until the subscriber is connected.
  const ros::WallTime t0 = ros::WallTime::now();
  // With --tf the node (~use_tf) reads no odometry: /tf's subscriber instead.
  while (ros::ok() && (depth_pub.getNumSubscribers() == 0 || (a.tf ? tf_pub : odom_pub).getNumSubscribers() == 0 ||
                       info_pub.getNumSubscribers() == 0 || sp_sub.getNumPublishers() == 0 ||
                       st_sub.getNumPublishers() == 0)) {
    if ((ros::WallTime::now() - t0).toSec() > a.timeout) {
      std::fprintf(stderr, "excov_ros_sim_bridge: no excov_ros node connected within %.0f s\n", a.timeout);
      return 1;
    }
    ros::WallDuration(0.05).sleep();
    ros::spinOnce();
  }

  sensor_msgs::CameraInfo info;
  info.header.frame_id = "camera_optical_frame";
  info.width = static_cast<unsigned>(world->width());
  info.height = static_cast<unsigned>(world->height());
  const auto k = world->intrinsics();
  info.distortion_model = "plumb_bob";
  info.D = {0, 0, 0, 0, 0};
  info.K = {k[0], 0, k[2], 0, k[1], k[3], 0, 0, 1};
  info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  info.P = {k[0], 0, k[2], 0, 0, k[1], k[3], 0, 0, 0, 1, 0};
  info.header.stamp = ros::Time::now();
  if (a.bad_input) {
    auto half = info;
    half.width /= 2;
    half.height /= 2;
    info_pub.publish(half);
    record(info_pub.getTopic(), half);
    nav_msgs::Odometry nan;
    nan.header.stamp = ros::Time::now();
    nan.header.frame_id = "map";
    nan.pose.pose.position.x = std::nan("");
    nan.pose.pose.orientation.w = 1;
    odom_pub.publish(nan);
    record(odom_pub.getTopic(), nan);
    ros::WallDuration(0.2).sleep();
  }
  info_pub.publish(info);
  record(info_pub.getTopic(), info);
  if (a.tf) {
    const auto mount = mount_transform(*world, info.header.stamp);
    static_tf->sendTransform(mount);
    tf2_msgs::TFMessage m;
    m.transforms.push_back(mount);
    record("/tf_static", m);
  }
  ros::WallDuration(0.2).sleep();  // the intrinsics first: the node starts its explorer on them

  auto image = [&](const ros::Time& stamp) {
    sensor_msgs::Image im;
    im.header.stamp = stamp;
    im.header.frame_id = "camera_optical_frame";
    im.width = info.width;
    im.height = info.height;
    return im;
  };
  if (a.bad_input) {
    auto im = image(ros::Time::now());
    im.encoding = sensor_msgs::image_encodings::MONO8;
    im.step = im.width;
    im.data.assign(static_cast<std::size_t>(im.step) * im.height, 0);
    depth_pub.publish(im);
    record(depth_pub.getTopic(), im);
  }

  long steps = 0;
  int retries = 0;
  bool failed = false;
  std::vector<float> depth;
  const auto render = [&] {
    depth = world->render();
    const auto p = world->pose();
    std::printf("state %ld: %.4f %.4f %.4f %.4f, faces %zu\n", steps, p.body[0], p.body[1], p.body[2], p.yaw,
                world->faces_observed());
  };
  render();
  while (ros::ok() && !done && steps < a.steps) {
    const auto pose = world->pose();
    sent = ros::Time::now();
    got_setpoint = false;
    nav_msgs::Odometry odom;
    odom.header.stamp = sent;
    odom.header.frame_id = "map";
    odom.child_frame_id = "base_link";
    odom.pose.pose.position.x = pose.body[0];
    odom.pose.pose.position.y = pose.body[1];
    odom.pose.pose.position.z = pose.body[2];
    odom.pose.pose.orientation = yaw_quaternion(pose.yaw);
    odom_pub.publish(odom);
    record(odom_pub.getTopic(), odom);
    if (a.tf) {
      tf2_msgs::TFMessage tfm;
      geometry_msgs::TransformStamped t;
      t.header = odom.header;
      t.child_frame_id = odom.child_frame_id;
      t.transform.translation.x = pose.body[0];
      t.transform.translation.y = pose.body[1];
      t.transform.translation.z = pose.body[2];
      t.transform.rotation = odom.pose.pose.orientation;
      tfm.transforms.push_back(t);
      tf_pub.publish(tfm);
      record(tf_pub.getTopic(), tfm);
    }
    auto im = image(sent);
    if (a.millimetres) {
      im.encoding = sensor_msgs::image_encodings::TYPE_16UC1;
      im.step = im.width * 2;
      std::vector<std::uint16_t> mm(depth.size());
      for (std::size_t i = 0; i < depth.size(); ++i)
        mm[i] = std::isfinite(depth[i]) && depth[i] > 0 && depth[i] < 65.535f
                    ? static_cast<std::uint16_t>(std::lround(depth[i] * 1000))
                    : 0;
      im.data.resize(mm.size() * 2);
      std::memcpy(im.data.data(), mm.data(), im.data.size());
    } else {
      im.encoding = sensor_msgs::image_encodings::TYPE_32FC1;
      im.step = im.width * 4;
      im.data.resize(depth.size() * 4);
      std::memcpy(im.data.data(), depth.data(), im.data.size());
    }
    depth_pub.publish(im);
    record(depth_pub.getTopic(), im);

    const ros::WallTime t = ros::WallTime::now();
    while (ros::ok() && !got_setpoint && !done && (ros::WallTime::now() - t).toSec() < a.timeout) {
      ros::WallDuration(0.001).sleep();
      ros::spinOnce();
    }
    if (done) break;
    if (!got_setpoint) {
      std::fprintf(stderr, "excov_ros_sim_bridge: no setpoint within %.0f s of step %ld (last status: %s)\n", a.timeout,
                   steps, last_status.c_str());
      if (++retries >= 3) {
        failed = true;
        break;
      }
      continue;  // the same frame again, stamped anew
    }
    retries = 0;
    const auto& p = setpoint.pose.position;
    if (!world->move_to(p.x, p.y, p.z, yaw_of(setpoint.pose.orientation))) {
      std::fprintf(stderr, "excov_ros_sim_bridge: setpoint %.3f %.3f %.3f is outside the world or in a wall\n", p.x, p.y,
                   p.z);
      failed = true;
      break;
    }
    ++steps;
    render();
  }
  // Let the last reply's status arrive.
  for (int i = 0; i < 50 && ros::ok() && !done; ++i) {
    ros::WallDuration(0.01).sleep();
    ros::spinOnce();
  }
  if (bag.isOpen()) bag.close();
  const double n = statuses ? static_cast<double>(statuses) : 1.0;
  std::printf("excov_ros_sim_bridge: steps %ld, done %s, faces observed %zu of %zu (%.1f %%), %zu statuses, node mean "
              "add_frame %.1f ms, plan %.1f ms; last status %s\n",
              steps, done ? "yes" : "no", world->faces_observed(), world->faces_exposed(),
              world->faces_exposed() ? 100.0 * world->faces_observed() / world->faces_exposed() : 0.0, statuses,
              frame_ms / n, plan_ms / n, last_status.c_str());
  return failed ? 1 : 0;
}
