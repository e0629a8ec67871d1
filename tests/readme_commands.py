#!/usr/bin/env python3
"""CTest driver: every spoutflow command in the README's code blocks runs, so the README cannot
drift from the program.
  readme_commands.py README SOURCE_DIR BIN_DIR WORK

Which commands, and how:
- `sh` blocks: each line that calls build/release/bin/spoutflow (after a `&&`, before a `#`
  comment) runs with a small particle count and few steps (-n 200 --steps 20 unless the line
  sets them; compare: also --time 0.02). A run or compare of a scene with the lattice gas takes
  the lattice's spin-up (minutes) whatever the particle count, so for those `validate` with the
  same arguments runs instead, which makes every check `run` makes before it starts. Each such
  substitution is printed. A line `mpirun -np N build/release/bin/spoutflow ...` (or mpiexec -n N)
  runs so on N ranks, one OpenMP thread each (with --oversubscribe, and --allow-run-as-root as
  root); where this build has no MPI it is not run, and the test says so.
- Blocks whose first line starts with `$ `: an example session. Each `$ ` line runs exactly as
  written; the lines after it, up to the next `$ ` line, are what it prints: each must appear
  in its stdout in that order, one after the other, except that a line `...` stands for any
  number of lines.
Commands run from WORK, which holds links to SOURCE_DIR/scenes and to BIN_DIR as
build/release/bin, so relative paths in the README work and outputs land in WORK.
Exit 1 on the first command that fails or prints other than the README says.
"""
import os
import shlex
import shutil
import subprocess
import sys
import tomllib

from sanitizer_env import mpi_rank_env

CLI = "build/release/bin/spoutflow"


def code_blocks(text):
    """(info string, lines) of each fenced block."""
    blocks, info, lines = [], None, []
    for line in text.splitlines():
        if line.startswith("```"):
            if info is None:
                info, lines = line[3:].strip(), []
            else:
                blocks.append((info, lines))
                info = None
        elif info is not None:
            lines.append(line)
    return blocks


MPI_LAUNCHERS = ("mpirun", "mpiexec")


def sh_commands(line):
    """The spoutflow commands of one shell line (its `&&` parts, the comment cut off); one under
    `mpirun -np N` keeps that prefix."""
    line = line.split("#", 1)[0]
    out = []
    for p in line.split("&&"):
        w = shlex.split(p)
        if w[:1] == [CLI] or (w[:1] and w[0] in MPI_LAUNCHERS and len(w) > 3 and w[1] in ("-n", "-np") and w[3] == CLI):
            out.append(w)
    return out


def mpi_prefix(argv):
    """(launcher prefix as run here, the spoutflow command) of a README command."""
    if argv[0] not in MPI_LAUNCHERS:
        return [], argv
    prefix = ["mpiexec", "-n", argv[2], "--oversubscribe"] + (["--allow-run-as-root"] if os.geteuid() == 0 else [])
    return prefix, argv[3:]


def scene_gas(path, depth=0):
    """gas.model of a scene file, following `extends` (relative to the file that says it)."""
    with open(path, "rb") as f:
        s = tomllib.load(f)
    model = s.get("gas", {}).get("model")
    if model is None and "extends" in s and depth < 8:
        return scene_gas(os.path.join(os.path.dirname(path), s["extends"]), depth + 1)
    return model or "analytic"


def small(argv):
    """The argument list of a README sh-block command, made to finish in seconds."""
    sub, args = argv[1], argv[2:]
    if sub not in ("run", "compare", "sweep"):
        return argv, ""
    scene = next(a for a in args if a.endswith(".toml"))
    if scene_gas(scene) == "lattice":
        return [argv[0], "validate"] + args, "validate instead of " + sub + " (lattice spin-up)"
    added = []
    if not {"-n", "--particles"} & set(args):
        added += ["-n", "200"]
    if not {"--steps", "--time"} & set(args):
        added += ["--steps", "20"]
    return argv + added + ["--quiet"], " ".join(added)


def built_with_mpi():
    """Whether the spoutflow built here takes ranks and an mpiexec is on PATH."""
    r = subprocess.run([CLI, "--version"], capture_output=True, text=True)
    return ", MPI)" in r.stdout and shutil.which("mpiexec") is not None


def run(argv):
    env = mpi_rank_env(dict(os.environ, OMP_NUM_THREADS="1")) if argv[0] == "mpiexec" else None
    r = subprocess.run(argv, capture_output=True, text=True, timeout=300, env=env)
    return r.returncode, r.stdout, r.stderr


def matches(expected, actual):
    """The expected lines appear in `actual` in order, contiguous except at `...` lines."""
    groups, g = [], []
    for line in expected:
        if line.strip() == "...":
            groups.append(g)
            g = []
        else:
            g.append(line.rstrip())
    groups.append(g)
    got = [l.rstrip() for l in actual.splitlines()]
    at = 0
    for g in (g for g in groups if g):
        found = next((i for i in range(at, len(got) - len(g) + 1) if got[i:i + len(g)] == g), None)
        if found is None:
            return g
        at = found + len(g)
    return None


def fail(argv, why, out="", err=""):
    print("README command failed: " + shlex.join(argv) + "\n  " + why + "\n--- stdout\n" + out + "--- stderr\n" + err)
    sys.exit(1)


def check_sh(lines):
    n = 0
    for line in lines:
        for argv in sh_commands(line):
            prefix, command = mpi_prefix(argv)
            if prefix and not built_with_mpi():
                print("$ " + shlex.join(argv) + "    [not run: this build has no MPI (spoutflow --version)]")
                continue
            cmd, note = small(command)
            cmd = prefix + cmd
            print("$ " + shlex.join(argv) + (f"    [{note}]" if note else ""))
            rc, out, err = run(cmd)
            if rc != 0:
                fail(cmd, f"exit code {rc}", out, err)
            n += 1
    return n


def check_session(lines):
    n, i = 0, 0
    while i < len(lines):
        argv = shlex.split(lines[i][2:])
        j = i + 1
        while j < len(lines) and not lines[j].startswith("$ "):
            j += 1
        print("$ " + shlex.join(argv) + "    [its output checked]")
        rc, out, err = run(argv)
        if rc != 0:
            fail(argv, f"exit code {rc}", out, err)
        missing = matches(lines[i + 1:j], out)
        if missing is not None:
            fail(argv, "does not print, in this order:\n  " + "\n  ".join(missing), out, err)
        n, i = n + 1, j
    return n


def main():
    readme, source, bindir, work = (os.path.abspath(a) for a in sys.argv[1:5])
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(os.path.join(work, "build", "release"))
    os.symlink(os.path.join(source, "scenes"), os.path.join(work, "scenes"))
    os.symlink(bindir, os.path.join(work, "build", "release", "bin"))
    os.chdir(work)
    with open(readme) as f:
        blocks = code_blocks(f.read())
    n = 0
    for info, lines in blocks:
        if info == "sh":
            n += check_sh(lines)
        elif lines and lines[0].startswith("$ "):
            n += check_session(lines)
    if n == 0:
        fail([readme], "no spoutflow command found in its code blocks")
    print(f"{n} README commands ran as the README says")


if __name__ == "__main__":
    main()
