#!/usr/bin/env python3
"""Process-level front-end benchmark (issue 12): `sdlc check` and `sdlc lower -o` as whole
processes, start-up, reading and writing included.

Usage: python3 crates/sdlc-lower/benches/process.py [SDLC [ROUNDS [BASELINE_SDLC]]]
  SDLC           the binary to measure (default target/release/sdlc)
  ROUNDS         interleaved rounds (default 5)
  BASELINE_SDLC  another sdlc binary (e.g. a build of an older commit) measured in the
                 same rounds, for before/after ratios

The 35 MB scene is `gen_many.py 512 16` from ../shared/bench, written to a temporary
directory, and the macro scene the twin of `sdlc_benchgen::macro_heavy(500)` (512,000
objects from 16 KB of three-deep `use`s). After the table, one line per goal of issue 12
says where it stands (the macro scene's objects/s are the whole process's, which has no
goal: the 5 M objects/s goal is the expansion, printed by the frontend bench). Each round
runs every command once, interleaved, and also `cat FILE` (read the
file and exit: the process baseline). Wall time is the best and the median of the rounds,
with the spread (max/min); peak RSS is the child's ru_maxrss; `cpu s` is the least user +
system time of the rounds (less sensitive to the machine's load than wall time). Run it under the machine's
bench lock: `flock /work/bench.lock python3 ...`.
"""
import os, shutil, statistics, subprocess, sys, tempfile, time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.normpath(os.path.join(HERE, "../../.."))


def run(argv):
    """Wall seconds, peak RSS in bytes and CPU seconds (user + system) of one child."""
    # posix_spawn (vfork-like), so that the child's peak RSS does not start from a copy of
    # this Python process.
    null = [(os.POSIX_SPAWN_OPEN, 1, os.devnull, os.O_WRONLY, 0),
            (os.POSIX_SPAWN_OPEN, 2, os.devnull, os.O_WRONLY, 0)]
    exe = argv[0] if os.path.isabs(argv[0]) else shutil.which(argv[0])
    t = time.perf_counter()
    pid = os.posix_spawn(exe, argv, os.environ, file_actions=null)
    _, status, usage = os.wait4(pid, 0)
    secs = time.perf_counter() - t
    code = os.waitstatus_to_exitcode(status)
    if code not in (0, 1):
        sys.exit(f"{argv}: exit status {code}")
    return secs, usage.ru_maxrss * 1024, usage.ru_utime + usage.ru_stime


def macro_heavy(grids):
    """The twin of sdlc_benchgen::macro_heavy: `grids` uses of a 32x32 grid of cells."""
    s = "light 10 10 10 1 1 1\n"
    s += "def cell { push translate 0.1 0 0 scale 0.04 0.04 0.04 sphere pop translate 0.1 0 0 }\n"
    s += "def row { push" + " use cell" * 32 + " pop translate 0 0.1 0 }\n"
    s += "def grid { push" + " use row" * 32 + " pop translate 0 0 0.1 }\n"
    for g in range(grids):
        s += "diffuse %.3f 0.5 0.5 use grid\n" % ((g % 100) / 100)
    return s


def main():
    sdlc = sys.argv[1] if len(sys.argv) > 1 else os.path.join(REPO, "target/release/sdlc")
    rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    other = sys.argv[3] if len(sys.argv) > 3 else None
    gen = os.path.join(REPO, "../shared/bench/gen_many.py")
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([sys.executable, gen, "512", "16", tmp], check=True,
                       stdout=subprocess.DEVNULL)
        big = os.path.join(tmp, "many_512.sdl")
        grids = 500
        mac = os.path.join(tmp, "macro_500.sdl")
        with open(mac, "w") as f:
            f.write(macro_heavy(grids))
        small = os.path.join(REPO, "scenes/seed-glowing.sdl")
        out = os.path.join(tmp, "out.json")
        cases = [("cat (baseline)", ["cat", big], big)]
        for name, exe in [("", sdlc)] + ([("base ", other)] if other else []):
            cases += [
                (f"{name}check 35 MB", [exe, "check", big], big),
                (f"{name}lower -o 35 MB", [exe, "lower", big, "-o", out], big),
                (f"{name}check 0.7 KB", [exe, "check", small], small),
                (f"{name}check macro", [exe, "check", mac], mac),
            ]
        results = {c[0]: [] for c in cases}
        for _ in range(rounds):
            for name, argv, _ in cases:
                results[name].append(run(argv))
        with open("/proc/loadavg") as f:
            load = f.read().split()[:3]
        print(f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {rounds} rounds, "
              f"load {' '.join(load)}")
        base = min(r[0] for r in results["cat (baseline)"])
        print(f"{'command':>22} {'best s':>8} {'median':>8} {'spread':>7} {'MB/s':>7} "
              f"{'x cat':>7} {'peak MB':>8} {'x source':>8} {'cpu s':>7}")
        for name, _, path in cases:
            secs = [r[0] for r in results[name]]
            peak = max(r[1] for r in results[name])
            cpu = min(r[2] for r in results[name])
            size = os.path.getsize(path)
            best = min(secs)
            print(f"{name:>22} {best:>8.3f} {statistics.median(secs):>8.3f} "
                  f"{max(secs) / best:>7.2f} {size / 1e6 / best:>7.1f} {best / base:>7.2f} "
                  f"{peak / 1e6:>8.1f} {peak / size:>8.2f} {cpu:>7.3f}")
        objects = grids * 1024
        best = {name: min(r[0] for r in results[name]) for name, _, _ in cases}
        peak = {name: max(r[1] for r in results[name]) for name, _, _ in cases}
        size = {name: os.path.getsize(path) for name, _, path in cases}
        print("issue 12 goals (best of the rounds):")
        print(f"  check 35 MB >= 100 MB/s: {size['check 35 MB'] / 1e6 / best['check 35 MB']:.1f} MB/s")
        print(f"  lower -o 35 MB >= 50 MB/s: "
              f"{size['lower -o 35 MB'] / 1e6 / best['lower -o 35 MB']:.1f} MB/s")
        print(f"  check peak RSS <= 4x the source: "
              f"{peak['check 35 MB'] / size['check 35 MB']:.2f}x")
        print(f"  check 0.7 KB <= 5 ms: {best['check 0.7 KB'] * 1e3:.1f} ms")
        print(f"  check macro ({objects} objects from {grids} three-deep `use grid`s), the whole "
              f"process: {objects / best['check macro'] / 1e6:.2f} M objects/s; no goal: the "
              f"goal of 5 M objects/s is the expansion, printed by the frontend bench")
        if other:
            for name in ("check 35 MB", "lower -o 35 MB", "check 0.7 KB", "check macro"):
                print(f"  {name}: {best['base ' + name] / best[name]:.2f}x faster than the "
                      f"baseline binary")

if __name__ == "__main__":
    main()
