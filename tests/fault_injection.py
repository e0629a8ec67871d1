#!/usr/bin/python3
"""Fault injection on every file a run writes (tests/CMakeLists.txt, fault.*; perf/soak.sh runs the
long modes).

  fault_injection.py kill CLI WORK SCENE [--trials N] [--seed S] [RUN ARGS...]
      The run unbroken, then N runs killed (SIGKILL) at random points of its wall time. After each
      kill, every file under a final name must be complete and readable (JSON, CSV rows of the
      header's width, XDMF that parses and names existing HDF5 files, HDF5 whose every dataset
      reads and whose content hash is the one recorded). Where a checkpoint is left, the run is
      continued from it into the same folder, and its tables, summary.json, snapshots and gas
      field must be the unbroken run's, bit for bit, with no temporary file left.
  fault_injection.py disk CLI WORK SCENE [RUN ARGS...]
      Where the user may mount (root): a small tmpfs holds an earlier complete run; the same run
      with snapshots at every few steps then fills it. A read-only bind mount of a folder holding
      an earlier run: the run must fail before it starts. Each must exit 4 with a message naming
      a file or the folder, leave no temporary file and no partial file under a final name, and
      leave every earlier file it did not replace byte for byte. Elsewhere the mode says why it
      cannot run and exits 0 (the CTest SKIP_REGULAR_EXPRESSION marks it skipped).
  fault_injection.py damage CLI WORK SCENE [--offsets N] [--seed S] [RUN ARGS...]
      A checkpoint.h5 and a gas_field.h5 damaged N times each (one bit flipped at a random byte,
      or the file truncated there): the restart from the checkpoint, or the frozen run from the
      field (lattice.field_file), must exit 2 or 4 with a message naming the file, or finish with
      exactly the undamaged run's tables (a flip in bytes HDF5 does not read): never a signal, a
      sanitizer report, another exit code or a different result.
"""
import csv
import hashlib
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

from run_outputs import snapshot_differences, table_differences

TIMEOUT = 600
SKIP = "SKIPPED:"


def env():
    return dict(os.environ, OMP_NUM_THREADS="2", OMP_PROC_BIND="false")


def run(cli, args):
    return subprocess.run([cli] + args, env=env(), capture_output=True, text=True, errors="replace", timeout=TIMEOUT)


def options(argv):
    """(--trials/--offsets value, --seed value, the remaining run arguments)."""
    count, seed, rest, i = None, 1, [], 0
    while i < len(argv):
        if argv[i] in ("--trials", "--offsets"):
            count, i = int(argv[i + 1]), i + 2
        elif argv[i] == "--seed":
            seed, i = int(argv[i + 1]), i + 2
        else:
            rest.append(argv[i])
            i += 1
    return count, seed, rest


# ---- what a complete file is -------------------------------------------------------------

FNV_OFFSET, FNV_PRIME, MASK = 1469598103934665603, 1099511628211, (1 << 64) - 1


def fnv(h, data):
    for b in data:
        h = ((h ^ b) * FNV_PRIME) & MASK
    return h


def attribute_text(value):
    return value.decode() if isinstance(value, bytes) else str(value)


def h5_problem(path):
    """Why an HDF5 file is not complete (None when it is): it must open, every dataset must read,
    the FNV-1a hash over the datasets (name, then bytes in native order, in the order the
    spoutflow_datasets attribute lists) must be the spoutflow_content_hash recorded, and the one
    over the other root attributes (name, then bytes, in name order) spoutflow_attributes_hash.
    Both are recomputed here from their definition (src/io/hdf5_file.hpp), not by spoutflow."""
    import h5py
    import numpy as np
    try:
        with h5py.File(path, "r") as f:
            names = attribute_text(f.attrs["spoutflow_datasets"]).split(",")
            h = FNV_OFFSET
            for n in names:
                data = np.ascontiguousarray(f[n][()])
                h = fnv(fnv(h, n.encode()), data.tobytes())
            recorded = int(f.attrs["spoutflow_content_hash"]) & MASK
            if h != recorded:
                return "content hash differs from the one recorded"
            # and the attributes' hash: every other root attribute, name then raw bytes, in name order
            h = FNV_OFFSET
            for n in sorted(f.attrs.keys()):
                if n in ("spoutflow_content_hash", "spoutflow_attributes_hash"):
                    continue
                aid = h5py.h5a.open(f.id, n.encode())
                raw = np.empty(aid.shape, dtype=aid.dtype)
                aid.read(raw)
                h = fnv(fnv(h, n.encode()), raw.tobytes())
            recorded = int(f.attrs["spoutflow_attributes_hash"]) & MASK
            return None if h == recorded else "attributes' hash differs from the one recorded"
    except Exception as e:   # h5py raises OSError, KeyError, ValueError... for a damaged file
        return f"{type(e).__name__}: {e}"


def csv_problem(path):
    with open(path, newline="") as f:
        text = f.read()
    if not text.endswith("\n"):
        return "does not end with a newline"
    rows = list(csv.reader(text.splitlines()))
    if not rows:
        return "empty"
    bad = [i for i, r in enumerate(rows) if len(r) != len(rows[0])]
    return f"row {bad[0] + 1} has {len(rows[bad[0]])} fields, the header {len(rows[0])}" if bad else None


def xdmf_problem(path):
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        return f"not XML: {e}"
    folder = os.path.dirname(path)
    for item in root.iter("DataItem"):
        target = (item.text or "").strip().split(":")[0]
        if target.endswith(".h5") and not os.path.exists(os.path.join(folder, target)):
            return f"names {target}, which does not exist"
    return None


def incomplete_files(folder):
    """'name: why' for every file under a final name in `folder` (and snapshots/) that is not
    complete; temporary files (`*.tmp.<pid>`) are not final names."""
    out = []
    for base, _, files in os.walk(folder):
        for n in sorted(files):
            if ".tmp." in n:
                continue
            p = os.path.join(base, n)
            try:
                if n.endswith(".json"):
                    with open(p) as f:
                        json.load(f)
                    why = None
                elif n.endswith(".csv"):
                    why = csv_problem(p)
                elif n.endswith(".xdmf"):
                    why = xdmf_problem(p)
                elif n.endswith(".h5"):
                    why = h5_problem(p)
                else:
                    why = "not a file spoutflow writes"
            except (ValueError, UnicodeDecodeError) as e:
                why = f"{type(e).__name__}: {e}"
            if why:
                out.append(f"{os.path.relpath(p, folder)}: {why}")
    return out


def temporaries(folder):
    return sorted(os.path.relpath(os.path.join(b, n), folder)
                  for b, _, fs in os.walk(folder) for n in fs if ".tmp." in n)


def checkpoint_step(path):
    import h5py
    with h5py.File(path, "r") as f:
        return int(f["state/step"][()].reshape(-1)[0])


def snapshot_inodes(folder, after_step):
    """{snapshot name: inode} for the snapshots of steps after `after_step` (an atomic rename
    gives a file written again a new inode)."""
    snaps = os.path.join(folder, "snapshots")
    out = {}
    for n in sorted(os.listdir(snaps)) if os.path.isdir(snaps) else []:
        step = n.rsplit("_", 1)[-1].split(".")[0]
        if step.isdigit() and int(step) > after_step:
            out[n] = os.stat(os.path.join(snaps, n)).st_ino
    return out


def run_differences(ref, d, what):
    return table_differences(ref, d, what) + [f"{what}: {s}" for s in snapshot_differences(ref, d)]


# ---- killed runs ---------------------------------------------------------------------------

def kill(cli, work, scene, argv):
    trials, seed, extra = options(argv)
    trials = trials or 12
    rng = random.Random(seed)
    base = ["run", scene, "-q"] + extra
    ref = os.path.join(work, "unbroken")
    shutil.rmtree(work, ignore_errors=True)
    start = time.monotonic()
    r = run(cli, base + ["--out", ref])
    wall = time.monotonic() - start
    if r.returncode != 0:
        sys.exit(f"FAIL: the unbroken run exited {r.returncode}:\n{r.stderr}")
    bad, restarted, early, finished = [], 0, 0, 0
    for t in range(trials):
        d = os.path.join(work, f"kill{t}")
        delay = rng.uniform(0.02, 1.0) * wall
        p = subprocess.Popen([cli] + base + ["--out", d], env=env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            code = p.wait(timeout=delay)
        except subprocess.TimeoutExpired:
            p.send_signal(signal.SIGKILL)
            p.wait()
            code = None
        what = f"killed at {delay:.2f} s"
        bad += [f"{what}: {w}" for w in incomplete_files(d)] if os.path.isdir(d) else []
        if code is not None:   # it ended before the kill: the unbroken run's outputs
            finished += 1
            bad += [f"ended before the kill with exit {code}"] if code else run_differences(ref, d, "ended before the kill")
            continue
        cp = os.path.join(d, "checkpoint.h5")
        if not os.path.exists(cp):
            early += 1
            print(f"{what}: no checkpoint yet; every file present complete")
            continue
        cp_step = checkpoint_step(cp)
        later = snapshot_inodes(d, cp_step)   # the killed run's snapshots after its checkpoint: rewritten
        r = run(cli, base + ["--out", d, "--restart", cp])
        if r.returncode != 0:
            bad.append(f"{what}: the restart exited {r.returncode}: {r.stderr.strip()[-400:]}")
            continue
        restarted += 1
        bad += run_differences(ref, d, what)
        with open(os.path.join(d, "summary.json")) as f:
            got = json.load(f).get("restart_step")
        if got != cp_step:
            bad.append(f"{what}: the restart reports restart_step {got}, its checkpoint is at step {cp_step}")
        now = snapshot_inodes(d, cp_step)
        bad += [f"{what}: {n} after the checkpoint was not written again" for n, ino in later.items() if now.get(n) == ino]
        bad += [f"{what}: temporary left after the restart: {n}" for n in temporaries(d)]
        print(f"{what}: continued from its checkpoint to the unbroken run's outputs")
    if restarted == 0:
        bad.append("no kill left a checkpoint to continue from: the case tests too little")
    if bad:
        sys.exit("FAIL:\n  " + "\n  ".join(bad[:40]))
    print(f"{trials} kills over a {wall:.1f} s run: every file present complete; {restarted} continued "
          f"from their checkpoint bit for bit, {early} before the first checkpoint, {finished} had ended")


# ---- a full disk and a read-only folder ----------------------------------------------------

def mounted(cmd):
    try:
        return subprocess.run(cmd, capture_output=True, text=True).returncode == 0
    except OSError:   # no mount(8) on this machine
        return False


def unmount_below(folder):
    """Mounts an earlier run of this test left under `folder` (killed by a timeout), undone."""
    folder = os.path.realpath(folder)
    try:
        with open("/proc/self/mountinfo") as f:
            points = [line.split()[4] for line in f]
    except OSError:
        return
    for p in sorted((p for p in points if p.startswith(folder + "/")), key=len, reverse=True):
        subprocess.run(["umount", "-l", p], capture_output=True)


def file_digests(folder):
    """Every file under `folder`: its SHA-256 (enough to tell a file replaced by other bytes)."""
    out = {}
    for b, _, fs in os.walk(folder):
        for n in fs:
            p = os.path.join(b, n)
            h = hashlib.sha256()
            with open(p, "rb") as f:
                for block in iter(lambda: f.read(1 << 20), b""):
                    h.update(block)
            out[os.path.relpath(p, folder)] = h.digest()
    return out


def failed_cleanly(r, folder, earlier, what):
    """The checks of a failed write: exit 4, one message naming a file or the folder, no
    temporary, every final file complete, every earlier file not replaced unchanged."""
    bad = []
    if r.returncode != 4:
        bad.append(f"{what}: exited {r.returncode}, expected 4: {r.stderr.strip()[-300:]}")
    if folder not in r.stderr:
        bad.append(f"{what}: the message does not name the folder or a file in it: {r.stderr.strip()[-300:]}")
    bad += [f"{what}: temporary left: {n}" for n in temporaries(folder)]
    # every final file complete: an earlier file may have been replaced whole by the new run's
    bad += [f"{what}: {w}" for w in incomplete_files(folder)]
    now = file_digests(folder)
    changed = [n for n, b in earlier.items() if n in now and now[n] != b]
    bad += [f"{what}: earlier {n} removed" for n in earlier if n not in now]
    return bad, len(changed)


def disk(cli, work, scene, argv):
    _, _, extra = options(argv)
    if os.geteuid() != 0:
        print(f"{SKIP} mounting a small tmpfs and a read-only folder needs root (uid {os.geteuid()})")
        return
    # a timeout's SIGTERM runs the `finally` blocks below, which unmount
    signal.signal(signal.SIGTERM, lambda *_: sys.exit("FAIL: terminated (timeout?)"))
    unmount_below(work)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    probe = os.path.join(work, "probe")
    os.makedirs(probe)
    if not mounted(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", probe]):
        print(f"{SKIP} this machine does not let root mount a tmpfs (a container without CAP_SYS_ADMIN?)")
        return
    subprocess.run(["umount", probe])
    base = ["run", scene, "-q"] + extra
    # the earlier run and its size, written on the ordinary disk first
    sized = os.path.join(work, "sized")
    r = run(cli, base + ["--out", sized])
    if r.returncode != 0:
        sys.exit(f"FAIL: the earlier run exited {r.returncode}:\n{r.stderr}")
    new = base + ["--snapshots", "0.0005"]   # a snapshot every step or so: more than the earlier run

    def on_disk(size_kb):
        """The new run over the earlier one on a tmpfs of size_kb: (its result, the checks of a failed
        write); (None, None) where the earlier run alone does not fit."""
        mnt = os.path.join(work, f"disk{size_kb}")
        os.makedirs(mnt)
        if not mounted(["mount", "-t", "tmpfs", "-o", f"size={size_kb}k", "tmpfs", mnt]):
            sys.exit(f"FAIL: cannot mount a {size_kb} kB tmpfs at {mnt}")
        try:
            out = os.path.join(mnt, "out")
            try:
                shutil.copytree(sized, out)
            except OSError:
                return None, None
            earlier = file_digests(out)
            r = run(cli, new + ["--out", out])
            return r, failed_cleanly(r, out, earlier, f"disk of {size_kb} kB") if r.returncode else None
        finally:
            subprocess.run(["umount", mnt])
            os.rmdir(mnt)

    # the smallest disk the new run fits on (bisection), then disks from just below it (the tables,
    # the summary and the checkpoint at the end fail) down to the earlier run's size (the first
    # snapshots fail)
    def fits(size_kb):
        r, checks = on_disk(size_kb)
        if r is not None and r.returncode != 0:   # every failed run of the search is judged too
            bad.extend(checks[0])
        return r is not None and r.returncode == 0

    bad = []
    kb = lambda folder: sum(os.path.getsize(os.path.join(b, n)) for b, _, fs in os.walk(folder) for n in fs) // 1024
    scratch = os.path.join(work, "new")
    r = run(cli, new + ["--out", scratch])
    if r.returncode != 0:
        sys.exit(f"FAIL: the new run exited {r.returncode}:\n{r.stderr}")
    lo, hi = kb(sized), kb(sized) + 2 * kb(scratch) + 1024   # the new run fits beside the earlier one
    if not fits(hi):
        sys.exit(f"FAIL: the run does not fit on a disk of {hi} kB")
    while hi - lo > 8:
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if fits(mid) else (mid, hi)
    cases, where = 0, []
    for size_kb in sorted({hi - 8, hi - 24, hi - 96, hi * 3 // 4, hi // 2}):
        r, checks = on_disk(size_kb)
        if r is None or r.returncode == 0:
            continue   # smaller than the earlier run, or (a file system's rounding) it fitted
        b, changed = checks
        bad += b
        cases += 1
        last = r.stderr.strip().splitlines()[-1] if r.stderr.strip() else ""
        where.append(os.path.basename(last.split(": ")[1]) if last.count(": ") >= 2 else last)
        print(f"disk of {size_kb} kB (the run needs {hi}): exit {r.returncode}, {changed} earlier files replaced "
              f"whole, the rest intact: {last}")
    # a read-only output folder (a read-only bind mount: root writes through permissions)
    ro = os.path.join(work, "readonly")
    shutil.copytree(sized, ro)
    earlier = file_digests(ro)
    if not mounted(["mount", "--bind", "-o", "ro", ro, ro]):
        sys.exit(f"FAIL: cannot bind-mount {ro} read-only")
    try:
        r = run(cli, base + ["--out", ro])
        b, changed = failed_cleanly(r, ro, earlier, "read-only folder")
        bad += b + (["read-only folder: earlier files changed"] if changed else [])
        print(f"read-only folder: exit {r.returncode}: {r.stderr.strip().splitlines()[-1] if r.stderr.strip() else ''}")
    finally:
        subprocess.run(["umount", ro])
    if bad:
        sys.exit("FAIL:\n  " + "\n  ".join(bad[:40]))
    if cases < 3:
        sys.exit(f"FAIL: only {cases} of the disks filled up: the case tests too little")
    print(f"{cases} full disks (failing at {', '.join(sorted(set(where)))}) and a read-only folder: exit 4, "
          "the file named, earlier results intact")


# ---- damaged inputs ------------------------------------------------------------------------

def attribute_offsets(path):
    """{attribute: the file offset of its value's bytes} for every root attribute of an HDF5 file
    whose value's bytes occur once in it: the metadata a random offset rarely hits."""
    import h5py
    import numpy as np
    with open(path, "rb") as f:
        data = f.read()
    out = {}
    with h5py.File(path, "r") as f:
        for name, value in f.attrs.items():
            raw = value if isinstance(value, bytes) else np.asarray(value).tobytes()
            at = data.find(raw)
            if len(raw) >= 4 and at >= 0 and data.find(raw, at + 1) < 0:
                out[name] = (at, len(raw))
    return out


def damaged_copy(src, dst, rng, target=None):
    """A copy of `src` with one bit flipped at a random byte (of `target`, (offset, length), when
    given), or truncated there; returns what."""
    with open(src, "rb") as f:
        data = bytearray(f.read())
    at = target[0] + rng.randrange(target[1]) if target else rng.randrange(len(data))
    if target or rng.random() < 0.75:
        bit = rng.randrange(8)
        data[at] ^= 1 << bit
        how = f"bit {bit} of byte {at} flipped"
    else:
        del data[at:]
        how = f"truncated to {at} bytes"
    with open(dst, "wb") as f:
        f.write(data)
    return how


def judged(r, ref, d, file_name, what, restart_step=None):
    if r.returncode in (2, 4):
        ok = file_name in r.stderr
        return ([] if ok else [f"{what}: exit {r.returncode} without naming {file_name}: {r.stderr.strip()[-300:]}"]), "refused"
    if r.returncode == 0:
        diff = table_differences(ref, d, what)
        if not diff and restart_step is not None:   # it continued from the damaged file, not from step 0
            with open(os.path.join(d, "summary.json")) as f:
                got = json.load(f).get("restart_step")
            diff = [] if got == restart_step else [f"restart_step {got}, not {restart_step}"]
        return ([f"{what}: ran to a different result ({diff[0]})"] if diff else []), "same result"
    return [f"{what}: exit {r.returncode} (a signal or another failure): {r.stderr.strip()[-400:]}"], "bad"


def damage(cli, work, scene, argv):
    offsets, seed, extra = options(argv)
    offsets = offsets or 20
    rng = random.Random(seed)
    shutil.rmtree(work, ignore_errors=True)
    base = ["run", scene, "-q", "--snapshots", "0"] + extra
    first = os.path.join(work, "first")      # to T/2, its checkpoint and gas field
    r = run(cli, base + ["--steps", "20", "--out", first])
    if r.returncode != 0:
        sys.exit(f"FAIL: the first run exited {r.returncode}:\n{r.stderr}")
    cp, field = os.path.join(first, "checkpoint.h5"), os.path.join(first, "gas_field.h5")
    if not os.path.exists(field):
        sys.exit("FAIL: the scene writes no gas_field.h5 (a lattice scene is needed)")
    cont = base + ["--steps", "40"]
    ref_cont = os.path.join(work, "continued")
    shutil.copytree(first, ref_cont)
    r = run(cli, cont + ["--out", ref_cont, "--restart", os.path.join(ref_cont, "checkpoint.h5")])
    if r.returncode != 0:
        sys.exit(f"FAIL: the undamaged restart exited {r.returncode}:\n{r.stderr}")
    # every run from a field reads it from one path (summary.json names it)
    at = os.path.join(work, "field.h5")
    shutil.copy(field, at)
    from_field = base + ["--steps", "20", "--set", "lattice.coupling=\"frozen\"", "--set", f"lattice.field_file=\"{at}\""]
    ref_field = os.path.join(work, "from_field")
    r = run(cli, from_field + ["--out", ref_field])
    if r.returncode != 0:
        sys.exit(f"FAIL: the run from the undamaged field exited {r.returncode}:\n{r.stderr}")
    bad, tally = [], {}
    cp_attrs = list(attribute_offsets(cp).items())
    field_attrs = list(attribute_offsets(field).items())
    for i in range(offsets + max(len(cp_attrs), len(field_attrs))):
        # random offsets first, then one flip in each root attribute's value
        cp_target = None if i < offsets else cp_attrs[(i - offsets) % len(cp_attrs)]
        field_target = None if i < offsets else field_attrs[(i - offsets) % len(field_attrs)]
        d = os.path.join(work, f"cp{i}")
        shutil.copytree(first, d)
        how = damaged_copy(cp, os.path.join(d, "checkpoint.h5"), rng, cp_target and cp_target[1])
        how += f" (attribute {cp_target[0]})" if cp_target else ""
        r = run(cli, cont + ["--out", d, "--restart", os.path.join(d, "checkpoint.h5")])
        b, verdict = judged(r, ref_cont, d, "checkpoint.h5", f"checkpoint.h5 {how}", restart_step=20)
        bad += b
        tally[("checkpoint.h5", verdict)] = tally.get(("checkpoint.h5", verdict), 0) + 1
        d = os.path.join(work, f"field{i}")
        how = damaged_copy(field, at, rng, field_target and field_target[1])
        how += f" (attribute {field_target[0]})" if field_target else ""
        r = run(cli, from_field + ["--out", d])
        b, verdict = judged(r, ref_field, d, at, f"gas_field.h5 {how}")
        bad += b
        tally[("gas_field.h5", verdict)] = tally.get(("gas_field.h5", verdict), 0) + 1
    for name in ("checkpoint.h5", "gas_field.h5"):   # a flipped data bit is always caught: some must be
        if not tally.get((name, "refused")):
            bad.append(f"no damaged copy of {name} was refused: the case tests nothing")
    if bad:
        sys.exit("FAIL:\n  " + "\n  ".join(bad[:40]))
    for (name, verdict), n in sorted(tally.items()):
        print(f"{name}: {n} damaged copies {verdict}")
    print(f"{offsets} damaged copies of each file at random offsets and one in each root attribute "
          f"({len(cp_attrs)} and {len(field_attrs)}): refused naming it, or the undamaged result")


if __name__ == "__main__":
    modes = {"kill": kill, "disk": disk, "damage": damage}
    if len(sys.argv) < 5 or sys.argv[1] not in modes:
        sys.exit(__doc__)
    modes[sys.argv[1]](*sys.argv[2:5], sys.argv[5:])
