#!/usr/bin/env python3
"""Reduces hostsim command records to what the simulator received, format aside.

    record_normalise.py A.jsonl [B.jsonl]

Reads a record in the text format of docs/text-format.md ({"t":..,"mode":..,"msg":{..}})
or in the earlier hostsim layout ({"t":..,"addr":"0x10","cmd":"0x14",..,"words":[..]}) and
prints one line per message: t, destination address, command, mode, the four data words.
With two files, compares them that way and exits 1 at the first difference (0 if equal).
Also compares two LCM logs (.lcmlog) event by event, channel and payload, without the
event timestamps (wall time, different in every run).
"""
import json
import struct
import sys


def normalise_line(line):
    r = json.loads(line)
    if "msg" in r:
        m = r["msg"]
        return (r["t"], m["dst"], m["cmd"], r.get("mode"), tuple(m["words"]))
    return (r["t"], int(r["addr"], 16), int(r["cmd"], 16), r.get("mode"), tuple(r["words"]))


def records(path):
    with open(path) as f:
        for n, line in enumerate(f, 1):
            if line.strip():
                yield n, normalise_line(line)


def lcm_events(path):
    # LCM event log: big-endian sync 0xEDA1DA01, event number, timestamp (us), channel
    # length, data length, channel, data.
    with open(path, "rb") as f:
        data = f.read()
    pos = 0
    while pos < len(data):
        sync, num, _utime, clen, dlen = struct.unpack_from(">IqqII", data, pos)
        if sync != 0xEDA1DA01:
            raise ValueError("%s: bad sync at byte %d" % (path, pos))
        pos += 28
        yield num, data[pos:pos + clen], data[pos + clen:pos + clen + dlen]
        pos += clen + dlen


def compare(a_iter, b_iter, what):
    n = 0
    a_list, b_list = list(a_iter), list(b_iter)
    for x, y in zip(a_list, b_list):
        if x[1:] != y[1:]:
            print("%s: first difference at item %d:\n  %s\n  %s" % (what, n + 1, x, y))
            return 1
        n += 1
    if len(a_list) != len(b_list):
        print("%s: lengths differ: %d vs %d" % (what, len(a_list), len(b_list)))
        return 1
    print("%s: %d items identical" % (what, n))
    return 0


def main(argv):
    if len(argv) == 2:
        for _, r in records(argv[1]):
            print(json.dumps(r))
        return 0
    if len(argv) != 3:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    a, b = argv[1], argv[2]
    if a.endswith(".lcmlog"):
        return compare(lcm_events(a), lcm_events(b), "lcm events (channel, payload)")
    return compare(((n,) + r for n, r in records(a)), ((n,) + r for n, r in records(b)),
                   "records (t, addr, cmd, mode, words)")


if __name__ == "__main__":
    sys.exit(main(sys.argv))
