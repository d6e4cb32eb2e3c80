#!/usr/bin/env python3
"""Runs the built rs485-* tools on small hand-written captures.

Checks decoded JSON fields against values derived by hand, encode/decode
round trips in both framings and both capture formats, bad lines, and that
bad arguments exit 2 naming the option. Exits non-zero on the first failure.
"""
import argparse
import json
import os
import random
import struct
import subprocess
import sys

FAILURES = []


def check(cond, what):
    if not cond:
        FAILURES.append(what)
        print("FAIL:", what)
    return cond


def run(tool, args, stdin=b""):
    p = subprocess.run([os.path.join(BIN, tool)] + args, input=stdin,
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=60)
    return p.returncode, p.stdout, p.stderr.decode(errors="replace")


def near(a, b, tol=1e-6):
    return a is not None and abs(a - b) <= tol * max(1.0, abs(b))


def test_decode_json():
    cap = open(os.path.join(CAPS, "torque_cycle.hex"), "rb").read()
    rc, out, err = run("rs485-decode", ["--input", "hex", "--json"], cap)
    check(rc == 0, "decode exit 0 (got %d: %s)" % (rc, err))
    lines = [json.loads(l) for l in out.decode().splitlines() if l.strip()]
    check(all(set(l) in ({"msg"}, {"summary"}) for l in lines), "every line is {\"msg\":...} or {\"summary\":...}")
    msgs = [l["msg"] for l in lines if "msg" in l]
    summ = [l["summary"] for l in lines if "summary" in l]
    if not check(len(msgs) == 5, "5 messages decoded (got %d)" % len(msgs)):
        return
    check(all(m["v"] == 1 for m in msgs), "format version 1 on every message")
    check(all(list(m) == ["v", "cmd", "name", "src", "dst", "words", "fields"] for m in msgs),
          "message keys in the documented order")
    m14, m15, m16, m30, m204 = msgs
    f14, f15, f16, f30, f204 = (m["fields"] for m in msgs)
    check(m14["cmd"] == 0x14 and m14["name"] == "GET_POSITION_COMMAND_ALL_VALUES", "0x14 cmd/name")
    check(m14["src"] == 0 and m14["dst"] == 0x10, "0x14 addresses")
    check(m14["words"] == [0x42B40000, 0, 0x3FC00000, 0x06D60100], "0x14 raw words")
    check(f14["position_deg"] == 90 and f14["torque_Nm"] == 1.5, "0x14 position/torque")
    check(f14["torque_kp"] == 1750 and f14["control_mode"] == 1 and f14["damping"] == 0,
          "0x14 kp/mode/damping")
    check(m15["cmd"] == 0x15 and m15["src"] == 0x12 and m15["dst"] == 0, "0x15 header")
    check(f15["current_A"] == 0.5 and f15["position_deg"] == -45.25, "0x15 current/position")
    check(f15["velocity_degps"] == 10 and f15["torque_Nm"] == -2, "0x15 velocity/torque")
    check(f16["optical_position_deg"] == 180 and f16["accel_y_raw"] == -1000, "0x16 fields")
    check(near(f16["temperature_degC"], 35.5, 1e-5), "0x16 temperature_degC")
    check(f30["error_type"] == 9 and f30["error_name"] == "TORQUE", "0x30 error fields")
    check(f204["value"] == 257 and f204["state"] == "torque", "0x204 state")
    check(len(summ) == 1 and summ[0]["skipped"] == 3 and summ[0]["messages"] == 5,
          "summary counts 3 skipped bytes (got %s)" % summ)


def test_decode_text_and_reencode():
    cap = open(os.path.join(CAPS, "torque_cycle.hex"), "rb").read()
    rc, out, _ = run("rs485-decode", [], cap)
    check(rc == 0, "text decode exit 0")
    text = out.decode()
    check("0014 00>10  00 00 b4 42" in text, "text syntax line for 0x14")
    check("position_deg=90 torque_Nm=1.5 torque_kp=1750" in text, "text decoded fields")
    check("# summary: bytes 103 messages 5 skipped 3" in text, "text summary")
    # The decoder's text output is valid encoder input: the bytes come back.
    rc, hexout, err = run("rs485-encode", [], out)
    check(rc == 0, "re-encode decoded text (%s)" % err)
    want = bytes.fromhex("".join(l.split("#")[0] for l in cap.decode().splitlines()))[3:]
    check(bytes.fromhex(hexout.decode()) == want, "decode -> encode reproduces the capture bytes")


def test_encode_golden():
    src = open(os.path.join(CAPS, "handshake.txt"), "rb").read()
    want = open(os.path.join(CAPS, "handshake.expected.hex")).read().split("\n")
    want = [w for w in want if w.strip()]
    rc, out, err = run("rs485-encode", [], src)
    check(rc == 0, "encode exit 0 (%s)" % err)
    got = out.decode().splitlines()
    check(got == want, "encode output equals the hand-written bytes:\n%s\nvs\n%s" % (got, want))


def test_roundtrip_framings():
    src = open(os.path.join(CAPS, "handshake.txt"), "rb").read()
    for framing in ("raw", "framed"):
        for fmt in ("hex", "bin"):
            rc, cap, err = run("rs485-encode", ["--framing", framing, "--output", fmt], src)
            check(rc == 0, "encode %s/%s (%s)" % (framing, fmt, err))
            size = 20 if framing == "raw" else 25
            nbytes = len(cap) if fmt == "bin" else len(bytes.fromhex(cap.decode()))
            check(nbytes == 8 * size, "%s/%s: 8 frames of %d bytes" % (framing, fmt, size))
            rc, out, err = run("rs485-decode", ["--framing", framing, "--input", fmt, "--json", "--strict"], cap)
            check(rc == 0, "decode %s/%s strict (%s)" % (framing, fmt, err))
            msgs = [json.loads(l)["msg"] for l in out.decode().splitlines() if "summary" not in l]
            check([m["cmd"] for m in msgs] == [0x208, 0x3F, 0x14, 0x201, 0x202, 0x203, 0x204, 0x16],
                  "%s/%s: command sequence" % (framing, fmt))
            if framing == "framed" and fmt == "bin":
                # One flipped bit in frame 3: CRC catches it, the rest survive.
                bad = bytearray(cap)
                bad[2 * 25 + 10] ^= 0x04
                rc, out, _ = run("rs485-decode", ["--framing", "framed", "--input", "bin", "--json"], bytes(bad))
                lines = [json.loads(l) for l in out.decode().splitlines()]
                check(len([l for l in lines if "msg" in l]) == 7, "framed bit flip drops one frame")
                check(lines[-1]["summary"]["crc_failures"] >= 1, "framed bit flip counted as CRC failure")
                rc, _, _ = run("rs485-decode", ["--framing", "framed", "--input", "bin", "--strict"], bytes(bad))
                check(rc == 1, "--strict exits 1 on skipped bytes")


def test_random_messages():
    # Random plausible messages through both forms of the text format: the text line
    # re-encodes to the same bytes, the JSON words are the data words, and every finite
    # float field reads back to the float32 of its word (nine significant digits).
    rng = random.Random(20240)
    cmds = [0x01, 0x10, 0x14, 0x15, 0x16, 0x17, 0x3F, 0x208, 0x203, 0x204, 0x30, 0x214, 0x215]
    to_actuator = {0x01, 0x10, 0x14, 0x208, 0x203, 0x214, 0x215}
    frames = []
    for _ in range(3000):
        c = rng.choice(cmds)
        a = 0x10 + rng.randrange(6)
        src, dst = (0, a) if c in to_actuator else (a, 0)
        words = [rng.getrandbits(32) if rng.random() < 0.5 else
                 struct.unpack("<I", struct.pack("<f", rng.uniform(-1, 1) * 10.0 ** rng.randint(-40, 38)))[0]
                 for _ in range(4)]
        frames.append(struct.pack("<HBB4I", c, src, dst, *words))
    cap = "\n".join(f.hex(" ") for f in frames).encode()
    rc, text, err = run("rs485-decode", ["--strict"], cap)
    check(rc == 0, "random messages decode strictly (%s)" % err)
    # Random words are no commands for an arm (NaN, 1e38 Nm): --raw writes them, with warnings.
    rc, hexout, err = run("rs485-encode", ["--raw"], text)
    check(rc == 0 and bytes.fromhex(hexout.decode()) == b"".join(frames),
          "random messages: text line -> encode --raw gives the same bytes (%s)" % err[-300:])
    check("warning:" in err and "(--raw)" in err, "random messages: --raw warns about the values it writes")
    rc, _, err = run("rs485-encode", [], text)
    check(rc == 2 and "use --raw" in err, "random messages without --raw: a value is refused (rc %d)" % rc)
    rc, out, _ = run("rs485-decode", ["--json"], cap)
    msgs = [json.loads(l)["msg"] for l in out.decode().splitlines() if '"msg"' in l]
    check(len(msgs) == len(frames), "random messages: one JSON line each")
    # Fields that are one data word read as float32 (others are integers or derived).
    float_words = {"position_deg", "torque_Nm", "current_A", "velocity_degps", "pwm_raw", "optical_position_deg",
                   "max_torque_Nm", "safety_factor", "velocity_limit_filter", "feedforward_filter",
                   "inactivity_time_ms", "error_resend_time_ms", "switch_threshold", "position_limit_distance",
                   "error_deadband", "torque_brake"}
    bad = checked = 0
    for f, m in zip(frames, msgs):
        words = list(struct.unpack("<4I", f[4:]))
        if m["words"] != words or m["cmd"] != struct.unpack("<H", f[:2])[0]:
            bad += 1
        for k, v in m["fields"].items():
            if k in float_words and v is not None:
                checked += 1
                if struct.unpack("<I", struct.pack("<f", float(v)))[0] not in words:
                    bad += 1
    check(checked > 3000 and bad == 0,
          "random messages: words and %d float fields read back exactly (%d bad)" % (checked, bad))


def test_nonfinite_json():
    # 0x15 with current NaN (7fc00000) and torque +inf (7f800000).
    cap = b"15 00 10 00 00 00 c0 7f 00 00 80 3f 00 00 00 00 00 00 80 7f"
    rc, out, _ = run("rs485-decode", ["--json"], cap)
    m = json.loads(out.decode().splitlines()[0])["msg"]
    f = m["fields"]
    check(rc == 0 and f["current_A"] is None and f["torque_Nm"] is None, "non-finite floats print as null")
    check(m["nonfinite_words"] == [0, 3], "nonfinite_words lists words 0 and 3")
    check(m["words"] == [0x7FC00000, 0x3F800000, 0, 0x7F800000], "raw words keep the non-finite bits")
    check(f["position_deg"] == 1.0, "finite neighbours intact")


def test_bad_lines():
    cases = [
        (b"0014 00>10 f:1\nzz 00>10\n", "line 2"),
        (b"0014 0010\n", "line 1"),
        (b"0014 00>10 " + b"00 " * 17 + b"\n", "line 1"),
        (b"0014 00>10 f:abc\n", "line 1"),
        (b"# ok\n\n0014 00>10 h:40000\n", "line 3"),
        (b"0014 00>00\n", "implausible"),  # host to host
        (b"0015 10>00 f:1e40\n", "out of float32 range"),
        (b"0015 10>00 u:-1\n", "not a uint32"),
        (b"0015 10>00 u:4294967296\n", "not a uint32"),
        (b"NOT_A_COMMAND 10>00\n", "neither"),
        (b"0015 100>00\n", "bad address pair"),
    ]
    for data, want in cases:
        rc, _, err = run("rs485-encode", [], data)
        check(rc == 1 and want in err, "bad line -> exit 1 with '%s' (rc %d, %s)" % (want, rc, err.strip()))
    rc, out, err = run("rs485-encode", ["--raw"], b"0015 10>00 f:inf f:-inf f:nan u:4294967295\n")
    check(rc == 0 and out.decode().split() == "15 00 10 00 00 00 80 7f 00 00 80 ff 00 00 c0 7f ff ff ff ff".split(),
          "--raw: f:inf / f:-inf / f:nan / u:max encode exactly (%r)" % out)
    check("warning:" in err and "f:inf" in err, "--raw warns about f:inf (%s)" % err.strip())
    rc, out, _ = run("rs485-encode", ["--allow-implausible"], b"0014 00>00\n")
    check(rc == 0 and out.decode().startswith("14 00 00 00"), "--allow-implausible writes it")
    rc, _, err = run("rs485-decode", [], b"14 00 0")
    check(rc == 1 and "odd" in err, "odd hex digits -> exit 1")
    rc, _, err = run("rs485-decode", [], b"14 00\n00 zz")
    check(rc == 1 and "line 2" in err, "non-hex character -> exit 1 with line number")


def test_value_checks():
    """rs485-encode refuses what no actuator should be sent, naming the field; --raw writes it."""
    refused = [
        (b"0015 10>00 f:nan\n", "f:nan"),                              # NaN in any f: token, replies too
        (b"0015 10>00 f:0 f:-inf\n", "f:-inf"),
        (b"0014 00>10 f:inf u:0 f:0 u:0\n", "f:inf"),
        (b"0014 00>10 00 00 c0 7f\n", "position_deg (word 0)"),       # NaN written as bytes
        (b"0014 00>10 f:90 u:0 f:1000 u:0x06d60100\n", "torque_Nm (word 2) = 1000 Nm"),
        (b"0014 00>12 f:90 u:0 f:-30.6 u:0\n", "joint 3's peak torque 30.5 Nm"),
        (b"0014 00>13 f:90 u:0 f:6.81 u:0\n", "joint 4's peak torque 6.8 Nm"),
        (b"0200 00>15 f:0 u:0 f:7 u:0\n", "joint 6's peak torque 6.8 Nm"),
        (b"0010 00>11 f:9972.1 f:9972.1\n", "position_deg (word 0) = 9972.1"),
        (b"0014 00>10 f:-10000 u:0 f:0 u:0\n", "+-9972 deg"),
        (b"0208 00>13 f:nan f:1\n", "max_torque_Nm"),
        (b"0214 00>13 f:50 f:1 f:inf f:200\n", "f:inf"),
        (b"0214 00>13 00 00 48 42 00 00 80 3f 00 00 80 7f\n", "inactivity_time_ms"),
    ]
    for data, want in refused:
        rc, out, err = run("rs485-encode", [], b"0001 00>10\n" + data)
        check(rc == 2 and "line 2" in err and want in err and len(out.split(b"\n")) == 2,
              "refused value -> exit 2 naming '%s', nothing written after it (rc %d, %s)" % (want, rc, err.strip()))
        rc, out, err = run("rs485-encode", ["--raw"], data)
        check(rc == 0 and len(bytes.fromhex(out.decode())) == 20 and "warning:" in err and want in err,
              "--raw writes '%s' with a warning (rc %d, %s)" % (want, rc, err.strip()))
    accepted = [
        b"0014 00>10 f:9972 u:0 f:30.5 u:0x06d60100\n",              # the ends of both ranges
        b"0014 00>13 f:-9972 u:1 f:-6.8 u:0\n",
        b"0200 00>10 f:440.8 u:0xfffffffd f:-30.5 u:0\n",            # 0x200 word 1 is a raw integer
        b"0010 00>16 f:20000 f:20000\n",                              # fingers: no range in jaco/arm.h
        b"0208 00>13 f:20 f:1\n",                                     # a limit the actuator clamps
        b"0015 10>00 f:0.5 f:20000 f:10 f:1000\n",                    # replies are measurements
        b"0014 00>10 f:90 u:0 f:1.5 u:0xffffffff\n",                 # word 3 is Kp/mode/damping
    ]
    for data in accepted:
        rc, out, err = run("rs485-encode", [], data)
        check(rc == 0 and len(bytes.fromhex(out.decode())) == 20 and err == "",
              "in range: %r encodes without a word (rc %d, %s)" % (data, rc, err.strip()))
    rc, out, err = run("rs485-encode", ["--raw"], b"0014 00>00\n")
    check(rc == 0 and out.decode().startswith("14 00 00 00") and "implausible" in err,
          "--raw writes an implausible message with a warning")


def test_write_errors():
    """A full device: every tool exits 3 with a message instead of 0 (/dev/full)."""
    hexcap = open(os.path.join(CAPS, "torque_cycle.hex"), "rb").read()
    many = b"0014 00>10 f:90 u:0 f:1.5 u:0x06d60100\n" * 500  # more than one stdio buffer
    cases = [
        ("rs485-encode", [], many), ("rs485-encode", [], b"0001 00>10\n"), ("rs485-encode", ["--output", "bin"], many),
        ("rs485-decode", [], hexcap), ("rs485-decode", ["--json"], hexcap), ("rs485-decode", [], b""),
        ("rs485-budget", ["--baud", "3000000"], b""), ("rs485-roundtrip", ["--cycles", "2"], b""),
    ]
    for tool in ("rs485-decode", "rs485-encode", "rs485-budget", "rs485-roundtrip"):
        cases.append((tool, ["--help"], b""))
    for tool, args, stdin in cases:
        with open("/dev/full", "wb") as full:
            p = subprocess.run([os.path.join(BIN, tool)] + args, input=stdin, stdout=full,
                               stderr=subprocess.PIPE, timeout=60)
        err = p.stderr.decode(errors="replace")
        check(p.returncode == 3 and "cannot write stdout" in err,
              "%s %s > /dev/full -> exit 3 with a message (rc %d, %s)" % (tool, args, p.returncode, err.strip()))


def test_bad_args():
    for tool, args, opt in [
        ("rs485-decode", ["--framing", "weird"], "--framing"),
        ("rs485-decode", ["--input"], "--input"),
        ("rs485-decode", ["--bogus"], "--bogus"),
        ("rs485-encode", ["--output", "txt"], "--output"),
        ("rs485-encode", ["--framing"], "--framing"),
        ("rs485-budget", ["--baud", "fast"], "--baud"),
        ("rs485-budget", ["--baud", "1000000", "--replies", "4"], "--replies"),
        ("rs485-budget", ["--baud", "1000000", "--format", "7N1"], "--format"),
        ("rs485-budget", [], "--baud"),
        ("rs485-budget", ["--baud", "1000000", "--plan", "0x15"], "--plan"),
        ("rs485-budget", ["--baud", "1000000", "--duplex", "simplex"], "--duplex"),
        ("rs485-budget", ["--baud", "1000000", "--latency-us", "-1"], "--latency-us"),
        ("rs485-budget", ["--baud", "1000000", "--fingers", "3"], "3"),
        ("rs485-roundtrip", ["--cycles", "0"], "--cycles"),
        ("rs485-roundtrip", ["-x"], "-x"),
    ]:
        rc, _, err = run(tool, args)
        check(rc == 2 and opt in err, "%s %s -> exit 2 naming %s (rc %d, %s)" % (tool, args, opt, rc, err.strip()))
    for tool in ("rs485-decode", "rs485-encode", "rs485-budget", "rs485-roundtrip"):
        rc, out, _ = run(tool, ["--help"])
        check(rc == 0 and b"usage:" in out, "%s --help" % tool)
        check(b"Exit: 0" in out and b"2 bad arguments" in out and b"3 stdout could" in out,
              "%s --help lists its exit codes" % tool)


def budget_block(text, plan):
    """The lines of one plan's block in rs485-budget's output."""
    out, inside = [], False
    for line in text.splitlines():
        if line.startswith("plan "):
            inside = line.startswith("plan %s:" % plan)
        elif inside:
            out.append(line.strip())
    return out


def test_budget():
    rc, out, _ = run("rs485-budget", ["--baud", "3000000"])
    text = out.decode()
    b200, b14, brr = budget_block(text, "0x200"), budget_block(text, "0x14"), budget_block(text, "round_robin")
    check(rc == 0, "budget 3 Mbaud: every plan fits (rc %d)" % rc)
    # 0x200: 12 messages, 240 bytes, 0.8 ms half duplex, 7 x 66.7 us full duplex, 1 kHz at most.
    check("bytes/cycle: 240" in b200 and "half duplex: bus time/cycle: 800.0 us" in b200,
          "budget 0x200: 240 bytes, 800 us half duplex")
    check("full duplex: bus time/cycle: 466.7 us" in b200, "budget 0x200: 466.7 us full duplex")
    check("half duplex: max control rate at this baud and margin: 1000 Hz" in b200, "budget 0x200: 1 kHz at most")
    check("half duplex: min baud for this margin: 1500000" in b200, "budget 0x200 min baud 1.5 M")
    check(any(l.startswith("half duplex: headroom: 800.0 us of 1600.0 us allowed; margin 60.0 %") for l in b200),
          "budget 0x200 margin 60 %")
    # 0x14 with three replies: 480 bytes, fits with zero headroom, 500 Hz at most.
    check("bytes/cycle: 480" in b14 and "half duplex: fits: yes" in b14, "budget 0x14 fits, 480 bytes")
    check("half duplex: min baud for this margin: 3000000" in b14, "budget 0x14 min baud 3 M")
    check("half duplex: max control rate at this baud and margin: 500 Hz" in b14, "budget 0x14: 500 Hz at most")
    check("full duplex: bus time/cycle: 1266.7 us" in b14, "budget 0x14: 19 messages full duplex")
    check("bytes/cycle: 280" in brr and "full duplex: bus time/cycle: 600.0 us" in brr,
          "budget round robin: 280 bytes, 9 messages full duplex")
    # The finger round robin: +20 B out, +20 B in per cycle, every plan, each finger at 166.7 Hz.
    rc, out, _ = run("rs485-budget", ["--baud", "3000000", "--fingers"])
    text = out.decode()
    f200, f14, frr = budget_block(text, "0x200"), budget_block(text, "0x14"), budget_block(text, "round_robin")
    check("bytes/cycle: 280" in f200 and "half duplex: bus time/cycle: 933.3 us" in f200,
          "budget --fingers 0x200: 280 bytes, 933.3 us half duplex")
    check("full duplex: bus time/cycle: 533.3 us" in f200, "budget --fingers 0x200: 533.3 us full duplex")
    check("half duplex: max control rate at this baud and margin: 857 Hz" in f200, "budget --fingers 0x200: 857 Hz")
    check("bytes/cycle: 520" in f14 and "half duplex: fits: no" in f14, "budget --fingers 0x14: 520 bytes, no fit")
    check("bytes/cycle: 320" in frr, "budget --fingers round robin: 320 bytes")
    check(rc == 1 and text.count("+ fingers: 0x10 to one finger a cycle") == 3 and "166.7 Hz" in text,
          "budget --fingers: the finger line in every plan, 0x14 does not fit -> exit 1 (rc %d)" % rc)
    rc, out, _ = run("rs485-budget", ["--baud", "3000000"])
    check("+ fingers" not in out.decode(), "budget without --fingers: no finger line")
    rc, out, _ = run("rs485-budget", ["--baud", "2000000"])
    text = out.decode()
    check(rc == 1 and "half duplex: fits: no" in budget_block(text, "0x14"), "budget 2 Mbaud: 0x14 does not fit -> exit 1")
    check("half duplex: fits: yes" in budget_block(text, "0x200"), "budget 2 Mbaud: 0x200 fits")
    rc, out, _ = run("rs485-budget", ["--baud", "2000000", "--plan", "0x200", "--latency-us", "100"])
    text = out.decode()
    check(rc == 0 and "plan 0x14:" not in text and "half duplex: bus time/cycle: 1300.0 us" in text,
          "budget --plan 0x200 at 2 Mbaud, 100 us latency: 1.3 ms, only that plan")
    rc, out, _ = run("rs485-budget", ["--baud", "3000000", "--plan", "0x200", "--duplex", "full", "--rate", "1000"])
    text = out.decode()
    check(rc == 0 and "half duplex" not in text and "full duplex: fits: yes" in text, "budget --duplex full only")
    rc, out, _ = run("rs485-budget", ["--baud", "4000000", "--framing", "framed", "--format", "8E1",
                                      "--replies", "2", "--plan", "0x14"])
    check(rc == 0 and "bytes/cycle: 450" in out.decode() and "bits/cycle: 4950" in out.decode(),
          "budget framed 8E1 2 replies: 450 bytes, 4950 bits")


def test_roundtrip_tool():
    rc, out, err = run("rs485-roundtrip", ["--cycles", "20"])
    text = out.decode()
    check(rc == 0, "roundtrip exit 0 (%s)" % err)
    check(text.count("all identical") == 2, "roundtrip both framings identical")
    check("3 replies raw     480 B/cycle: 3000000 baud (8N1)" in text, "roundtrip min baud line")


def main():
    global BIN, CAPS
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--captures", required=True)
    a = ap.parse_args()
    BIN, CAPS = a.bin, a.captures
    for t in (test_decode_json, test_decode_text_and_reencode, test_encode_golden, test_roundtrip_framings,
              test_random_messages, test_nonfinite_json, test_bad_lines, test_value_checks, test_write_errors,
              test_bad_args, test_budget, test_roundtrip_tool):
        t()
    if FAILURES:
        print("%d check(s) failed" % len(FAILURES))
        return 1
    print("all tool checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
