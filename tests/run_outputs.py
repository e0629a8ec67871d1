"""The outputs of two runs compared (tests/mpi_ranks.py, tests/fault_injection.py): every CSV table
and XDMF index byte for byte, summary.json value for value but the keys that describe the machine, and every
dataset of the snapshots and the gas field."""
import json
import os

# summary.json keys that describe the machine and the split, not the run
MACHINE_KEYS = {"threads", "ranks", "wall_clock_s", "statistics_wall_clock_s", "sort_wall_clock_s",
                "particle_steps_per_s", "spinup_wall_s", "spinup_mlups"}


def differences(a, b, path=""):
    """Paths where two parsed JSON values differ, the machine's keys left out."""
    if isinstance(a, dict) and isinstance(b, dict):
        out = []
        for k in sorted(set(a) | set(b)):
            if k in MACHINE_KEYS:
                continue
            if k not in a or k not in b:
                out.append(f"{path}/{k}: only in one")
            else:
                out += differences(a[k], b[k], f"{path}/{k}")
        return out
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{path}: {len(a)} against {len(b)} entries"]
        return [d for i, (x, y) in enumerate(zip(a, b)) for d in differences(x, y, f"{path}[{i}]")]
    return [] if a == b else [f"{path}: {a!r} against {b!r}"]


def snapshot_differences(d1, d2):
    """Datasets that differ between two runs' HDF5 outputs: every snapshot and the gas field."""
    import h5py
    import numpy as np
    out = []
    snaps = os.path.join(d1, "snapshots")
    files = [os.path.join("snapshots", n) for n in sorted(os.listdir(snaps))] if os.path.isdir(snaps) else []
    if os.path.exists(os.path.join(d1, "gas_field.h5")):
        files.append("gas_field.h5")
    for name in files:
        other = os.path.join(d2, name)
        if not os.path.exists(other):
            out.append(f"{name}: missing")
            continue
        with h5py.File(os.path.join(d1, name), "r") as f, h5py.File(other, "r") as g:
            names = []
            f.visit(lambda n: names.append(n) if isinstance(f[n], h5py.Dataset) else None)
            for n in names:
                if n not in g or not np.array_equal(f[n][()], g[n][()]):
                    out.append(f"{name}:{n} differs")
    return out


def table_differences(ref, d, what, ignore=("restart_step",)):
    """The CSV tables and the XDMF indexes byte for byte and summary.json value for value (but
    `ignore` and the machine's keys), each difference prefixed with `what`."""
    bad = []
    for t in sorted(n for n in os.listdir(ref) if n.endswith((".csv", ".xdmf"))):
        other = os.path.join(d, t)
        if not os.path.exists(other):
            bad.append(f"{what}: {t} missing")
            continue
        with open(os.path.join(ref, t), "rb") as f, open(other, "rb") as g:
            if f.read() != g.read():
                bad.append(f"{what}: {t} differs")
    with open(os.path.join(ref, "summary.json")) as f, open(os.path.join(d, "summary.json")) as g:
        a, b = json.load(f), json.load(g)
    for k in ignore:
        a.pop(k, None)
        b.pop(k, None)
    return bad + [f"{what}: summary.json{p}" for p in differences(a, b)]
