"""The JACO2 actuator bus as the public notes describe it (docs/protocol.md).

Written from the notes alone, on purpose apart from rs485_proto: a message is
20 bytes, little-endian: int16 command, uint8 source, uint8 destination, then
16 data bytes read as 4 x float32 or 4 x uint32. The host is 0x00, the joints
0x10..0x15 (base to wrist), the fingers 0x16..0x18. Raw link framing: bare
messages back to back.
"""
import math
import os
import select
import struct
import termios
import time
import tty

MSG_SIZE = 20
HOST = 0x00
JOINTS = tuple(range(0x10, 0x16))
FINGERS = (0x16, 0x17, 0x18)

# Command IDs used by the 2019 client and the older 0x14 handshake.
GET_ACTUALPOSITION = 0x01
SEND_ACTUALPOSITION = 0x02
POSITION_COMMAND = 0x10
SEND_POSITION_CURRENT = 0x11
POS_TORQUE_ALL_VALUES = 0x14
ALL_VALUES_1, ALL_VALUES_2, ALL_VALUES_3 = 0x15, 0x16, 0x17
REPORT_ERROR = 0x30
CLEAR_FAULT = 0x33
NACK, ACK = 0x3E, 0x3F
POS_TORQUE = 0x200
TORQUE_VALIDATION_REQUEST, TORQUE_VALIDATION = 0x201, 0x202
SWITCH_MODE_REQUEST, SWITCH_MODE_REPLY = 0x203, 0x204
TORQUE_SAFETY = 0x208
TORQUE_FILTERS = 0x209
TORQUE_LIMITS = 0x212
TORQUE_FEEDFORWARD = 0x213
TORQUE_PARAMS1 = 0x214
TORQUE_PARAMS2 = 0x215

# 0x204 word 0 (2019 client).
SWITCHED_TORQUE, IN_POSITION, SWITCH_REFUSED = 257, 1, 0

# Peak torque a client can command, Nm (docs/arm.md): joints 1-3, 4-6.
PEAK_TORQUE_NM = (30.5, 30.5, 30.5, 6.8, 6.8, 6.8)

# What the 2019 client sends (docs/protocol.md, the 2019 client section).
ABR_KP = (1000, 1500, 1000, 1750, 1750, 1750)
ABR_CONTROL_MODE = 0x01
ABR_FEEDFORWARD = (0.8, 125.0, 2.0, 2.0)
ABR_PARAMS1 = (50.0, 1.0, 501.0, 200.0)
ABR_PARAMS2 = (5.0, 5.0, 1.0, 0.0)
ABR_LIMITS = (4.0, 0.02)
ABR_MAX_TORQUE_NM = (40.0, 80.0, 40.0, 20.0, 20.0, 20.0)


class Msg:
    """One bus message; data kept as the 16 wire bytes."""

    __slots__ = ("cmd", "src", "dst", "data")

    def __init__(self, cmd, src, dst, data=bytes(16)):
        assert len(data) == 16
        self.cmd, self.src, self.dst, self.data = cmd, src, dst, bytes(data)

    def pack(self):
        return struct.pack("<hBB", self.cmd, self.src, self.dst) + self.data

    @staticmethod
    def unpack(b):
        cmd, src, dst = struct.unpack_from("<hBB", b, 0)
        return Msg(cmd, src, dst, b[4:20])

    def f32(self, w):
        return struct.unpack_from("<f", self.data, 4 * w)[0]

    def u32(self, w):
        return struct.unpack_from("<I", self.data, 4 * w)[0]

    def i32(self, w):
        return struct.unpack_from("<i", self.data, 4 * w)[0]

    def __repr__(self):
        words = " ".join("%08x" % self.u32(w) for w in range(4))
        return "%04x %02x>%02x %s" % (self.cmd & 0xFFFF, self.src, self.dst, words)


def words(*ws):
    """16 data bytes from four words: a float is packed f32, an int u32 (or i32 if negative)."""
    out = b""
    for w in ws + (0,) * (4 - len(ws)):
        if isinstance(w, float):
            out += struct.pack("<f", w)
        elif w < 0:
            out += struct.pack("<i", w)
        else:
            out += struct.pack("<I", w)
    return out


def f32_round(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


def torque_word3(kp, mode, damping):
    return (kp & 0xFFFF) << 16 | (mode & 0xFF) << 8 | (damping & 0xFF)


def finite(*xs):
    return all(math.isfinite(x) for x in xs)


class Port:
    """A raw pty end: writes whole buffers, reads messages with deadlines.

    Raw framing has no delimiter; the stream stays aligned as long as both ends
    send whole messages, which both peers here do.
    """

    def __init__(self, fd):
        self.fd = fd
        self.buf = b""
        try:
            tty.setraw(fd)
        except termios.error:
            pass  # a pty master has no line discipline of its own

    def write(self, data):
        view = memoryview(data)
        while view:
            try:
                n = os.write(self.fd, view)
            except BlockingIOError:
                select.select([], [self.fd], [], 0.1)
                continue
            view = view[n:]

    def send(self, msgs):
        self.write(b"".join(m.pack() for m in msgs))

    def _fill(self, timeout_s):
        r, _, _ = select.select([self.fd], [], [], max(0.0, timeout_s))
        if not r:
            return False
        try:
            chunk = os.read(self.fd, 4096)
        except OSError:
            return False  # EIO: the other end closed
        if not chunk:
            return False
        self.buf += chunk
        return True

    def take(self):
        out = []
        while len(self.buf) >= MSG_SIZE:
            out.append(Msg.unpack(self.buf[:MSG_SIZE]))
            self.buf = self.buf[MSG_SIZE:]
        return out

    def read_now(self):
        """Whatever complete messages are waiting, without blocking."""
        while self._fill(0.0):
            pass
        return self.take()

    def read_until(self, done, timeout_s):
        """Messages until done(list) is true or the deadline passes."""
        got = []
        end = time.monotonic() + timeout_s
        while True:
            got += self.take()
            if done(got):
                return got
            left = end - time.monotonic()
            if left <= 0:
                return got
            self._fill(left)


class Checks:
    """Named pass/fail checks; every one is reported, none is skipped."""

    def __init__(self, title):
        self.title = title
        self.results = []

    def check(self, name, ok, detail=""):
        self.results.append((name, bool(ok), detail))
        print("%s  %s%s" % ("PASS" if ok else "FAIL", name, ("  (" + detail + ")") if detail else ""), flush=True)
        return bool(ok)

    def failed(self):
        return [r for r in self.results if not r[1]]

    def finish(self):
        bad = self.failed()
        print("%s: %d checks, %d failed%s" % (self.title, len(self.results), len(bad),
                                             "".join("\n  failed: " + r[0] for r in bad)))
        return 1 if bad else 0
