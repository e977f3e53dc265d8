"""The AgileX Limo chassis serial protocol: 14-byte frames, encoded and decoded.

Frame layout (what the ``pylimo`` package and AgileX's ``limo_ros`` driver speak)::

    byte 0      0x55 header
    byte 1      0x0E frame length (14)
    bytes 2-3   message id, big-endian
    bytes 4-11  eight data bytes
    byte 12     unused (0)
    byte 13     checksum: sum of the eight data bytes mod 256

Pure functions and a stream parser, plus :class:`FakeChassis`, a simulated chassis on a
pseudo-terminal; nothing is opened at import, and the fake chassis and the real driver share
exactly this code.
"""

from __future__ import annotations

import contextlib
import math
import os
import struct
import threading
import time
import tty
from dataclasses import dataclass

FRAME_HEADER = 0x55
FRAME_LENGTH = 14

MSG_MOTION_COMMAND = 0x111
MSG_CTRL_MODE_CONFIG = 0x421
MSG_MOTION_STATE = 0x221
MSG_SYSTEM_STATE = 0x211
MSG_ODOMETRY = 0x311
MSG_IMU_ACCEL = 0x321
MSG_IMU_GYRO = 0x322
MSG_IMU_EULER = 0x323

#: Error bits of the system state frame, as pylimo names them.
ERROR_BITS = {
    0x0001: "low battery",
    0x0002: "low battery (severe)",
    0x0004: "remote control lost",
    0x0008: "motor driver 1 error",
    0x0010: "motor driver 2 error",
    0x0020: "motor driver 3 error",
    0x0040: "motor driver 4 error",
    0x0100: "drive status error",
}


class FrameError(ValueError):
    """Bytes that are not a valid frame."""


def checksum(data: bytes) -> int:
    return sum(data) % 256


def encode_frame(message_id: int, data: bytes) -> bytes:
    if len(data) != 8:
        raise FrameError(f"a frame carries 8 data bytes, got {len(data)}")
    head = bytes((FRAME_HEADER, FRAME_LENGTH, (message_id >> 8) & 0xFF, message_id & 0xFF))
    return head + bytes(data) + bytes((0, checksum(data)))


def _milli(value: float) -> int:
    """Value x 1000 as a 16-bit two's complement number.

    Truncates toward zero as pylimo does (``int(v * 1000)``), so our frames are byte-identical
    to its frames; the values are saturated rather than wrapped, which pylimo does not do.
    """
    scaled = int(value * 1000)
    return max(-32768, min(32767, scaled))


def motion_command(linear: float, angular: float, lateral: float = 0.0,
                   steering: float = 0.0) -> bytes:
    """Motion command frame: linear m/s, angular rad/s (counter-clockwise positive)."""
    data = struct.pack(">hhhh", _milli(linear), _milli(angular), _milli(lateral),
                       _milli(steering))
    return encode_frame(MSG_MOTION_COMMAND, data)


def enable_command_mode() -> bytes:
    """Switch the chassis to serial command control (the remote control otherwise owns it)."""
    return encode_frame(MSG_CTRL_MODE_CONFIG, bytes((1, 0, 0, 0, 0, 0, 0, 0)))


# ------------------------------------------------------------------------ feedback frames
@dataclass(frozen=True, slots=True)
class MotionState:
    linear: float  # m/s
    angular: float  # rad/s, counter-clockwise positive
    lateral: float
    steering: float  # raw, before pylimo's left/right steering scale


@dataclass(frozen=True, slots=True)
class SystemState:
    vehicle_state: int
    control_mode: int  # 1 = serial command mode
    battery_voltage: float  # volts
    error_code: int
    motion_mode: int  # 0 = four-wheel differential (the only mode that turns in place)

    @property
    def errors(self) -> list[str]:
        return [text for bit, text in ERROR_BITS.items() if self.error_code & bit]


@dataclass(frozen=True, slots=True)
class WheelOdometry:
    left: int  # cumulative wheel travel, millimetres
    right: int


@dataclass(frozen=True, slots=True)
class ImuEuler:
    yaw: float  # degrees, counter-clockwise positive, wraps at +-180
    pitch: float
    roll: float


Feedback = MotionState | SystemState | WheelOdometry | ImuEuler


def decode(message_id: int, data: bytes) -> Feedback | None:
    """The feedback a frame carries, or None for ids we do not use (accel, gyro, others)."""
    if message_id == MSG_MOTION_STATE:
        values = struct.unpack(">hhhh", data)
        return MotionState(*(v / 1000.0 for v in values))
    if message_id == MSG_SYSTEM_STATE:
        vehicle, mode, battery, error, motion = struct.unpack(">BBHHBx", data)
        return SystemState(vehicle, mode, battery * 0.1, error, motion)
    if message_id == MSG_ODOMETRY:
        return WheelOdometry(*struct.unpack(">ii", data))
    if message_id == MSG_IMU_EULER:
        # signed, as limo_ros reads it; pylimo reads it unsigned, which breaks negative yaw
        yaw, pitch, roll, _ = struct.unpack(">hhhh", data)
        return ImuEuler(yaw / 100.0, pitch / 100.0, roll / 100.0)
    return None


def encode_motion_state(state: MotionState) -> bytes:
    data = struct.pack(">hhhh", _milli(state.linear), _milli(state.angular),
                       _milli(state.lateral), _milli(state.steering))
    return encode_frame(MSG_MOTION_STATE, data)


def encode_system_state(state: SystemState) -> bytes:
    data = struct.pack(">BBHHBx", state.vehicle_state, state.control_mode,
                       round(state.battery_voltage * 10), state.error_code, state.motion_mode)
    return encode_frame(MSG_SYSTEM_STATE, data)


def encode_odometry(odometry: WheelOdometry) -> bytes:
    return encode_frame(MSG_ODOMETRY, struct.pack(">ii", odometry.left, odometry.right))


def encode_imu_euler(imu: ImuEuler) -> bytes:
    wrapped = (imu.yaw + 180.0) % 360.0 - 180.0
    data = struct.pack(">hhhh", round(wrapped * 100), round(imu.pitch * 100),
                       round(imu.roll * 100), 0)
    return encode_frame(MSG_IMU_EULER, data)


class FrameParser:
    """Turns a byte stream into (message id, data) pairs, resynchronising after garbage.

    Unlike pylimo (which reads 28 bytes and hopes a frame sits in them), it keeps partial
    frames between reads and skips bytes until a header with a valid checksum lines up.
    """

    def __init__(self) -> None:
        self._buffer = bytearray()
        self.bad_frames = 0

    def feed(self, chunk: bytes) -> list[tuple[int, bytes]]:
        self._buffer.extend(chunk)
        frames: list[tuple[int, bytes]] = []
        buffer = self._buffer
        while True:
            start = buffer.find(FRAME_HEADER)
            if start < 0:
                buffer.clear()
                break
            del buffer[:start]
            if len(buffer) < FRAME_LENGTH:
                break
            frame = bytes(buffer[:FRAME_LENGTH])
            if frame[1] != FRAME_LENGTH or frame[13] != checksum(frame[4:12]):
                self.bad_frames += 1
                del buffer[:1]  # a 0x55 inside data, or noise: look for the next header
                continue
            frames.append(((frame[2] << 8) | frame[3], frame[4:12]))
            del buffer[:FRAME_LENGTH]
        return frames


def parse_frame(frame: bytes) -> tuple[int, bytes]:
    """Check one complete frame and return (message id, data)."""
    if len(frame) != FRAME_LENGTH:
        raise FrameError(f"a frame is {FRAME_LENGTH} bytes, got {len(frame)}")
    if frame[0] != FRAME_HEADER or frame[1] != FRAME_LENGTH:
        raise FrameError(f"bad frame header {frame[:2].hex()}")
    if frame[13] != checksum(frame[4:12]):
        raise FrameError("frame checksum mismatch")
    return (frame[2] << 8) | frame[3], frame[4:12]


# ------------------------------------------------------------------------- a fake chassis
class FakeChassis:
    """A simulated Limo chassis on a pseudo-terminal, for tests and for trying the driver.

    It decodes the command frames it receives, integrates the commanded velocity (with a
    first-order lag, as real motors respond) and answers at ``rate`` Hz with odometry, IMU
    yaw and motion frames, and a system frame (battery) ten times a second. ``port`` is the
    device path to open. :meth:`disconnect` closes its end, as an unplugged cable would.
    """

    def __init__(self, rate: float = 100.0, battery: float = 12.1, lag: float = 0.05,
                 track: float = 0.172) -> None:
        self.rate, self.battery, self.lag, self.track = rate, battery, lag, track
        self.commands: list[tuple[float, MotionState]] = []  # (monotonic time, command)
        self.frames: list[bytes] = []  # every command frame received, raw
        self.bad_frames = 0
        self.command_mode = False
        self.silent = False  # stop answering but keep the port open (a hung controller)
        self.x = self.y = self.yaw = 0.0  # metres, degrees counter-clockwise
        self.left = self.right = 0.0  # millimetres
        self.linear = self.angular = 0.0  # actual velocity
        self._target = (0.0, 0.0)
        self._lock = threading.Lock()
        self._done = threading.Event()
        self._master, self._slave = os.openpty()
        tty.setraw(self._slave)  # no echo: our own feedback must not come back as commands
        os.set_blocking(self._master, False)
        self.port = os.ttyname(self._slave)
        self._thread = threading.Thread(target=self._run, name="fake-limo", daemon=True)

    def start(self) -> FakeChassis:
        self._thread.start()
        return self

    def _run(self) -> None:
        parser = FrameParser()
        period, tick, last = 1.0 / self.rate, 0, time.monotonic()
        while not self._done.wait(period):
            now = time.monotonic()
            try:
                chunk = os.read(self._master, 4096)
            except BlockingIOError:
                chunk = b""
            except OSError:  # the other side closed, or we disconnected
                chunk = b""
            for message_id, data in parser.feed(chunk):
                self._receive(message_id, data)
            self.bad_frames = parser.bad_frames
            self._integrate(now - last)
            last, tick = now, tick + 1
            if not self.silent:
                self._answer(tick)

    def _receive(self, message_id: int, data: bytes) -> None:
        self.frames.append(encode_frame(message_id, data))
        if message_id == MSG_CTRL_MODE_CONFIG:
            self.command_mode = data[0] == 1
        elif message_id == MSG_MOTION_COMMAND:
            command = MotionState(*(v / 1000.0 for v in struct.unpack(">hhhh", data)))
            with self._lock:
                self.commands.append((time.monotonic(), command))
                self._target = (command.linear, command.angular)

    def _integrate(self, dt: float) -> None:
        blend = 1.0 - math.exp(-dt / self.lag) if self.lag > 0 else 1.0
        self.linear += (self._target[0] - self.linear) * blend
        self.angular += (self._target[1] - self.angular) * blend
        heading = math.radians(self.yaw) + self.angular * dt / 2
        self.x += self.linear * dt * math.cos(heading)
        self.y += self.linear * dt * math.sin(heading)
        self.yaw += math.degrees(self.angular * dt)
        half = self.angular * self.track / 2
        self.left += (self.linear - half) * dt * 1000.0
        self.right += (self.linear + half) * dt * 1000.0

    def _answer(self, tick: int) -> None:
        frames = [encode_odometry(WheelOdometry(round(self.left), round(self.right))),
                  encode_imu_euler(ImuEuler(self.yaw, 0.0, 0.0)),
                  encode_motion_state(MotionState(self.linear, self.angular, 0.0, 0.0))]
        if tick % max(1, round(self.rate / 10)) == 0:
            frames.append(encode_system_state(SystemState(
                0, int(self.command_mode), self.battery, 0, 0)))
        with contextlib.suppress(BlockingIOError, OSError):  # nobody reading, or unplugged
            os.write(self._master, b"".join(frames))

    @property
    def last_command(self) -> MotionState | None:
        with self._lock:
            return self.commands[-1][1] if self.commands else None

    def disconnect(self) -> None:
        """Close the chassis end: the driver's next read fails, as with a pulled cable."""
        self._done.set()
        self._thread.join(timeout=1.0)
        for fd in (self._master, self._slave):
            with contextlib.suppress(OSError):
                os.close(fd)
        self._master = self._slave = -1

    close = disconnect

    def __enter__(self) -> FakeChassis:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        if self._master >= 0:
            self.disconnect()
