#!/usr/bin/python3
"""Scene fuzzer: every scene of scenes/ and tests/scenes/, mutated, must end `spoutflow validate`
(and, for a few that validate, a few-step `run`) with exit 0, 2 or 5 (a scene that does not fit in
memory, as tests/scenes/lattice_800.toml) and, on 2 or 5, a message that names the scene file (or the scene it extends where the offending key is); never a signal, a sanitizer report, an uncaught exception or a hang. The command
line is fuzzed too (unknown flags, missing values, negative and absurd numbers): exit 2 with a
message. Deterministic for a seed.

  scene_fuzz.py CLI WORK [--cases N] [--seed S] [--runs K] [--timeout SECONDS]

Mutations of a scene (parsed with tomllib, written back as TOML, `extends` made absolute so that the
mutant still finds the scene it extends):
  a key removed, duplicated (the same key twice: a TOML error), renamed, or retyped (string, array,
  table, integer, float, bool); a number set to +-0, a denormal, +-huge, NaN or +-inf, 2^63 - 1 or
  -2^63; a string set empty, to 100 000 characters or to non-ASCII text; the file truncated at a
  random byte, a byte flipped, invalid UTF-8 inserted, or emptied; `extends` to a missing file, to a
  folder, into a chain 60 files deep, or into a cycle.
tests/CMakeLists.txt runs it (fuzz.scenes, fixed seed, well under a minute); a longer run is
`/usr/bin/python3 tests/scene_fuzz.py build/release/bin/spoutflow /tmp/fuzz --cases 20000 --seed 7`.
"""
import argparse
import json
import math
import os
import random
import re
import shutil
import subprocess
import sys
import tomllib

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BAD_OUTPUT = ("terminate called", "Segmentation fault", "AddressSanitizer", "LeakSanitizer", "runtime error:",
              "Aborted", "core dumped", "std::bad_alloc", "what():")
NUMBERS = [0, -0.0, 0.0, 5e-324, -5e-324, 1e308, -1e308, float("nan"), float("inf"), float("-inf"),
           2 ** 63 - 1, -(2 ** 63), -1, 1, 1e-300, 123456789]


# ---------------------------------------------------------------------------- TOML writing
def key_text(k):
    return k if re.fullmatch(r"[A-Za-z0-9_-]+", k) else json.dumps(k, ensure_ascii=False)


def value_text(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, list):
        return "[" + ", ".join(value_text(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{key_text(k)} = {value_text(x)}" for k, x in v.items()) + "}"
    return json.dumps(str(v))


def toml_text(d, prefix=()):
    """A parsed TOML document written back: scalars first, then [tables] and [[arrays of tables]]."""
    lines, later = [], []
    for k, v in d.items():
        if isinstance(v, dict):
            later.append((k, v))
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            later.append((k, v))
        else:
            lines.append(f"{key_text(k)} = {value_text(v)}")
    for k, v in later:
        path = prefix + (k,)
        name = ".".join(key_text(p) for p in path)
        if isinstance(v, dict):
            lines.append(f"\n[{name}]")
            lines.append(toml_text(v, path))
        else:
            for item in v:
                lines.append(f"\n[[{name}]]")
                lines.append(toml_text(item, path))
    return "\n".join(l for l in lines if l != "")


# ---------------------------------------------------------------------------- mutations
def key_paths(d, prefix=()):
    out = []
    for k, v in d.items():
        out.append(prefix + (k,))
        if isinstance(v, dict):
            out += key_paths(v, prefix + (k,))
    return out


def parent_of(d, path):
    for p in path[:-1]:
        d = d[p]
    return d


def retyped(rng, v):
    choices = ["text", [1, 2, 3], {"x": 1}, 7, 2.5, True, [], {}, "", [[1], "a"]]
    return rng.choice([c for c in choices if type(c) is not type(v)] or choices)


def mutate_dict(rng, d):
    """One structural mutation of the parsed scene; returns its description."""
    paths = [p for p in key_paths(d) if p != ("extends",)] or [("nothing",)]
    path = rng.choice(paths)
    parent = parent_of(d, path) if path[0] in d else d
    key = path[-1]
    op = rng.choice(["remove", "rename", "retype", "number", "number", "string", "string"])
    if key not in parent:
        parent[key] = 1
        return f"add {'.'.join(path)}"
    v = parent[key]
    if op == "remove":
        del parent[key]
    elif op == "rename":
        parent[key + rng.choice(["_x", "s", "Z", "-"])] = parent.pop(key)
    elif op == "retype":
        parent[key] = retyped(rng, v)
    elif op == "number":
        parent[key] = rng.choice(NUMBERS)
    else:
        parent[key] = rng.choice(["", "x" * 100000, "Wurster \u00e9\u00e8 \u2603", "\t", "../../../etc/passwd", "1e3"])
    return f"{op} {'.'.join(path)} -> {str(parent.get(key, '(gone)'))[:40]!r}"


def mutate_text(rng, data):
    op = rng.choice(["truncate", "flip", "utf8", "empty", "duplicate"])
    if op == "truncate":
        return data[: rng.randrange(max(1, len(data)))], op
    if op == "flip":
        i = rng.randrange(max(1, len(data)))
        return data[:i] + bytes([data[i] ^ (1 << rng.randrange(8))]) + data[i + 1:] if data else data, op
    if op == "utf8":
        i = rng.randrange(max(1, len(data)))
        return data[:i] + rng.choice([b"\xff", b"\xc3\x28", b"\xed\xa0\x80", b"\x00"]) + data[i:], op
    if op == "empty":
        return b"", op
    # a key line repeated (TOML forbids a key twice)
    lines = data.split(b"\n")
    keyed = [i for i, l in enumerate(lines) if re.match(rb"\s*[A-Za-z_]+\s*=", l)]
    if keyed:
        i = rng.choice(keyed)
        lines.insert(i + 1, lines[i])
    return b"\n".join(lines), "duplicate"


# ---------------------------------------------------------------------------- running
class Fuzz:
    def __init__(self, a):
        self.a = a
        self.failures = []
        self.counts = {0: 0, 2: 0, 5: 0}
        self.runs = 0

    def check(self, what, cmd, scene=None, allowed=(0, 2, 5)):
        env = dict(os.environ, OMP_NUM_THREADS="1", OMP_PROC_BIND="false")
        try:
            r = subprocess.run(cmd, capture_output=True, timeout=self.a.timeout, env=env)
        except subprocess.TimeoutExpired:
            self.failures.append(f"{what}: hung (more than {self.a.timeout} s): {' '.join(cmd)}")
            return None
        out = (r.stdout + r.stderr).decode("utf-8", "replace")
        bad = [b for b in BAD_OUTPUT if b in out]
        if r.returncode not in allowed or bad:
            self.failures.append(f"{what}: exit {r.returncode}{' ' + str(bad) if bad else ''}: {out.strip()[-400:]}")
            return None
        self.counts[r.returncode] = self.counts.get(r.returncode, 0) + 1
        if r.returncode in (2, 5) and scene is not None and not any(n in out for n in self.names(scene)):
            self.failures.append(f"{what}: exit {r.returncode} without naming {os.path.basename(scene)}: {out.strip()[-300:]}")
        if r.returncode in (2, 5) and not out.strip():
            self.failures.append(f"{what}: exit {r.returncode} without a message")
        return r.returncode

    @staticmethod
    def names(scene):
        """The scene's file name, and those of the scenes it extends (a refusal names the file, and
        the line, where the offending key is)."""
        out, seen, path = [os.path.basename(scene)], set(), scene
        while path not in seen and os.path.isfile(path):
            seen.add(path)
            try:
                with open(path, "rb") as f:
                    ext = tomllib.load(f).get("extends")
            except (OSError, tomllib.TOMLDecodeError, ValueError):
                break
            if not isinstance(ext, str) or not ext:
                break
            path = os.path.normpath(os.path.join(os.path.dirname(path), ext))
            out.append(os.path.basename(path))
        return out

    def scene(self, what, path, try_run):
        code = self.check(what, [self.a.cli, "validate", path], path)
        if code == 0 and try_run and self.runs < self.a.runs:
            self.runs += 1
            out = os.path.join(self.a.work, "run")
            shutil.rmtree(out, ignore_errors=True)
            # a lattice gas without its spin-up (the run's own path is the point, not the field)
            self.check(what + " (run)", [self.a.cli, "run", path, "-q", "-n", "20", "--steps", "3", "--warmup", "0",
                                         "--snapshots", "0", "--set", "lattice.spinup_time=0", "--set",
                                         "lattice.average_time=0", "--out", out], path)


def base_scenes():
    out = []
    for folder in (os.path.join(ROOT, "scenes"), os.path.join(ROOT, "tests", "scenes")):
        for n in sorted(os.listdir(folder)):
            if n.endswith(".toml"):
                out.append(os.path.join(folder, n))
    return out


def with_absolute_extends(d, path):
    if isinstance(d.get("extends"), str):
        d["extends"] = os.path.normpath(os.path.join(os.path.dirname(path), d["extends"]))
    return d


def extends_cases(a, fz):
    """Chains and cycles of `extends`, and targets that are missing or a folder."""
    w = os.path.join(a.work, "extends")
    os.makedirs(w, exist_ok=True)
    flagship = os.path.join(ROOT, "scenes", "wurster.toml")
    deep = 60
    for i in range(deep):
        nxt = flagship if i == deep - 1 else os.path.join(w, f"chain{i + 1}.toml")
        with open(os.path.join(w, f"chain{i}.toml"), "w") as f:
            f.write(f'extends = "{nxt}"\nseed = {i + 1}\n')
    fz.scene("extends chain 60 deep", os.path.join(w, "chain0.toml"), False)
    for a_, b_ in (("cycle_a", "cycle_b"), ("cycle_b", "cycle_a")):
        with open(os.path.join(w, a_ + ".toml"), "w") as f:
            f.write(f'extends = "{os.path.join(w, b_ + ".toml")}"\n')
    fz.scene("extends cycle", os.path.join(w, "cycle_a.toml"), False)
    with open(os.path.join(w, "self.toml"), "w") as f:
        f.write(f'extends = "{os.path.join(w, "self.toml")}"\n')
    fz.scene("extends itself", os.path.join(w, "self.toml"), False)
    for name, target in (("missing", os.path.join(w, "nowhere.toml")), ("folder", w), ("empty name", "")):
        p = os.path.join(w, f"to_{name.replace(' ', '_')}.toml")
        with open(p, "w") as f:
            f.write(f'extends = "{target}"\n')
        fz.scene(f"extends to a {name}", p, False)
    fz.check("a scene that does not exist", [a.cli, "validate", os.path.join(w, "absent.toml")],
             os.path.join(w, "absent.toml"))
    fz.check("a folder as the scene", [a.cli, "validate", w], w)


def cli_cases(a, fz):
    flagship = os.path.join(ROOT, "scenes", "wurster.toml")
    cases = [
        ["validate"], ["run"], ["frobnicate"], ["validate", flagship, "--no-such-flag"],
        ["validate", flagship, "-n"], ["validate", flagship, "-n", "-5"], ["validate", flagship, "-n", "1e30"],
        ["validate", flagship, "-n", "abc"], ["validate", flagship, "--steps", "-1"],
        ["validate", flagship, "--time", "nan"], ["validate", flagship, "--time", "-1"],
        ["validate", flagship, "--time", "inf"], ["validate", flagship, "--set"], ["validate", flagship, "--set", "nonsense"],
        ["validate", flagship, "--set", "particles.count="], ["validate", flagship, "--set", "no.such.key=1"],
        ["validate", flagship, "--set", "particles.count=-3"], ["validate", flagship, "--set", "seed=99999999999999999999999"],
        ["validate", flagship, "-n", "99999999999999999999"], ["run", flagship, "--out"],
        ["validate", flagship, "--threads", "-2"], ["validate", flagship, "--kokkos-nonsense=3"],
    ]
    for c in cases:
        fz.check("command line: " + " ".join(x if x != flagship else "SCENE" for x in c), [a.cli] + c, None, (0, 2))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("cli")
    ap.add_argument("work")
    ap.add_argument("--cases", type=int, default=600)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--runs", type=int, default=6, help="few-step runs of mutants that validate")
    ap.add_argument("--timeout", type=float, default=60.0)
    a = ap.parse_args()
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    rng = random.Random(a.seed)
    fz = Fuzz(a)
    scenes = base_scenes()
    tree = os.path.join(a.work, "tree")   # the scene folders copied, for mutants of the original bytes
    for folder in sorted({os.path.dirname(p) for p in scenes}):
        shutil.copytree(folder, os.path.join(tree, os.path.relpath(folder, ROOT)))
    parsed = {}
    for p in scenes:
        with open(p, "rb") as f:
            data = f.read()
        parsed[p] = (data, tomllib.loads(data.decode()))
    for i in range(a.cases):
        base = rng.choice(scenes)
        data, doc = parsed[base]
        path = os.path.join(a.work, f"m{i:05d}_{os.path.basename(base)}")
        if rng.random() < 0.3:   # bytes
            original = rng.random() >= 0.5
            if original:
                # beside the copy of its folder, so that a relative `extends` still finds its scene
                path = os.path.join(tree, os.path.relpath(os.path.dirname(base), ROOT), os.path.basename(path))
            text, what = mutate_text(rng, data if original else
                                     toml_text(with_absolute_extends(json.loads(json.dumps(doc)), base)).encode())
            with open(path, "wb") as f:
                f.write(text)
        else:
            d = with_absolute_extends(json.loads(json.dumps(doc)), base)   # a deep copy (NaN-free originals)
            what = "; ".join(mutate_dict(rng, d) for _ in range(rng.choice([1, 1, 2, 3])))
            with open(path, "w", encoding="utf-8") as f:
                f.write(toml_text(d) + "\n")
        fz.scene(f"{os.path.basename(path)} ({what})", path, try_run=True)
    extends_cases(a, fz)
    cli_cases(a, fz)
    total = sum(fz.counts.values())
    print(f"scene fuzz (seed {a.seed}): {a.cases} mutants of {len(scenes)} scenes, extends chains and cycles, "
          f"command lines: {total} checked, {fz.counts.get(0, 0)} valid, {fz.counts.get(2, 0)} refused with a "
          f"message, {fz.runs} few-step runs, {len(fz.failures)} failures")
    if fz.failures:
        print("FAIL:\n  " + "\n  ".join(fz.failures[:60]))
        sys.exit(1)


if __name__ == "__main__":
    main()
