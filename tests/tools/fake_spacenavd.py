#!/usr/bin/env python3
"""A fake spacenavd: a Unix stream socket speaking spacenavd's client protocol as libspnav 1.0
expects it (src/proto.h, src/spnav.c), with no device and no X11.

The protocol: the client writes one int32 REQ_TAG | REQ_CHANGE_PROTO | version (0x7faa5501 for
libspnav 1.0); the daemon answers with the same word carrying the version it accepts. Then events
go out as 8 native int32s: type (0 motion, 1 button press, 2 button release: proto.h's UEV_*),
then x y z rx ry rz period for motion, or the button number. Requests the client sends later
(8 int32s, type REQ_TAG | request) are answered with the same type and status 0, except the
name (REQ_SET_NAME, never answered by spacenavd either) and the string queries (status -1, so a
client never waits for string chunks).

Two ways to use it:

As a module (the pendant's tests): FakeSpacenavd(path, events, proto=1).start(); events: a list
of ("motion", (x, y, z, rx, ry, rz)) | ("press", n) | ("release", n) | ("sleep", seconds) |
("close",), sent to the first client.

As a program: replay a session file (the format jaco-fw records, docs/teleop.md) to each client:

  fake_spacenavd.py --socket PATH --session FILE [--start-after S] [--repeat-ms N]
                    [--loop] [--hold] [--clients N] [--accept-timeout S] [--quiet]

  # jaco-teleop-session 1
  <t_s> motion <x> <y> <z> <rx> <ry> <rz>      (libspnav's axis order, integers)
  <t_s> press <bnum>    <t_s> release <bnum>    (libspnav button numbers)

t_s is seconds since the session's start, non-decreasing; '#' lines and blank lines are ignored.
Time 0 is the client's connection, or with --start-after S, S seconds after the daemon starts
listening (one clock for every client; a client that connects later gets the events already
due at once, in order, so it starts from the session's state). --repeat-ms N resends the last
motion event every N ms while it is not all zero and no other event is due (spacenavd's
repeat-interval: it repeats only out of the dead zone); 0, the default, sends on change only.
At the session's end the connection is closed (the client sees the daemon go away) unless
--hold keeps it open until the client closes it; --loop starts the session again instead
(t_s of the next round counted from the last event). The program exits once --clients clients
(default 1; 0: never) have been served.

Exit: 0 every client served; 2 usage error or a bad session file (FILE:LINE: what); 3 the
socket could not be set up (its directory missing, the path taken by something that is not a
socket); 4 fewer clients than --clients came (within --accept-timeout, or before SIGTERM or
SIGINT stopped it); 5 a client broke the protocol (no version
request) or went away before its session ended (without --hold / --loop).
"""
import argparse
import math
import os
import signal
import socket
import stat
import struct
import sys
import threading
import time

REQ_TAG = 0x7FAA0000
REQ_CHANGE_PROTO = 0x5500
REQ_SET_NAME = 0x1000
REQ_STRING_QUERIES = (0x2000, 0x2001)   # device name, device path: answered with string chunks
UEV_MOTION, UEV_PRESS, UEV_RELEASE = 0, 1, 2
SESSION_MAGIC = "# jaco-teleop-session"
SESSION_VERSION = 1
AXIS_LIMIT = 32767          # the device reports 16-bit values; anything beyond is not a session
MOTION_PERIOD_MS = 16       # what spacenavd reports for a SpaceNavigator

EXIT_OK, EXIT_USAGE, EXIT_SOCKET, EXIT_NO_CLIENT, EXIT_CLIENT = 0, 2, 3, 4, 5


class FakeSpacenavd:
    """The scripted form: one client, a list of events (see the module's text)."""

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
            self.handshake = read_handshake(conn)
            if self.proto is not None:
                conn.sendall(struct.pack("=I", REQ_TAG | REQ_CHANGE_PROTO | self.proto))
            for ev in self.events:
                if ev[0] == "sleep":
                    time.sleep(ev[1])
                elif ev[0] == "motion":
                    conn.sendall(motion_record(ev[1]))
                elif ev[0] in ("press", "release"):
                    conn.sendall(button_record(ev[0], ev[1]))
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


class ProtocolError(Exception):
    pass


def read_handshake(conn):
    word = b""
    while len(word) < 4:
        chunk = conn.recv(4 - len(word))
        if not chunk:
            raise ProtocolError("client closed before the protocol request")
        word += chunk
    (handshake,) = struct.unpack("=I", word)
    if handshake & 0xFFFFFF00 != REQ_TAG | REQ_CHANGE_PROTO:
        raise ProtocolError("not a protocol request: 0x%08x" % handshake)
    return handshake


def motion_record(axes):
    return struct.pack("=8i", UEV_MOTION, *axes, MOTION_PERIOD_MS)


def button_record(kind, bnum):
    return struct.pack("=8i", UEV_PRESS if kind == "press" else UEV_RELEASE, bnum, 0, 0, 0, 0, 0, 0)


# ------------------------------------------------------------------------------------ session

class SessionError(Exception):
    """A bad session file; the text is FILE:LINE: what."""


def parse_session_text(text, name="<session>"):
    """The events of a session: a list of (t_s, kind, value), value the 6 axes or the bnum."""
    events = []
    last_t = 0.0
    for n, raw in enumerate(text.splitlines(), 1):
        line = raw.strip()

        def bad(what):
            raise SessionError("%s:%d: %s" % (name, n, what))

        if line.startswith(SESSION_MAGIC):
            ver = line[len(SESSION_MAGIC):].strip()
            if ver != str(SESSION_VERSION):
                bad("session format version '%s' (this reads %d)" % (ver, SESSION_VERSION))
            continue
        if not line or line.startswith("#"):
            continue
        w = line.split()
        try:
            t = float(w[0])
        except ValueError:
            bad("time '%s' is not a number" % w[0])
        if not math.isfinite(t) or t < 0:
            bad("time '%s' is not a time in seconds >= 0" % w[0])
        if t < last_t:
            bad("time %s is before the previous event's %s" % (w[0], repr(last_t)))
        if len(w) < 2:
            bad("missing the event (motion, press or release)")
        kind = w[1]
        if kind == "motion":
            if len(w) != 8:
                bad("motion needs 6 axes (x y z rx ry rz), got %d" % (len(w) - 2))
            axes = []
            for k, s in enumerate(w[2:]):
                try:
                    v = int(s, 10)
                except ValueError:
                    bad("motion: axis %d '%s' is not an integer" % (k + 1, s))
                if abs(v) > AXIS_LIMIT:
                    bad("motion: axis %d %d is beyond +-%d" % (k + 1, v, AXIS_LIMIT))
                axes.append(v)
            events.append((t, "motion", tuple(axes)))
        elif kind in ("press", "release"):
            if len(w) != 3:
                bad("%s needs one button number" % kind)
            try:
                b = int(w[2], 10)
            except ValueError:
                bad("%s: button '%s' is not an integer" % (kind, w[2]))
            if not 0 <= b < 32:
                bad("%s: button %d is not 0..31" % (kind, b))
            events.append((t, kind, b))
        else:
            bad("unknown event '%s' (motion, press, release)" % kind)
        last_t = t
    if not events:
        raise SessionError("%s:1: the session has no event" % name)
    return events


def parse_session(path):
    try:
        with open(path, "r", encoding="utf-8") as f:
            text = f.read()
    except (OSError, UnicodeDecodeError) as e:
        raise SessionError("%s:0: cannot read: %s" % (path, getattr(e, "strerror", None) or e))
    return parse_session_text(text, path)


# ------------------------------------------------------------------------------------ server

class SessionServer:
    """Replays one session to each client that connects (a thread per client)."""

    def __init__(self, path, events, start_after=None, repeat_ms=0, loop=False, hold=False,
                 log=None):
        self.path = path
        self.events = events
        self.start_after = start_after
        self.repeat_s = repeat_ms / 1000.0
        self.loop = loop
        self.hold = hold
        self.log = log or (lambda msg: None)
        self.stop = threading.Event()
        self.failures = []
        self.t_listen = None
        self.srv = None

    def listen(self):
        self.srv = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.srv.bind(self.path)
        self.srv.listen(4)
        self.t_listen = time.monotonic()

    def close(self):
        if self.srv is not None:
            self.srv.close()
            self.srv = None
        try:
            if stat.S_ISSOCK(os.lstat(self.path).st_mode):
                os.unlink(self.path)
        except OSError:
            pass

    def serve(self, clients, accept_timeout):
        """Serves `clients` clients (0: until stopped). Returns an exit code."""
        threads = []
        deadline = None if accept_timeout is None else time.monotonic() + accept_timeout
        self.srv.settimeout(0.2)
        while not self.stop.is_set() and (clients == 0 or len(threads) < clients):
            try:
                conn, _ = self.srv.accept()
            except socket.timeout:
                if deadline is not None and time.monotonic() > deadline:
                    self.log("no client within %g s" % accept_timeout)
                    break
                continue
            except OSError:
                break
            if deadline is not None:
                deadline = time.monotonic() + accept_timeout
            n = len(threads) + 1
            th = threading.Thread(target=self._client, args=(conn, n), daemon=True)
            th.start()
            threads.append(th)
        for th in threads:
            while th.is_alive() and not self.stop.is_set():
                th.join(0.2)
        if self.failures:
            return EXIT_CLIENT
        if clients and len(threads) < clients:
            self.log("stopped after %d of %d clients" % (len(threads), clients))
            return EXIT_NO_CLIENT
        return EXIT_OK

    def _client(self, conn, n):
        lock = threading.Lock()
        try:
            conn.settimeout(5)
            hs = read_handshake(conn)
            conn.sendall(struct.pack("=I", REQ_TAG | REQ_CHANGE_PROTO | min(hs & 0xFF, 1)))
            conn.settimeout(None)
            closed = threading.Event()
            threading.Thread(target=self._answer, args=(conn, lock, closed), daemon=True).start()
            t0 = self.t_listen + self.start_after if self.start_after is not None else time.monotonic()
            self.log("client %d connected (protocol request 0x%08x)" % (n, hs))
            try:
                sent = self._replay(conn, lock, t0, closed)
            except OSError:
                sent = None
            if sent is None:
                # Leaving is how a client ends a looped or held session; otherwise it missed
                # part of what the test meant it to see.
                if not (self.hold or self.loop):
                    self.failures.append("client %d went away before the session's end" % n)
                self.log("client %d went away before the session's end" % n)
                return
            self.log("client %d: session replayed (%d events)" % (n, sent))
            if self.hold:
                while not closed.wait(0.2) and not self.stop.is_set():
                    pass
                self.log("client %d closed" % n)
        except (ProtocolError, OSError) as e:
            self.failures.append("client %d: %s" % (n, e))
            self.log("client %d: %s" % (n, e))
        finally:
            try:
                conn.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
            conn.close()

    def _send(self, conn, lock, data):
        with lock:
            conn.sendall(data)

    def _replay(self, conn, lock, t0, closed):
        """Sends the session from t0 (monotonic); the number of events, None if the client left."""
        sent = 0
        last_motion = None
        last_send = None
        offset = 0.0
        while True:
            for t, kind, value in self.events:
                due = t0 + offset + t
                while True:
                    if closed.is_set():
                        return None
                    if self.stop.is_set():
                        return sent
                    now = time.monotonic()
                    wait = due - now
                    if self.repeat_s > 0 and last_motion is not None and any(last_motion):
                        next_rep = last_send + self.repeat_s
                        if next_rep < due:
                            if next_rep > now:
                                time.sleep(min(next_rep - now, 0.05))
                                continue
                            self._send(conn, lock, motion_record(last_motion))
                            last_send = time.monotonic()
                            continue
                    if wait <= 0:
                        break
                    time.sleep(min(wait, 0.05))
                if kind == "motion":
                    self._send(conn, lock, motion_record(value))
                    last_motion = value
                    last_send = time.monotonic()
                else:
                    self._send(conn, lock, button_record(kind, value))
                sent += 1
            if not self.loop:
                return sent
            offset += self.events[-1][0]

    def _answer(self, conn, lock, closed):
        """Reads the client's requests and answers each as spacenavd would (see the module text)."""
        buf = b""
        try:
            while True:
                chunk = conn.recv(4096)
                if not chunk:
                    break
                buf += chunk
                while len(buf) >= 32:
                    req = struct.unpack("=8i", buf[:32])
                    buf = buf[32:]
                    rtype = req[0] & 0xFFFF
                    if req[0] & 0x7FFF0000 != REQ_TAG or rtype == REQ_SET_NAME:
                        continue
                    status = -1 if rtype in REQ_STRING_QUERIES else 0
                    self._send(conn, lock, struct.pack("=8i", req[0], 0, 0, 0, 0, 0, 0, status))
        except OSError:
            pass
        closed.set()


# ------------------------------------------------------------------------------------ main

class Usage(Exception):
    pass


class Parser(argparse.ArgumentParser):
    def error(self, message):
        raise Usage(message)


def check_socket_path(path):
    """None if the daemon can bind path (a stale socket there is removed), else why not."""
    d = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(d):
        return "%s: the directory %s does not exist" % (path, d)
    if not os.access(d, os.W_OK | os.X_OK):
        return "%s: the directory %s is not writable" % (path, d)
    if len(os.fsencode(os.path.abspath(path))) > 107:
        return "%s: longer than a Unix socket path can be (107 bytes)" % path
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return None
    if not stat.S_ISSOCK(st.st_mode):
        return "%s: exists and is not a socket (not removed)" % path
    os.unlink(path)
    return None


def main(argv=None):
    ap = Parser(prog="fake_spacenavd.py", description=__doc__.split("\n\n")[0],
                epilog="Exit: 0 every client served, 2 usage or bad session (FILE:LINE), 3 socket set-up, "
                       "4 fewer clients than --clients came (--accept-timeout, a signal), 5 a client broke the protocol or left early.",
                formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--socket", required=True, metavar="PATH", help="the Unix socket to listen on (SPNAV_SOCKET)")
    ap.add_argument("--session", required=True, metavar="FILE", help="the session to replay")
    ap.add_argument("--start-after", type=float, default=None, metavar="S",
                    help="time 0 is S s after the daemon listens (default: each client's connection)")
    ap.add_argument("--repeat-ms", type=int, default=0, metavar="N",
                    help="resend the last non-zero motion every N ms (spacenavd's repeat-interval; 0 off)")
    ap.add_argument("--loop", action="store_true", help="replay the session again at its end")
    ap.add_argument("--hold", action="store_true", help="keep the connection open at the end")
    ap.add_argument("--clients", type=int, default=1, metavar="N", help="exit after N clients (0: never)")
    ap.add_argument("--accept-timeout", type=float, default=None, metavar="S",
                    help="exit 4 if no client connects within S s (default: wait)")
    ap.add_argument("--quiet", action="store_true", help="no progress on stderr")
    try:
        a = ap.parse_args(argv)
        if a.start_after is not None and not (math.isfinite(a.start_after) and a.start_after >= 0):
            raise Usage("--start-after: must be a number of seconds >= 0")
        if a.repeat_ms < 0:
            raise Usage("--repeat-ms: must be >= 0")
        if a.clients < 0:
            raise Usage("--clients: must be >= 0")
        if a.accept_timeout is not None and not (math.isfinite(a.accept_timeout) and a.accept_timeout > 0):
            raise Usage("--accept-timeout: must be a number of seconds > 0")
        if a.loop and a.hold:
            raise Usage("--loop and --hold: only one of them")
    except Usage as e:
        print("fake_spacenavd: %s (see --help)" % e, file=sys.stderr)
        return EXIT_USAGE
    try:
        events = parse_session(a.session)
    except SessionError as e:
        print("fake_spacenavd: %s" % e, file=sys.stderr)
        return EXIT_USAGE
    why = check_socket_path(a.socket)
    if why:
        print("fake_spacenavd: %s" % why, file=sys.stderr)
        return EXIT_SOCKET

    def log(msg):
        if not a.quiet:
            print("fake_spacenavd: %s" % msg, file=sys.stderr, flush=True)

    srv = SessionServer(a.socket, events, a.start_after, a.repeat_ms, a.loop, a.hold, log)
    try:
        srv.listen()
    except OSError as e:
        print("fake_spacenavd: %s: %s" % (a.socket, e.strerror or e), file=sys.stderr)
        return EXIT_SOCKET

    def on_signal(signum, frame):
        srv.stop.set()

    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGINT, on_signal)
    log("listening on %s: %d events over %.3f s" % (a.socket, len(events), events[-1][0]))
    try:
        return srv.serve(a.clients, a.accept_timeout)
    finally:
        srv.close()


if __name__ == "__main__":
    sys.exit(main())
