"""The environment of an MPI launch (tests/mpi_ranks.py, tests/readme_commands.py) under the
sanitizer build (tools/sanitize.sh): LeakSanitizer off in the ranks that mpiexec starts. Open MPI
unloads its components (dlclose) before the leak check, so what they keep until exit has no
module to be named by and tests/sanitizers/lsan.supp cannot suppress it; AddressSanitizer and
UndefinedBehaviorSanitizer stay on. Without the sanitizers (no ASAN_OPTIONS) nothing changes."""


def mpi_rank_env(env):
    opts = env.get("ASAN_OPTIONS")
    return env if opts is None else dict(env, ASAN_OPTIONS=opts + ":detect_leaks=0")
