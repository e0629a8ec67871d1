#!/usr/bin/python3
"""mutate.py: the mutation harness of issue 20 (run it through tools/mutate.sh).

Applies the mutations of tools/mutations.txt one at a time: replaces one exact piece of text in
one source file, rebuilds only what changed (cmake --build BUILD --target spoutflow_tests
spoutflow), runs the tests that should catch the bug (a Catch2 test spec for
BUILD/tests/spoutflow_tests and/or a ctest -R regex) under a time limit, restores the file byte
for byte, and prints one row per mutation: killed, survived, build-broken, timeout or broken
(the catalogue entry's text does not occur exactly once). Exit status 1 if any mutation
survived (or was broken/timed out), 0 if all were killed, 2 on a usage error.

Not for CI: every mutation is an incremental rebuild (a kernel header recompiles most of the
engine and the tests). perf/RESULTS.md records the measured kill rate and times.
"""
import argparse
import os
import re
import shlex
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
KEYS = ("id", "file", "bug", "find", "replace", "catch", "ctest")


def parse_catalogue(path):
    """Entries separated by blank lines; 'key: value' lines (the value is the rest of the line
    after ': ', kept verbatim); '#' lines are comments. find/replace are one line each."""
    entries, cur, errors = [], {}, []
    with open(path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    for n, line in enumerate(lines + [""], 1):
        if line.startswith("#"):
            continue
        if not line.strip():
            if cur:
                entries.append(cur)
                cur = {}
            continue
        m = re.match(r"([a-z]+):(?: (.*))?$", line)
        if not m or m.group(1) not in KEYS:
            errors.append(f"{path}:{n}: not 'key: value' with a key of {', '.join(KEYS)}: {line!r}")
            continue
        if m.group(1) in cur:
            errors.append(f"{path}:{n}: {m.group(1)} given twice in one entry")
        cur[m.group(1)] = m.group(2) or ""
        cur.setdefault("_line", n)
    ids = set()
    for e in entries:
        for k in ("id", "file", "bug", "find", "replace"):
            if not e.get(k):
                errors.append(f"{path}:{e['_line']}: entry {e.get('id', '?')} has no {k}")
        if not e.get("catch") and not e.get("ctest"):
            errors.append(f"{path}:{e['_line']}: entry {e.get('id', '?')} names no tests (catch: or ctest:)")
        if e.get("id") in ids:
            errors.append(f"{path}:{e['_line']}: id {e['id']} used twice")
        ids.add(e.get("id"))
    return entries, errors


class Interrupted(Exception):
    pass


class Restorer:
    """Keeps the original bytes of the file being mutated and puts them back on exit or signal."""

    def __init__(self):
        self.path, self.data = None, None

    def arm(self, path, data):
        self.path, self.data = path, data

    def restore(self):
        if self.path is not None:
            with open(self.path, "wb") as f:
                f.write(self.data)
            self.path, self.data = None, None


CHILD = [None]   # the process group running now, killed on a signal


def run(cmd, timeout, log, env=None, cwd=ROOT):
    """Runs cmd in its own process group; on timeout the whole group is killed (rc 124)."""
    t0 = time.monotonic()
    p = subprocess.Popen(cmd, cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                         start_new_session=True)
    CHILD[0] = p
    try:
        out, _ = p.communicate(timeout=timeout)
        rc = p.returncode
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        out, _ = p.communicate()
        rc = 124
    finally:
        CHILD[0] = None
    out = out.decode(errors="replace")
    with open(log, "a", encoding="utf-8") as f:
        f.write(f"$ {' '.join(shlex.quote(c) for c in cmd)}\n{out}\n[rc {rc}, {time.monotonic() - t0:.1f} s]\n")
    return rc, out


def catch_failures(xml_text):
    try:
        root = ET.fromstring(xml_text)
    except ET.ParseError:
        return None
    failed = []
    for tc in root.iter("TestCase"):
        res = tc.find("OverallResult")
        if res is not None and res.get("success") == "false":
            failed.append(tc.get("name"))
    return failed


def test_env():
    env = dict(os.environ)
    env.setdefault("OMP_NUM_THREADS", "2")
    env.setdefault("OMP_PROC_BIND", "false")
    return env


def run_tests(e, args, log):
    """(outcome, failed-test text) for the entry's tests on the current build."""
    failed, deadline = [], time.monotonic() + args.timeout
    if args.full:
        rc, out = run(["ctest", "--test-dir", args.build, "--timeout", str(args.timeout)],
                      args.timeout + 60, log, env=test_env())
        if rc == 124:
            return "timeout", "ctest (full)"
        names = re.findall(r"^\s*\d+ - (\S+) \((?:Failed|Timeout|SEGFAULT|Subprocess aborted|Exception)", out, re.M)
        if rc != 0:
            return "killed", ", ".join(names) or f"ctest rc {rc}"
        return "survived", ""
    if e.get("catch"):
        exe = os.path.join(args.build, "tests", "spoutflow_tests")
        xml = os.path.join(args.build, "mutate-catch.xml")
        if os.path.exists(xml):
            os.remove(xml)
        cmd = [exe] + shlex.split(e["catch"]) + ["--reporter", "xml", "--out", xml]
        rc, out = run(cmd, max(1, deadline - time.monotonic()), log, env=test_env())
        if rc == 124:
            return "timeout", "spoutflow_tests " + e["catch"]
        try:
            with open(xml, encoding="utf-8", errors="replace") as f:
                names = catch_failures(f.read())
        except OSError:
            names = None
        if names is None:   # crashed mid-run: no complete XML
            failed.append(f"spoutflow_tests crashed (rc {rc}) in {e['catch']}")
        elif names:
            failed.extend(names)
        elif "No test cases matched" in out or ("<TestCase" not in open(xml, errors="replace").read()):
            return "broken", "the catch: spec matches no test"
        elif rc != 0:
            failed.append(f"spoutflow_tests rc {rc}")
    if e.get("ctest") and not failed:
        left = deadline - time.monotonic()
        if left <= 1:
            return "timeout", "no time left for ctest -R " + e["ctest"]
        rc, out = run(["ctest", "--test-dir", args.build, "-R", e["ctest"], "--timeout", str(int(left))],
                      left + 30, log, env=test_env())
        if rc == 124 or re.search(r"\(Timeout\)", out):
            return "timeout", "ctest -R " + e["ctest"]
        if re.search(r"No tests were found", out):
            return "broken", "the ctest: regex matches no test"
        names = re.findall(r"^\s*\d+ - (\S+) \(", out, re.M)
        if rc != 0:
            failed.extend(names or [f"ctest rc {rc}"])
    return ("killed", ", ".join(failed)) if failed else ("survived", "")


def build(args, log):
    rc, out = run(["cmake", "--build", args.build, "--target", "spoutflow_tests", "spoutflow", "-j", str(args.jobs)],
                  args.build_timeout, log)
    return rc


def main():
    ap = argparse.ArgumentParser(prog="tools/mutate.sh", description=__doc__.split("\n\n")[1],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--only", help="comma-separated ids to run (default: all)")
    ap.add_argument("--build", default="build/release", help="configured build folder (default build/release)")
    ap.add_argument("--catalogue", default="tools/mutations.txt", help="default tools/mutations.txt")
    ap.add_argument("--full", action="store_true", help="run the whole ctest suite per mutation (slow; for the record)")
    ap.add_argument("--list", action="store_true", help="list the catalogue (and check each find text occurs once)")
    ap.add_argument("--baseline", action="store_true",
                    help="first run each selected entry's tests on the unmutated build (they must pass)")
    ap.add_argument("--timeout", type=int, default=180, help="seconds for one mutation's tests (default 180)")
    ap.add_argument("--build-timeout", type=int, default=1800, help="seconds for one rebuild (default 1800)")
    ap.add_argument("--jobs", type=int, default=2, help="build jobs (default 2)")
    ap.add_argument("--no-final-rebuild", action="store_true",
                    help="leave the build as the last mutation left it (sources are restored either way)")
    ap.add_argument("--log", default=None, help="build and test output (default BUILD/mutate.log)")
    args = ap.parse_args()
    os.chdir(ROOT)
    entries, errors = parse_catalogue(args.catalogue)
    if errors:
        print("\n".join(errors), file=sys.stderr)
        return 2
    if args.only:
        want = args.only.split(",")
        unknown = [w for w in want if w not in {e["id"] for e in entries}]
        if unknown:
            print(f"mutate: unknown id(s): {', '.join(unknown)} (see --list)", file=sys.stderr)
            return 2
        entries = [e for e in entries if e["id"] in want]

    def occurrences(e):
        try:
            with open(e["file"], encoding="utf-8") as f:
                return f.read().count(e["find"])
        except OSError:
            return -1

    if args.list:
        for e in entries:
            n = occurrences(e)
            state = "" if n == 1 else f"  [BROKEN: find text occurs {n} times]" if n >= 0 else "  [BROKEN: no such file]"
            exe = os.path.join(args.build, "tests", "spoutflow_tests")
            if e.get("catch") and os.access(exe, os.X_OK):
                lst = subprocess.run([exe, "--list-test-names-only"] + shlex.split(e["catch"]), cwd=ROOT,
                                     stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, env=test_env())
                matched = [l for l in lst.stdout.decode(errors="replace").splitlines() if l.strip()]
                state += f"  [catch: {len(matched)} test(s)]" if matched else "  [BROKEN: the catch: spec matches no test]"
            tests = " ".join(x for x in (e.get("catch", ""), ("ctest -R " + e["ctest"]) if e.get("ctest") else "") if x)
            print(f"{e['id']:28s} {e['file']}{state}\n    {e['bug']}\n    tests: {tests}")
        print(f"{len(entries)} mutations")
        return 0

    if not os.path.isdir(args.build):
        print(f"mutate: no build folder {args.build} (cmake --preset release first)", file=sys.stderr)
        return 2
    log = args.log or os.path.join(args.build, "mutate.log")
    open(log, "w").close()
    dirty = [e["file"] for e in entries
             if subprocess.run(["git", "diff", "--quiet", "--", e["file"]], cwd=ROOT).returncode != 0]
    if dirty:
        print(f"mutate: uncommitted changes in {', '.join(sorted(set(dirty)))}: commit or stash them first "
              "(the harness checks that each file ends as git has it)", file=sys.stderr)
        return 2

    restorer = Restorer()

    def on_signal(signum, frame):
        restorer.restore()
        if CHILD[0] is not None:
            try:
                os.killpg(CHILD[0].pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        print(f"\nmutate: signal {signum}: source restored; the table below stops there", file=sys.stderr)
        raise Interrupted()

    for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(s, on_signal)

    print(f"mutate: {len(entries)} mutation(s), build {args.build}, tests limited to {args.timeout} s each; log {log}",
          flush=True)
    if build(args, log) != 0:
        print("mutate: the unmutated tree does not build; see the log", file=sys.stderr)
        return 2
    if args.baseline:
        for e in entries:
            outcome, why = run_tests(e, args, log)
            if outcome != "survived":
                print(f"mutate: baseline: {e['id']}'s tests do not pass unmutated ({outcome}: {why})", file=sys.stderr)
                return 2
        print("mutate: baseline: every selected entry's tests pass unmutated", flush=True)

    rows, interrupted = [], False
    try:
        for e in entries:
            t0 = time.monotonic()
            path = e["file"]
            with open(path, "rb") as f:
                original = f.read()
            text = original.decode("utf-8")
            n = text.count(e["find"])
            if n != 1:
                rows.append((e["id"], "broken", 0.0, 0.0, f"find text occurs {n} times in {path}"))
                print(f"  {e['id']}: broken (find text occurs {n} times)", flush=True)
                continue
            restorer.arm(path, original)
            with open(path, "wb") as f:
                f.write(text.replace(e["find"], e["replace"]).encode("utf-8"))
            with open(log, "a") as f:
                f.write(f"\n===== {e['id']}: {e['bug']}\n")
            rc = build(args, log)
            tb = time.monotonic() - t0
            if rc != 0:
                outcome, why = "build-broken", f"cmake --build rc {rc}"
            else:
                outcome, why = run_tests(e, args, log)
            restorer.restore()
            rows.append((e["id"], outcome, tb, time.monotonic() - t0 - tb, why))
            print(f"  {e['id']}: {outcome} (build {tb:.0f} s, tests {rows[-1][3]:.0f} s) {why}", flush=True)
    except Interrupted:
        interrupted = True
    finally:
        restorer.restore()
    unclean = [f for f in sorted({e["file"] for e in entries})
               if subprocess.run(["git", "diff", "--quiet", "--", f], cwd=ROOT).returncode != 0]
    if not args.no_final_rebuild and not interrupted:
        print("mutate: rebuilding the unmutated tree", flush=True)
        try:
            build(args, log)
        except Interrupted:
            interrupted = True

    print(f"\n{'id':28s} {'outcome':13s} {'build s':>8s} {'tests s':>8s}  failed test / note")
    for r in rows:
        print(f"{r[0]:28s} {r[1]:13s} {r[2]:8.0f} {r[3]:8.0f}  {r[4]}")
    counted = [r for r in rows if r[1] in ("killed", "survived", "timeout")]
    killed = sum(r[1] == "killed" for r in rows)
    print(f"\nkilled {killed} of {len(counted)} run ({100.0 * killed / len(counted) if counted else 0:.0f} %); "
          f"survived {sum(r[1] == 'survived' for r in rows)}, timeout {sum(r[1] == 'timeout' for r in rows)}, "
          f"build-broken {sum(r[1] == 'build-broken' for r in rows)}, broken entries {sum(r[1] == 'broken' for r in rows)}")
    if interrupted:
        done = {r[0] for r in rows}
        left = [e["id"] for e in entries if e["id"] not in done]
        print(f"interrupted: not run: {', '.join(left)}" if left else "interrupted in the final rebuild")
        print(f"mutate: {args.build} may hold objects of a mutated source: cmake --build rebuilds them (the sources are newer)")
    if unclean:
        print(f"mutate: ERROR: {', '.join(unclean)} differ from git after the run", file=sys.stderr)
        return 3
    if interrupted:
        return 130
    return 1 if any(r[1] != "killed" for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
