#!/usr/bin/env python3
"""Size report of a Cortex-M image from its GNU ld map file: text, data and
bss per module (the library or object file each input section came from),
after --gc-sections, so it counts only what the image holds.

usage: mcu_size_report.py MAP [--title NAME]
Exit codes: 0 report printed, 1 the map has no memory map section, 2 usage
or the map cannot be read."""
import argparse
import os
import re
import sys
from collections import defaultdict

SECTION_RE = re.compile(r"^ (\.[\w.$]+|COMMON)\s*(0x[0-9a-f]+\s+0x[0-9a-f]+\s+(.+))?$")
CONT_RE = re.compile(r"^\s+(0x[0-9a-f]+)\s+(0x[0-9a-f]+)\s+(.+)$")


def kind_of(name):
    if name.startswith((".text", ".rodata", ".isr_vector", ".ARM.ex", ".init", ".fini")):
        return "text"
    if name.startswith(".data"):
        return "data"
    if name.startswith((".bss", "COMMON", ".stack", ".noinit")):
        return "bss"
    return None


def module_of(src):
    src = src.strip()
    m = re.match(r"(.*?)\((.*)\)$", src)
    lib = os.path.basename(m.group(1) if m else src)
    if lib.startswith("lib") and lib.endswith(".a"):
        lib = lib[3:-2]
    elif lib.endswith(".obj") or lib.endswith(".o"):
        lib = "app:" + re.sub(r"\.c\.o(bj)?$", "", lib)
    return lib


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("map")
    ap.add_argument("--title", default=None)
    a = ap.parse_args()
    try:
        lines = open(a.map, encoding="utf-8", errors="replace").read().splitlines()
    except OSError as e:
        print(f"mcu_size_report: cannot read {a.map}: {e.strerror}", file=sys.stderr)
        return 2
    try:
        start = lines.index("Linker script and memory map")
    except ValueError:
        print(f"mcu_size_report: {a.map} has no memory map", file=sys.stderr)
        return 1
    sizes = defaultdict(lambda: {"text": 0, "data": 0, "bss": 0})
    pending = None
    for line in lines[start:]:
        if line.startswith("/DISCARD/"):
            break
        m = SECTION_RE.match(line)
        if m:
            pending = m.group(1)
            if m.group(2):
                addr, size, src = m.group(2).split(None, 2)
                k = kind_of(pending)
                if k and int(addr, 16) != 0:
                    sizes[module_of(src)][k] += int(size, 16)
                pending = None
            continue
        if pending:
            m = CONT_RE.match(line)
            if m:
                k = kind_of(pending)
                if k and int(m.group(1), 16) != 0:
                    sizes[module_of(m.group(3))][k] += int(m.group(2), 16)
            pending = None
    rows = sorted(sizes.items(), key=lambda kv: -(kv[1]["text"] + kv[1]["data"] + kv[1]["bss"]))
    title = a.title or os.path.basename(a.map)
    print(f"size report {title} (bytes; text = code + read-only data, flash = text + data)")
    print(f"  {'module':34s} {'text':>9s} {'data':>8s} {'bss':>9s}")
    tot = {"text": 0, "data": 0, "bss": 0}
    for mod, s in rows:
        if s["text"] + s["data"] + s["bss"] == 0:
            continue
        print(f"  {mod:34s} {s['text']:9d} {s['data']:8d} {s['bss']:9d}")
        for k in tot:
            tot[k] += s[k]
    print(f"  {'total':34s} {tot['text']:9d} {tot['data']:8d} {tot['bss']:9d}"
          f"   flash {tot['text'] + tot['data']}, RAM {tot['data'] + tot['bss']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
