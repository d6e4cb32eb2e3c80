#!/usr/bin/env python3
"""jaco-fault-campaign: many jaco-fault-seed runs in parallel, and the table of their results.

usage: jaco-fault-campaign --seeds SPEC --out DIR [-j N] [--bin DIR] [--seed-tool PATH]
                           [--brake-decel DEG_S2] [--reply-timeout-ms MS] [--timeout S]
                           [--arm full|modelled] [--fw-config FILE|none]
       jaco-fault-campaign --merge DIR

SPEC is a list of seeds and ranges, e.g. 1-1000 or 1-40,77,200-210. Each seed runs as its own
command line (jaco-fault-seed --seed N --out DIR ...) in a pool of N worker processes (default:
the CPU count); each writes DIR/seed-N.json. The merge step (run after the seeds, or alone with
--merge, e.g. over files written by GNU parallel or a Slurm job array: docs/campaign.md) reads
every DIR/seed-*.json (after a run: those of its seeds) and prints the table fault kind x outcome, then each violating seed with
its replay command line.

Outcomes: ridden (no jaco-fw fault, allowed), fault (a named fault), false_alarm (a fault with
nothing injected), violation (a check failed: limits, setpoint, mode, stop, named), error (the
run itself failed).

Exit status: 0 no violation, 1 a violation, 2 bad arguments or unusable paths (nothing run),
3 no violation but some seeds could not run (or no result files to merge).
"""
import argparse
import concurrent.futures
import glob
import json
import os
import subprocess
import sys

OUTCOMES = ["ridden", "fault", "false_alarm", "violation", "error"]
CHECKS = ["limits", "setpoint", "mode", "stop", "named"]


def parse_seeds(spec):
    seeds = []
    for part in spec.split(","):
        part = part.strip()
        if not part:
            raise ValueError("empty item in '%s'" % spec)
        if "-" in part:
            lo, hi = part.split("-", 1)
            lo, hi = int(lo), int(hi)
            if lo < 0 or hi < lo:
                raise ValueError("bad range '%s'" % part)
            if hi - lo > 10000000:
                raise ValueError("range '%s' too large" % part)
            seeds.extend(range(lo, hi + 1))
        else:
            v = int(part)
            if v < 0:
                raise ValueError("negative seed '%s'" % part)
            seeds.append(v)
    return sorted(set(seeds))


def run_one(cmd):
    """Worker: one seed's command line; returns (exit code, its output)."""
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True)
    return p.returncode, p.stdout


def merge(out, seeds=None):
    """The table over DIR/seed-*.json (only those of seeds when given)."""
    if seeds is None:
        files = sorted(glob.glob(os.path.join(out, "seed-*.json")),
                       key=lambda f: int(os.path.basename(f)[5:-5]) if os.path.basename(f)[5:-5].isdigit() else -1)
    else:
        files = [p for p in (os.path.join(out, "seed-%d.json" % s) for s in seeds) if os.path.exists(p)]
        missing = len(seeds) - len(files)
        if missing:
            print("jaco-fault-campaign: %d of %d seeds left no result" % (missing, len(seeds)))
    rows, bad, unreadable = {}, [], []
    per_check = {c: 0 for c in CHECKS}
    for path in files:
        try:
            with open(path) as fh:
                r = json.load(fh)
            kind = r["picks"]["fault"]["kind"]
            outcome = r["outcome"]
        except (OSError, ValueError, KeyError, TypeError):
            unreadable.append(path)
            continue
        row = rows.setdefault(kind, {o: 0 for o in OUTCOMES})
        row[outcome] = row.get(outcome, 0) + 1
        if outcome in ("violation", "error"):
            bad.append(r)
        for c in r.get("violations", []):
            per_check[c] = per_check.get(c, 0) + 1
    if not files:
        print("jaco-fault-campaign: no seed-*.json in %s" % out)
        return 3
    width = max([len("fault kind")] + [len(k) for k in rows])
    print("%-*s %6s " % (width, "fault kind", "seeds") + " ".join("%11s" % o for o in OUTCOMES))
    total = {o: 0 for o in OUTCOMES}
    for kind in sorted(rows):
        row = rows[kind]
        n = sum(row.values())
        for o in OUTCOMES:
            total[o] += row[o]
        print("%-*s %6d " % (width, kind, n) + " ".join("%11d" % row[o] for o in OUTCOMES))
    print("%-*s %6d " % (width, "total", sum(total.values())) + " ".join("%11d" % total[o] for o in OUTCOMES))
    print("violations by check: " + ", ".join("%s %d" % (c, per_check[c]) for c in CHECKS))
    for r in bad:
        what = r.get("error") or ", ".join(r.get("violations", []))
        first = ""
        for c in r.get("violations", []):
            first = (r["checks"][c]["first"] or [""])[0]
            break
        print("seed %d %s (%s): %s%s" % (r["seed"], r["outcome"], r.get("fault_spec") or "none", what,
                                        ": " + first if first else ""))
        print("  replay: " + r["replay"])
    for path in unreadable:
        print("unreadable: %s" % path)
    if total["violation"]:
        return 1
    if total["error"] or unreadable:
        return 3
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(prog="jaco-fault-campaign", description=__doc__.split("\n\n")[0],
                                 epilog="Exit: 0 no violation, 1 violation, 2 bad arguments/paths, "
                                        "3 seeds that could not run. docs/campaign.md")
    ap.add_argument("--seeds", help="seeds to run: N, A-B, lists of both (1-1000, 1-40,77)")
    ap.add_argument("--out", help="result directory (created if missing)")
    ap.add_argument("-j", "--jobs", type=int, default=os.cpu_count() or 1, help="worker processes (default: CPUs)")
    ap.add_argument("--merge", metavar="DIR", help="only merge DIR/seed-*.json and print the table")
    ap.add_argument("--bin", default=None, help="directory of jaco-hostsim and jaco-fw (default: this tool's own)")
    ap.add_argument("--seed-tool", default=None, help="jaco-fault-seed to run (default: beside this tool)")
    ap.add_argument("--brake-decel", type=float, default=None, help="passed to jaco-fault-seed")
    ap.add_argument("--reply-timeout-ms", type=float, default=None, help="passed to jaco-fault-seed")
    ap.add_argument("--timeout", type=float, default=None, help="passed to jaco-fault-seed")
    ap.add_argument("--arm", default=None, help="passed to jaco-fault-seed")
    ap.add_argument("--fw-config", default=None, help="passed to jaco-fault-seed")
    ap.add_argument("--quiet", action="store_true", help="print only failing seeds while running")
    a = ap.parse_args(argv)
    if a.merge:
        if a.seeds or a.out:
            ap.error("--merge takes no --seeds/--out")
        if not os.path.isdir(a.merge):
            ap.error("--merge %s is not a directory" % a.merge)
        return merge(a.merge)
    if not a.seeds or not a.out:
        ap.error("--seeds and --out are required (or --merge DIR)")
    try:
        seeds = parse_seeds(a.seeds)
    except ValueError as e:
        ap.error("--seeds: %s" % e)
    if a.jobs < 1:
        ap.error("-j must be >= 1")
    here = os.path.dirname(os.path.abspath(__file__))
    tool = a.seed_tool or os.path.join(here, "jaco-fault-seed")
    if not os.path.isfile(tool):
        alt = os.path.join(here, "jaco-fault-seed.py")
        if a.seed_tool is None and os.path.isfile(alt):
            tool = alt
        else:
            ap.error("seed tool %s not found (--seed-tool)" % tool)
    out = os.path.abspath(a.out)
    if os.path.exists(out) and not os.path.isdir(out):
        ap.error("--out %s exists and is not a directory" % out)
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as e:
        ap.error("--out %s: %s" % (out, e.strerror))
    if not os.access(out, os.W_OK | os.X_OK):
        ap.error("--out %s is not writable" % out)
    base = [sys.executable, tool, "--out", out]
    if a.bin:
        base += ["--bin", os.path.abspath(a.bin)]
    for opt, v in (("--brake-decel", a.brake_decel), ("--reply-timeout-ms", a.reply_timeout_ms),
                   ("--timeout", a.timeout)):
        if v is not None:
            base += [opt, "%g" % v]
    for opt, v in (("--arm", a.arm), ("--fw-config", a.fw_config)):
        if v is not None:
            base += [opt, v]
    # A quick argument check on one seed before the pool: a bad --bin fails once, not N times.
    rc, text = run_one(base + ["--seed", str(seeds[0]), "--dry-run"])
    if rc != 0:
        sys.stderr.write(text)
        return 2
    with concurrent.futures.ProcessPoolExecutor(max_workers=a.jobs) as pool:
        futs = {pool.submit(run_one, base + ["--seed", str(s)]): s for s in seeds}
        for fut in concurrent.futures.as_completed(futs):
            rc, text = fut.result()
            if rc == 2:
                sys.stderr.write(text)
            if not a.quiet or rc != 0:
                sys.stdout.write(text)
                sys.stdout.flush()
    print()
    rc = merge(out, seeds)
    if rc == 0 and len(glob.glob(os.path.join(out, "seed-*.json"))) < len(seeds):
        rc = 3
    return rc


if __name__ == "__main__":
    sys.exit(main())
