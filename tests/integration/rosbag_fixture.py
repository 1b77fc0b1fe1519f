#!/usr/bin/python3
"""Test fixtures for MOTL's ROS1 bag module, written and read with Debian's Python rosbag (the
reference implementation): MOTL's C++ never touches this.

  rosbag_fixture.py describe BAG        JSON: per topic its type, md5 sum, message count; whether
                                        each connection's definition gives its md5 sum (genpy);
                                        every VelodyneScan packet's stamp and a digest of its bytes;
                                        every odometry pose
  rosbag_fixture.py write BAG [none|bz2|lz4]
                                        a bag written here: 3 VelodyneScans of synthetic packets
                                        5 nav_msgs/Odometry and 2 sensor_msgs/LaserScan (5 rays)
                                        on the paper's topics, its chunks
                                        compressed as ROS writes them
  rosbag_fixture.py write-wrong-type BAG  /velodyne_packets as std_msgs/String
"""
import hashlib
import json
import math
import sys

import genpy
import genpy.dynamic
import rosbag
from nav_msgs.msg import Odometry
from sensor_msgs.msg import LaserScan
from std_msgs.msg import String

VELODYNE_SCAN = """Header           header
VelodynePacket[] packets
================================================================================
MSG: std_msgs/Header
uint32 seq
time stamp
string frame_id
================================================================================
MSG: velodyne_msgs/VelodynePacket
time stamp
uint8[1206] data
"""


def velodyne_scan_class(definition=VELODYNE_SCAN):
    return genpy.dynamic.generate_dynamic("velodyne_msgs/VelodyneScan", definition)["velodyne_msgs/VelodyneScan"]


def describe(path):
    out = {"topics": {}, "packets": [], "odometry": [], "laser_scans": []}
    with rosbag.Bag(path) as bag:
        info = bag.get_type_and_topic_info()
        for topic, t in info.topics.items():
            out["topics"][topic] = {"type": t.msg_type, "messages": t.message_count}
        for conn in bag._connections.values():
            cls = genpy.dynamic.generate_dynamic(conn.datatype, conn.msg_def)[conn.datatype]
            out["topics"][conn.topic]["md5"] = conn.md5sum
            out["topics"][conn.topic]["definition_gives_md5"] = cls._md5sum == conn.md5sum
        for topic, msg, t in bag.read_messages():
            if msg._type == "velodyne_msgs/VelodyneScan":
                for p in msg.packets:
                    out["packets"].append([p.stamp.to_nsec(), hashlib.sha1(bytes(p.data)).hexdigest()])
            elif msg._type == "sensor_msgs/LaserScan":
                out["laser_scans"].append([msg.header.stamp.to_nsec(), msg.angle_min, msg.angle_increment,
                                           msg.time_increment, len(msg.ranges), len(msg.intensities)])
            elif msg._type == "nav_msgs/Odometry":
                q = msg.pose.pose.orientation
                yaw = math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))
                out["odometry"].append([msg.header.stamp.to_nsec(), msg.pose.pose.position.x,
                                        msg.pose.pose.position.y, yaw, msg.twist.twist.linear.x])
    print(json.dumps(out))


def write(path, compression="none"):
    Scan = velodyne_scan_class()
    Packet = genpy.dynamic.generate_dynamic("velodyne_msgs/VelodyneScan", VELODYNE_SCAN)["velodyne_msgs/VelodynePacket"]
    t0 = 1_700_000_000_000_000_000
    with rosbag.Bag(path, "w", compression=compression) as bag:
        for s in range(3):
            scan = Scan()
            scan.header.seq = s
            scan.header.frame_id = "velodyne"
            for i in range(4):
                p = Packet()
                n = s * 4 + i
                p.stamp = genpy.Time(nsecs=t0 + n * 1_327_000)
                p.data = bytes((n * 7 + k) % 256 for k in range(1206))
                scan.packets.append(p)
            scan.header.stamp = scan.packets[-1].stamp
            bag.write("/velodyne_packets", scan, scan.header.stamp)
        for k in range(5):
            o = Odometry()
            o.header.stamp = genpy.Time(nsecs=t0 + k * 2_000_000)  # within the packets' 15 ms
            o.header.frame_id = "odom"
            o.child_frame_id = "base_link"
            o.pose.pose.position.x = 0.5 * k
            o.pose.pose.position.y = -0.25 * k
            yaw = 0.1 * k
            o.pose.pose.orientation.z = math.sin(yaw / 2)
            o.pose.pose.orientation.w = math.cos(yaw / 2)
            o.twist.twist.linear.x = 0.3
            o.twist.twist.angular.z = 0.05
            bag.write("/odom", o, o.header.stamp)
        for k in range(2):
            scan = LaserScan()
            scan.header.seq = k
            scan.header.stamp = genpy.Time(nsecs=t0 + k * 5_000_000)
            scan.header.frame_id = "laser"
            scan.angle_min = -0.5
            scan.angle_increment = 0.25
            scan.angle_max = 0.5
            scan.time_increment = 1e-4
            scan.scan_time = 0.025
            scan.range_min = 0.1
            scan.range_max = 30.0
            scan.ranges = [1.0 + k, float("nan"), 0.05, 31.0, float("inf")]  # one valid, four not
            scan.intensities = [100.0, 0.0, 0.0, 0.0, 0.0]
            bag.write("/scan", scan, scan.header.stamp)


def write_wrong_type(path):
    with rosbag.Bag(path, "w") as bag:
        bag.write("/velodyne_packets", String(data="not a scan"), genpy.Time(secs=1_700_000_000))


if __name__ == "__main__":
    {"describe": describe, "write": write, "write-wrong-type": write_wrong_type}[sys.argv[1]](*sys.argv[2:])
