#!/usr/bin/env python3
"""docs/bringup.md's troubleshooting table names every reason jaco-fw can print.

The names are read from jc_reason_name in safety_names.c; each must be the first
cell of a table row (| `NAME` | ...). DISCOVERY_TIMEOUT's row must name the baud,
the framing, power and wiring. Exit 0 when all hold, 1 with the list otherwise.
"""
import re
import sys


def reason_names(names_c):
    text = open(names_c, encoding="utf-8").read()
    body = re.search(r"jc_reason_name\s*\(\s*jc_reason\s+\w+\s*\)\s*\{(.*?)\n\}", text, re.S)
    if not body:
        sys.exit("cannot find jc_reason_name in " + names_c)
    return re.findall(r'case\s+JC_REASON_\w+\s*:\s*return\s+"([A-Z0-9_]+)"', body.group(1))


def table_rows(doc):
    rows = {}
    for line in open(doc, encoding="utf-8"):
        m = re.match(r"\|\s*`([A-Z0-9_]+)`\s*\|(.*)$", line)
        if m:
            rows[m.group(1)] = m.group(2)
    return rows


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: test_bringup_doc.py safety_names.c docs/bringup.md")
    names = reason_names(sys.argv[1])
    rows = table_rows(sys.argv[2])
    problems = []
    # The enum has more than 30 reasons: fewer parsed means the parser broke.
    if len(names) < 30:
        problems.append("only %d reason names parsed from %s" % (len(names), sys.argv[1]))
    for n in names:
        if n not in rows:
            problems.append("reason %s has no row in %s" % (n, sys.argv[2]))
    dt = rows.get("DISCOVERY_TIMEOUT", "").lower()
    for word in ("baud", "framing", "power", "wiring"):
        if word not in dt:
            problems.append("DISCOVERY_TIMEOUT's row does not name the %s" % word)
    for p in problems:
        print(p)
    print("%d reasons, %d rows, %d problems" % (len(names), len(rows), len(problems)))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
