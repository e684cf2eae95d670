#!/usr/bin/env python3
"""Prints each marker namespace of a MarkerArray topic that arrives with
points (action ADD), once, as it first arrives; exits when all the
namespaces given have come.  Usage: marker_namespaces.py TOPIC NS..."""
import sys

import rospy
from visualization_msgs.msg import Marker, MarkerArray

topic, wanted = sys.argv[1], set(sys.argv[2:])
seen = set()


def on_markers(m):
    for k in m.markers:
        if k.action == Marker.ADD and k.points and k.ns not in seen:
            seen.add(k.ns)
            print(k.ns, flush=True)
    if wanted <= seen:
        rospy.signal_shutdown("all seen")


rospy.init_node("marker_namespaces", anonymous=True)
rospy.Subscriber(topic, MarkerArray, on_markers)
rospy.spin()
