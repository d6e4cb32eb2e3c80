#!/usr/bin/env python3
"""jaco-plot's output path: every bad -o exits 2 with one line before the log is read
(a log that is not one still gives 2), creates nothing, and a good one writes the file
named and prints that name. Runs with the project's venv (lcm, matplotlib): without them
it fails.

  test_plot_cli.py --plot build/bin/jaco-plot --lcmtypes build/lcmgen/python
"""
import argparse
import os
import shutil
import subprocess
import sys
import tempfile

failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL: " + what)


def run(plot, *args):
    p = subprocess.run([plot] + list(args), capture_output=True, text=True, timeout=120)
    return p.returncode, p.stdout, p.stderr


def make_log(path, lcmtypes):
    sys.path.insert(0, lcmtypes)
    import lcm
    from jaco import fw_joint_state_t
    log = lcm.EventLog(path, "w", overwrite=True)
    for c in range(50):
        m = fw_joint_state_t()
        m.utime, m.cycle, m.state = c * 2000, 100 + c, 4
        m.q_rad = [0.01 * c] * 6
        m.q_ref_rad = [0.01 * c + 0.001] * 6
        m.temperature_cycle = [-1] * 6
        log.write_event(c * 2000, "JACO_FW_JOINTS", m.encode())
    log.close()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--plot", required=True)
    ap.add_argument("--lcmtypes", required=True)
    a = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="jaco-plot-cli-")
    log = os.path.join(tmp, "run.lcmlog")
    make_log(log, a.lcmtypes)
    junk = os.path.join(tmp, "junk.lcmlog")
    with open(junk, "wb") as f:
        f.write(b"not an lcm log\n" * 10)
    afile = os.path.join(tmp, "afile")
    open(afile, "w").close()
    ro = os.path.join(tmp, "ro")
    os.mkdir(ro)
    os.chmod(ro, 0o555)

    bad = [
        (tmp, "is a directory"),
        (os.path.join(tmp, "missing", "dir", "x.png"), "no directory"),
        (os.path.join(afile, "x.png"), "is not a directory"),
        ("/proc/jaco-plot-test.png", "cannot write"),
        (os.path.join(tmp, "x.notaformat"), "cannot write '.notaformat'"),
    ]
    if os.geteuid() != 0:  # root writes anywhere: only where the mode is honoured is this bad
        bad.append((os.path.join(ro, "x.png"), "cannot write"))
    before = sorted(os.listdir(tmp))
    for out, why in bad:
        for src in (log, junk):
            rc, so, se = run(a.plot, src, "-o", out)
            check(rc == 2, "-o %s on %s: exit %d, want 2 (%s)" % (out, os.path.basename(src), rc, se.strip()))
            check(why in se, "-o %s: no '%s' in: %s" % (out, why, se.strip()))
            check(len(se.strip().splitlines()) == 1, "-o %s: not one line: %s" % (out, se))
            check("Traceback" not in se, "-o %s: a traceback" % out)
    check(sorted(os.listdir(tmp)) == before, "a bad -o left files: %s" % sorted(set(os.listdir(tmp)) - set(before)))
    check(not os.path.exists(tmp + ".png"), "-o DIR wrote DIR.png")

    # The default output (LOG.png) is checked too: a log in an unwritable place.
    rc, so, se = run(a.plot, "/proc/self/status")
    check(rc == 2 and "cannot write" in se, "default output under /proc: exit %d: %s" % (rc, se.strip()))

    # Good paths: the file named is the file written and the one printed.
    for name, magic in (("plain", b"\x89PNG\r\n\x1a\n"), ("x.png", b"\x89PNG\r\n\x1a\n"),
                        ("x.PNG", b"\x89PNG\r\n\x1a\n"), ("x.svg", b"<?xml"), ("x.pdf", b"%PDF")):
        out = os.path.join(tmp, "good", name)
        os.makedirs(os.path.dirname(out), exist_ok=True)
        rc, so, se = run(a.plot, log, "-o", out)
        check(rc == 0, "-o %s: exit %d: %s" % (name, rc, se.strip()))
        check(("jaco-plot: wrote %s " % out) in so, "-o %s: printed %r" % (name, so))
        ok = os.path.isfile(out) and open(out, "rb").read(len(magic)) == magic
        check(ok, "-o %s: not written as %r" % (name, magic))
    check(not os.path.exists(os.path.join(tmp, "good", "plain.png")), "-o plain wrote plain.png")
    # An existing file is replaced.
    rc, so, se = run(a.plot, log, "-o", os.path.join(tmp, "good", "x.png"))
    check(rc == 0, "rewrite x.png: exit %d" % rc)

    # The log's own errors stay exit 1, after a good -o.
    rc, so, se = run(a.plot, os.path.join(tmp, "nope.lcmlog"), "-o", os.path.join(tmp, "n.png"))
    check(rc == 1 and "no such file" in se, "missing log: exit %d: %s" % (rc, se.strip()))

    os.chmod(ro, 0o755)
    shutil.rmtree(tmp)
    if os.path.exists(tmp + ".png"):
        os.unlink(tmp + ".png")
    if failures:
        print("%d failed" % len(failures))
        return 1
    print("jaco-plot: every bad -o refused before the log is read")
    return 0


if __name__ == "__main__":
    sys.exit(main())
