#!/usr/bin/python3
"""Test fixtures for MOTL's ROS1 bag module, written and read with Debian's Python rosbag (the
reference implementation): MOTL's C++ never touches this.

  rosbag_fixture.py describe BAG        JSON: per topic its type, md5 sum, message count; whether
                                        each connection's definition gives its md5 sum (genpy);
                                        every VelodyneScan packet's stamp and a digest of its bytes;
                                        every odometry pose
  rosbag_fixture.py write BAG [none|bz2|lz4]
                                        a bag written here: 3 VelodyneScans of synthetic packets
                                        5 nav_msgs/Odometry, 2 sensor_msgs/LaserScan (5 rays) and
                                        3 depth sensor_msgs/Image (4x3: 16UC1 with row padding,
                                        16UC1 big-endian, 32FC1) with 2 CameraInfo on the paper's
                                        topics, tf_static with the VLP-16 (through a mast frame)
                                        and the camera's optical frame, its chunks compressed as
                                        ROS writes them
  rosbag_fixture.py write-tf-odometry BAG  the VLP-16 scans and laser scans of write, the base's
                                        pose as 5 odom -> base_link transforms on /tf, no /odom
  rosbag_fixture.py write-shuffled BAG  write's scans and laser scans, header stamps going back:
                                        the last VelodyneScan's 4 packets stamped before the
                                        first's, the second LaserScan before the first
  rosbag_fixture.py write-points BAG     the VLP-16 as sensor_msgs/PointCloud2 only: a cloud with
                                        x y z intensity (FLOAT32) ring (UINT16) time (FLOAT32)
                                        and a NaN and an origin point, and a big-endian FLOAT64
                                        x y z cloud without the other fields
  rosbag_fixture.py tracks BAG          JSON: per /people_tracker/pose_array message its stamp and
                                        positions, per marker_array message its markers (ns, id,
                                        type, action, x, y, text), both deserialized by genpy
  rosbag_fixture.py write-wrong-type BAG  /velodyne_packets as std_msgs/String
  rosbag_fixture.py write-bad-depth BAG rgb8|no-info|size
                                        the VLP-16 scans and one depth image that MOTL refuses:
                                        a colour image, no CameraInfo, a CameraInfo of another size
"""
import hashlib
import json
import math
import sys

import genpy
import genpy.dynamic
import rosbag
from nav_msgs.msg import Odometry
import struct

from sensor_msgs.msg import CameraInfo, Image, LaserScan, PointCloud2, PointField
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


TF_MESSAGE = """geometry_msgs/TransformStamped[] transforms
================================================================================
MSG: geometry_msgs/TransformStamped
Header header
string child_frame_id
Transform transform
================================================================================
MSG: std_msgs/Header
uint32 seq
time stamp
string frame_id
================================================================================
MSG: geometry_msgs/Transform
Vector3 translation
Quaternion rotation
================================================================================
MSG: geometry_msgs/Vector3
float64 x
float64 y
float64 z
================================================================================
MSG: geometry_msgs/Quaternion
float64 x
float64 y
float64 z
float64 w
"""


def quaternion(m):
    """The unit quaternion (x, y, z, w) of a proper rotation matrix (rows)."""
    w = math.sqrt(max(0.0, 1 + m[0][0] + m[1][1] + m[2][2])) / 2
    x = math.copysign(math.sqrt(max(0.0, 1 + m[0][0] - m[1][1] - m[2][2])) / 2, m[2][1] - m[1][2])
    y = math.copysign(math.sqrt(max(0.0, 1 - m[0][0] + m[1][1] - m[2][2])) / 2, m[0][2] - m[2][0])
    z = math.copysign(math.sqrt(max(0.0, 1 - m[0][0] - m[1][1] + m[2][2])) / 2, m[1][0] - m[0][1])
    return x, y, z, w


def write_tf_static(bag, stamp_ns):
    """base_link -> mast -> velodyne (0.1, 0, 0.85, yaw 90 deg) and base_link ->
    camera_depth_optical_frame of a camera body at (0.2, 0, 1.5) pitched 0.2 rad down."""
    Tf = genpy.dynamic.generate_dynamic("tf2_msgs/TFMessage", TF_MESSAGE)
    msg = Tf["tf2_msgs/TFMessage"]()
    c, s = math.cos(0.2), math.sin(0.2)
    pitch = [[c, 0, s], [0, 1, 0], [-s, 0, c]]
    body_optical = [[0, 0, 1], [-1, 0, 0], [0, -1, 0]]
    optical = [[sum(pitch[i][k] * body_optical[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
    for parent, child, xyz, q in [("base_link", "mast", (0.1, 0.0, 0.5), (0, 0, math.sin(math.pi / 4), math.cos(math.pi / 4))),
                                  ("mast", "velodyne", (0.0, 0.0, 0.35), (0, 0, 0, 1)),
                                  ("base_link", "camera_depth_optical_frame", (0.2, 0.0, 1.5), quaternion(optical))]:
        t = Tf["geometry_msgs/TransformStamped"]()
        t.header.stamp = genpy.Time(nsecs=stamp_ns)
        t.header.frame_id = parent
        t.child_frame_id = child
        t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = xyz
        t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z, t.transform.rotation.w = q
        msg.transforms.append(t)
    bag.write("/tf_static", msg, genpy.Time(nsecs=stamp_ns))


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
            elif msg._type == "tf2_msgs/TFMessage":
                for t in msg.transforms:
                    v, q = t.transform.translation, t.transform.rotation
                    out.setdefault("transforms", []).append([t.header.frame_id, t.child_frame_id, v.x, v.y, v.z,
                                                             q.x, q.y, q.z, q.w])
            elif msg._type == "sensor_msgs/Image":
                out.setdefault("images", []).append([msg.header.stamp.to_nsec(), msg.encoding, msg.width,
                                                     msg.height, hashlib.sha1(bytes(msg.data)).hexdigest()])
            elif msg._type == "nav_msgs/Odometry":
                q = msg.pose.pose.orientation
                yaw = math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))
                out["odometry"].append([msg.header.stamp.to_nsec(), msg.pose.pose.position.x,
                                        msg.pose.pose.position.y, yaw, msg.twist.twist.linear.x])
    print(json.dumps(out))


def write(path, compression="none", depth=True, odometry="odom", shuffled=False):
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
                # shuffled: the last scan's packets stamped before the first scan's
                p.stamp = genpy.Time(nsecs=t0 + (n if not (shuffled and s == 2) else i - 10) * 1_327_000)
                p.data = bytes((n * 7 + k) % 256 for k in range(1206))
                scan.packets.append(p)
            scan.header.stamp = scan.packets[-1].stamp
            # Recorded in order (the bag's time): shuffled stamps are the sender's.
            bag.write("/velodyne_packets", scan, genpy.Time(nsecs=t0 + (s * 4 + 3) * 1_327_000))
        Tf = genpy.dynamic.generate_dynamic("tf2_msgs/TFMessage", TF_MESSAGE)
        for k in range(5 if odometry == "tf" else 0):
            # The base's pose as tf: odom -> base_link, 2 ms apart.
            msg = Tf["tf2_msgs/TFMessage"]()
            t = Tf["geometry_msgs/TransformStamped"]()
            t.header.stamp = genpy.Time(nsecs=t0 + k * 2_000_000)
            t.header.frame_id = "odom"
            t.child_frame_id = "base_link"
            t.transform.translation.x = 0.002 * k
            t.transform.rotation.z = math.sin(0.001 * k / 2)
            t.transform.rotation.w = math.cos(0.001 * k / 2)
            msg.transforms.append(t)
            bag.write("/tf", msg, t.header.stamp)
        for k in range(5 if odometry == "odom" else 0):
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
            scan.header.stamp = genpy.Time(nsecs=t0 + (1 - k if shuffled else k) * 5_000_000)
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
            bag.write("/scan", scan, genpy.Time(nsecs=t0 + k * 5_000_000))
        if depth:
            write_depth(bag)
            write_tf_static(bag, t0)


T0 = 1_700_000_000_000_000_000


def camera_info(stamp_ns, fx, width=4, height=3):
    info = CameraInfo()
    info.header.stamp = genpy.Time(nsecs=stamp_ns)
    info.header.frame_id = "camera_depth_optical_frame"
    info.width, info.height = width, height
    info.distortion_model = "plumb_bob"
    info.D = [0.0] * 5
    info.K = [fx, 0.0, 1.5, 0.0, fx + 1.0, 1.25, 0.0, 0.0, 1.0]
    info.P = [fx, 0.0, 1.5, 0.0, 0.0, fx + 1.0, 1.25, 0.0, 0.0, 0.0, 1.0, 0.0]
    return info


def depth_image(stamp_ns, seq, encoding, big_endian=False, pad=0):
    """4x3 pixels; 16UC1 values 1000 * (v + 1) + u (mm); 32FC1 the values below (m)."""
    image = Image()
    image.header.seq = seq
    image.header.stamp = genpy.Time(nsecs=stamp_ns)
    image.header.frame_id = "camera_depth_optical_frame"
    image.width, image.height = 4, 3
    image.encoding = encoding
    image.is_bigendian = 1 if big_endian else 0
    order = ">" if big_endian else "<"
    if encoding == "32FC1":
        values = [1.5, float("nan"), float("inf"), -1.0, 70.0, 0.0, 0.0004, 2.0006, 3.25, 0.8, 65.535, 1.0]
        rows = [struct.pack(order + "4f", *values[4 * v:4 * v + 4]) for v in range(3)]
        image.step = 16
    else:
        rows = [struct.pack(order + "4H", *[1000 * (v + 1) + u for u in range(4)]) + b"\xee" * pad for v in range(3)]
        image.step = 8 + pad
    image.data = b"".join(rows)
    return image


def write_depth(bag):
    bag.write("/camera/depth/camera_info", camera_info(T0, 500.0), genpy.Time(nsecs=T0))
    bag.write("/camera/depth/camera_info", camera_info(T0 + 40_000_000, 510.0), genpy.Time(nsecs=T0 + 40_000_000))
    for k, (encoding, big_endian, pad) in enumerate([("16UC1", False, 2), ("16UC1", True, 0), ("32FC1", False, 0)]):
        stamp = T0 + 10_000_000 + 40_000_000 * k
        bag.write("/camera/depth/image_raw", depth_image(stamp, k, encoding, big_endian, pad), genpy.Time(nsecs=stamp))


def write_shuffled(path):
    write(path, "none", depth=False, shuffled=True)


def write_tf_odometry(path):
    write(path, "none", depth=False, odometry="tf")


def write_bad_depth(path, kind):
    write(path, "none", depth=False)
    with rosbag.Bag(path, "a") as bag:
        stamp = T0 + 10_000_000
        image = depth_image(stamp, 0, "16UC1")
        if kind == "rgb8":
            image.encoding = "rgb8"
        if kind != "no-info":
            bag.write("/camera/depth/camera_info", camera_info(T0, 500.0, width=8 if kind == "size" else 4),
                      genpy.Time(nsecs=T0))
        bag.write("/camera/depth/image_raw", image, genpy.Time(nsecs=stamp))


def write_points(path):
    with rosbag.Bag(path, "w") as bag:
        first = PointCloud2()
        first.header.seq = 0
        first.header.stamp = genpy.Time(nsecs=T0)
        first.header.frame_id = "velodyne"
        first.fields = [PointField("x", 0, PointField.FLOAT32, 1), PointField("y", 4, PointField.FLOAT32, 1),
                        PointField("z", 8, PointField.FLOAT32, 1), PointField("intensity", 12, PointField.FLOAT32, 1),
                        PointField("ring", 16, PointField.UINT16, 1), PointField("time", 20, PointField.FLOAT32, 1)]
        first.point_step = 24
        points = [(1.0, 2.0, -0.5, 17.0, 3, 0.0), (float("nan"), 0.0, 0.0, 1.0, 0, 0.01), (0.0, 0.0, 0.0, 5.0, 0, 0.02),
                  (-3.0, 0.5, 1.25, 300.0, 15, 0.05)]
        first.data = b"".join(struct.pack("<ffffHxxf", *p) for p in points)
        first.width, first.height = len(points), 1
        first.row_step = first.point_step * first.width
        first.is_dense = False
        bag.write("/velodyne_points", first, first.header.stamp)
        second = PointCloud2()
        second.header.seq = 1
        second.header.stamp = genpy.Time(nsecs=T0 + 100_000_000)
        second.header.frame_id = "velodyne"
        second.fields = [PointField("x", 0, PointField.FLOAT64, 1), PointField("y", 8, PointField.FLOAT64, 1),
                         PointField("z", 16, PointField.FLOAT64, 1)]
        second.is_bigendian = True
        second.point_step = 28  # 4 bytes of padding
        # A point 1 degree up (ring 8) and one 15 degrees down (ring 0).
        points = [(10.0, 0.0, 10.0 * math.tan(math.radians(1.0))), (0.0, -4.0, -4.0 * math.tan(math.radians(15.0)))]
        second.data = b"".join(struct.pack(">ddd", *p) + b"\0" * 4 for p in points)
        second.width, second.height = len(points), 1
        second.row_step = second.point_step * second.width
        bag.write("/velodyne_points", second, second.header.stamp)


def tracks(path):
    out = {"poses": [], "markers": [], "detections": {}}
    with rosbag.Bag(path) as bag:
        for topic, msg, t in bag.read_messages():
            if topic == "/people_tracker/pose_array":
                out["poses"].append([msg.header.stamp.to_nsec(), msg.header.frame_id,
                                     [[p.position.x, p.position.y] for p in msg.poses]])
            elif topic == "/people_tracker/marker_array":
                out["markers"].append([[m.ns, m.id, m.type, m.action, m.pose.position.x, m.pose.position.y, m.text]
                                       for m in msg.markers])
            elif topic.startswith("/motl/detections/"):
                out["detections"][topic] = out["detections"].get(topic, 0) + 1
    print(json.dumps(out))


def write_wrong_type(path):
    with rosbag.Bag(path, "w") as bag:
        bag.write("/velodyne_packets", String(data="not a scan"), genpy.Time(secs=1_700_000_000))


if __name__ == "__main__":
    {"describe": describe, "write": write, "write-wrong-type": write_wrong_type, "write-points": write_points,
     "tracks": tracks,
     "write-tf-odometry": write_tf_odometry, "write-shuffled": write_shuffled,
     "write-bad-depth": write_bad_depth}[sys.argv[1]](*sys.argv[2:])
