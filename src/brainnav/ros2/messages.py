"""What the ROS 2 robot and the simulator's ROS 2 server agree on, with neither imported.

Topic names of the simulator's side topics, frame conversions between ROS (REP 103) and
BrainNav poses, images, and the JSON of the simulator's per-image truth. Pure functions on
message-shaped objects: no rclpy here, so both sides (and the tests) use them without ROS.

Frames: ROS odometry is x forward, y left, yaw counter-clockwise (REP 103); BrainNav poses are
x right, y forward, heading clockwise. The simulator's ground truth is published in the scene
frame as ENU (x east, y north, yaw counter-clockwise from east).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict
from typing import Any

import numpy as np

from brainnav.errors import RobotConnectionError
from brainnav.types import Footprint, ObjectSighting, Pose, ViewTruth

#: Side topics of ``brainnav sim serve --ros2`` that a real robot does not have.
SIM_GROUND_TRUTH = "/brainnav_sim/ground_truth"
SIM_SIGHTINGS = "/brainnav_sim/sightings"
SIM_SCENE = "/brainnav_sim/scene"

#: An image's header stamp (sec, nanosec): the key that pairs it with its truth.
Stamp = tuple[int, int]


def yaw_of(quaternion: Any) -> float:
    """Yaw (radians, counter-clockwise) of a geometry_msgs Quaternion."""
    q = quaternion
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def set_yaw(quaternion: Any, yaw: float) -> None:
    """Write a pure yaw rotation (radians, counter-clockwise) into a geometry_msgs Quaternion."""
    quaternion.x, quaternion.y = 0.0, 0.0
    quaternion.z, quaternion.w = math.sin(yaw / 2), math.cos(yaw / 2)


def pose_from_ros(x: float, y: float, yaw: float) -> Pose:
    """A REP 103 odometry pose (x forward, y left, yaw CCW) as a BrainNav pose."""
    return Pose(-y, x, -math.degrees(yaw))


def ros_from_pose(pose: Pose) -> tuple[float, float, float]:
    """Inverse of :func:`pose_from_ros`: (x, y, yaw)."""
    return pose.y, -pose.x, -math.radians(pose.heading)


def scene_pose_from_enu(x: float, y: float, yaw: float) -> Pose:
    """A scene-frame pose published as ENU (x east, y north, yaw CCW from east)."""
    return Pose(x, y, 90.0 - math.degrees(yaw))


def enu_yaw(pose: Pose) -> float:
    """Inverse of :func:`scene_pose_from_enu` for the heading: yaw, radians CCW from east."""
    return math.radians(90.0 - pose.heading)


_CHANNELS = {"rgb8": 3, "bgr8": 3, "rgba8": 4, "bgra8": 4, "mono8": 1}


def image_to_rgb(msg: Any) -> np.ndarray:
    """A sensor_msgs/Image (rgb8, bgr8, rgba8, bgra8, mono8) as (H, W, 3) uint8 RGB."""
    encoding = msg.encoding.lower()
    if encoding not in _CHANNELS:
        raise RobotConnectionError(f"unsupported image encoding {msg.encoding!r}; "
                                   f"publish one of {', '.join(_CHANNELS)}")
    channels = _CHANNELS[encoding]
    raw = np.frombuffer(bytes(msg.data), dtype=np.uint8).reshape(msg.height, msg.step)
    pixels = raw[:, : msg.width * channels].reshape(msg.height, msg.width, channels)
    if channels == 1:
        return np.repeat(pixels, 3, axis=2)
    if encoding.startswith("bgr"):
        pixels = pixels[:, :, 2::-1]
    return np.ascontiguousarray(pixels[:, :, :3])


def stamp_of(stamp: Any) -> Stamp:
    """The pairing key of a builtin_interfaces/Time."""
    return int(stamp.sec), int(stamp.nanosec)


def truth_to_json(stamp: Stamp, truth: ViewTruth) -> str:
    """The simulator's truth about one image, for ``SIM_SIGHTINGS`` (segmentation not sent)."""
    return json.dumps({"stamp": list(stamp), "free_distance": truth.free_distance,
                       "objects": [asdict(s) for s in truth.objects]})


def truth_from_json(text: str) -> tuple[Stamp, ViewTruth]:
    """Inverse of :func:`truth_to_json`: (stamp, the truth about that image)."""
    data = json.loads(text)
    objects = tuple(ObjectSighting(**{**o, "attributes": tuple(o.get("attributes", ())),
                                      "footprint": Footprint(**o["footprint"])
                                      if o.get("footprint") else None})
                    for o in data["objects"])
    stamp = (int(data["stamp"][0]), int(data["stamp"][1]))
    return stamp, ViewTruth(objects=objects, free_distance=float(data["free_distance"]))


# ------------------------------------------------------------------ cameras and transforms
#: A rigid transform as ROS writes it: translation (x, y, z) and rotation (x, y, z, w).
Transform = tuple[tuple[float, float, float], tuple[float, float, float, float]]
IDENTITY: Transform = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
#: camera_link (x forward, y left, z up; REP 103) to an optical frame (x right, y down,
#: z forward; REP 103's "_optical" suffix): roll -90 deg, then yaw -90 deg
OPTICAL_ROTATION = (-0.5, 0.5, -0.5, 0.5)


def _quat_multiply(a: tuple[float, ...], b: tuple[float, ...]) -> tuple[float, float, float,
                                                                         float]:
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz)


def rotate(rotation: tuple[float, ...], vector: tuple[float, float, float]
           ) -> tuple[float, float, float]:
    """A vector turned by a unit quaternion (x, y, z, w)."""
    x, y, z, w = rotation
    turned = _quat_multiply(_quat_multiply(rotation, (*vector, 0.0)), (-x, -y, -z, w))
    return turned[0], turned[1], turned[2]


def compose(parent: Transform, child: Transform) -> Transform:
    """``parent`` (A -> B) then ``child`` (B -> C): the transform A -> C, as tf2 chains them."""
    moved = rotate(parent[1], child[0])
    translation = (parent[0][0] + moved[0], parent[0][1] + moved[1], parent[0][2] + moved[2])
    return translation, _quat_multiply(parent[1], child[1])


def camera_intrinsics(width: int, height: int, hfov: float) -> tuple[float, float, float, float]:
    """(fx, fy, cx, cy) of a pinhole camera with square pixels and ``hfov`` degrees across,
    the principal point at the image centre in OpenCV's pixel coordinates (pixel centres on
    integers), as sensor_msgs/CameraInfo's K wants them."""
    fx = (width / 2.0) / math.tan(math.radians(hfov) / 2.0)
    return fx, fx, (width - 1) / 2.0, (height - 1) / 2.0


#: What a depth image is sent as: 16UC1 millimetres (RealSense and Orbbec drivers' default)
#: or 32FC1 metres (REP 118).
DEPTH_IMAGE_ENCODINGS = ("16UC1", "32FC1")


def depth_image_data(metres: np.ndarray, encoding: str) -> tuple[bytes, int]:
    """(data, step) of a little-endian depth image from (H, W) metres.

    16UC1: millimetres, 0 where nothing was measured or it is out of the 16-bit range; 32FC1:
    metres, NaN where nothing was measured and +inf where nothing is in range (REP 118)."""
    if encoding.upper() == "16UC1":
        millimetres = np.rint(np.nan_to_num(metres, nan=0.0, posinf=0.0) * 1000.0)
        millimetres[(millimetres < 0) | (millimetres > 65535)] = 0
        values: np.ndarray = millimetres.astype("<u2")
    elif encoding.upper() == "32FC1":
        values = metres.astype("<f4")
    else:
        raise ValueError(f"depth encoding is one of {', '.join(DEPTH_IMAGE_ENCODINGS)}, "
                         f"not {encoding!r}")
    return np.ascontiguousarray(values).tobytes(), metres.shape[1] * values.itemsize
