#!/usr/bin/env python3
"""A fake spacenavd for the tests: a Unix stream socket speaking spacenavd's client protocol
as libspnav 1.0 expects it (src/proto.h, src/spnav.c): the client writes one int32
REQ_TAG | REQ_CHANGE_PROTO | version (0x7faa5500 + version); the daemon answers with the same
word carrying the version it accepts. Then events go out as 8 native int32s: type
(0 motion, 1 button press, 2 button release: proto.h's UEV_*; libspnav maps them to its own
SPNAV_EVENT_* numbers), then x y z rx ry rz period for motion, or the button number.

usage (as a module): FakeSpacenavd(path, events, proto=1).start(); events: a list of
("motion", (x, y, z, rx, ry, rz)) | ("press", n) | ("release", n) | ("sleep", seconds) | ("close",)
"""
import os
import socket
import struct
import threading
import time

REQ_TAG = 0x7FAA0000
REQ_CHANGE_PROTO = 0x5500
UEV_MOTION, UEV_PRESS, UEV_RELEASE = 0, 1, 2


class FakeSpacenavd:
    def __init__(self, path, events, proto=1):
        self.path = path
        self.events = events
        self.proto = proto
        self.handshake = None        # the word the client sent
        self.error = None
        if os.path.exists(path):
            os.unlink(path)
        self.srv = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.srv.bind(path)
        self.srv.listen(1)
        self.thread = threading.Thread(target=self._serve, daemon=True)

    def start(self):
        self.thread.start()
        return self

    def _serve(self):
        try:
            self.srv.settimeout(20)
            conn, _ = self.srv.accept()
            conn.settimeout(5)
            word = b""
            while len(word) < 4:
                chunk = conn.recv(4 - len(word))
                if not chunk:
                    raise RuntimeError("client closed before the protocol request")
                word += chunk
            (self.handshake,) = struct.unpack("=I", word)
            if self.handshake & 0xFFFFFF00 != REQ_TAG | REQ_CHANGE_PROTO:
                raise RuntimeError("not a protocol request: 0x%08x" % self.handshake)
            if self.proto is not None:
                conn.sendall(struct.pack("=I", REQ_TAG | REQ_CHANGE_PROTO | self.proto))
            for ev in self.events:
                if ev[0] == "sleep":
                    time.sleep(ev[1])
                elif ev[0] == "motion":
                    conn.sendall(struct.pack("=8i", UEV_MOTION, *ev[1], 16))
                elif ev[0] in ("press", "release"):
                    kind = UEV_PRESS if ev[0] == "press" else UEV_RELEASE
                    conn.sendall(struct.pack("=8i", kind, ev[1], 0, 0, 0, 0, 0, 0))
                elif ev[0] == "close":
                    conn.close()
                    return
            time.sleep(30)
        except Exception as e:  # reported by the test
            self.error = e

    def close(self):
        self.srv.close()
        if os.path.exists(self.path):
            os.unlink(self.path)
