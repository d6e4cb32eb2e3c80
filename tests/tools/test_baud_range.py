#!/usr/bin/env python3
"""One bus baud range for every program (rs485_proto's RS_BAUD_MIN / RS_BAUD_MAX in
rs485/rs_link.h): jaco-fw, jaco-hostsim, rs485-budget, rs485-sniff (--baud and
--baud-candidates), the capture file's baud line and jaco-uart-bridge (its own test,
test_uart_bridge.py). At each end the rate passes the option check and one beyond it is
a bad argument (exit 2) naming the range. The ends are read from the header, so the
test follows the one definition."""
import argparse
import os
import re
import subprocess
import sys
import tempfile

FAILURES = []


def check(cond, what):
    if not cond:
        FAILURES.append(what)
        print("FAIL:", what)
    return cond


def run(tool, args, stdin=b""):
    p = subprocess.run([os.path.join(BIN, tool)] + args, input=stdin, stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE, timeout=60)
    return p.returncode, p.stdout.decode(errors="replace"), p.stderr.decode(errors="replace")


def header_range(path):
    text = open(path).read()
    lo = re.search(r"#define RS_BAUD_MIN (\d+)u", text)
    hi = re.search(r"#define RS_BAUD_MAX (\d+)u", text)
    if not check(lo and hi, "RS_BAUD_MIN and RS_BAUD_MAX defined in %s" % path):
        sys.exit(1)
    return int(lo.group(1)), int(hi.group(1))


def main():
    global BIN
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--header", required=True)
    a = ap.parse_args()
    BIN = a.bin
    lo, hi = header_range(a.header)
    check((lo, hi) == (1200, 12000000), "the range is [1200, 12 M] as documented (%d, %d)" % (lo, hi))
    rng = "[%d, %d]" % (lo, hi)
    d = tempfile.mkdtemp(prefix="baud-range-")
    missing = os.path.join(d, "no-such-tty")
    ends = [(lo - 1, False), (lo, True), (hi, True), (hi + 1, False)]
    for baud, good in ends:
        b = str(baud)
        # jaco-fw: --print-config shows the accepted rate without touching a bus.
        rc, out, err = run("jaco-fw", ["--baud", b, "--print-config"])
        if good:
            check(rc == 0 and re.search(r"^baud = %d$" % baud, out, re.M), "jaco-fw --baud %s accepted (rc %d)" % (b, rc))
        else:
            check(rc == 2 and rng in err, "jaco-fw --baud %s -> exit 2 naming %s (rc %d, %s)" % (b, rng, rc, err.strip()))
        # jaco-hostsim: a short realtime run at the rate, or a bad argument.
        rc, _, err = run("jaco-hostsim", ["--link", os.path.join(d, "link%d" % baud), "--baud", b, "--duration", "0.02"])
        if good:
            check(rc == 0, "jaco-hostsim --baud %s runs (rc %d, %s)" % (b, rc, err.strip()[-200:]))
        else:
            check(rc == 2 and rng in err, "jaco-hostsim --baud %s -> exit 2 naming %s (rc %d, %s)" % (b, rng, rc, err.strip()))
        # rs485-budget: 0 or 1 (fits or not) at the ends.
        rc, out, err = run("rs485-budget", ["--baud", b, "--plan", "0x200"])
        if good:
            check(rc in (0, 1) and out.startswith("%d baud" % baud), "rs485-budget --baud %s accepted (rc %d)" % (b, rc))
        else:
            check(rc == 2 and rng in err, "rs485-budget --baud %s -> exit 2 naming %s (rc %d, %s)" % (b, rng, rc, err.strip()))
        # rs485-sniff: past the options the missing device is a device error (3).
        for args in (["--baud", b], ["--baud", "auto", "--baud-candidates", "3000000,%s" % b]):
            rc, _, err = run("rs485-sniff", ["--device", missing] + args)
            if good:
                check(rc == 3 and missing in err, "rs485-sniff %s accepted, then no device (rc %d)" % (args, rc))
            else:
                check(rc == 2 and rng in err, "rs485-sniff %s -> exit 2 naming %s (rc %d, %s)" % (args, rng, rc, err.strip()))
        # The capture file's baud line (rs485-decode --input capture).
        cap = ("# rs485-capture 1\nbaud %d\nframing raw\n" % baud).encode()
        rc, _, err = run("rs485-decode", ["--input", "capture"], cap)
        if good:
            check(rc == 0, "capture 'baud %s' read (rc %d, %s)" % (b, rc, err.strip()))
        else:
            check(rc == 1 and "line 2" in err and rng in err, "capture 'baud %s' -> exit 1 naming line 2 and %s (rc %d, %s)"
                  % (b, rng, rc, err.strip()))
    if FAILURES:
        print("%d check(s) failed" % len(FAILURES))
        return 1
    print("baud range checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
