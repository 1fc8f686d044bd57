#!/usr/bin/env python3
"""Run one fuzz target for a budget of CPU seconds, not wall seconds.

On a shared machine a fuzzer niced below builds and benchmarks gets whatever a core has
left, so `-max_total_time` (wall time) says little about how much it explored. This wrapper
runs the target's libFuzzer binary in plain mode, reads its CPU time from /proc, and sends
SIGINT (libFuzzer then prints its final statistics) once the budget is spent. A crash,
timeout or OOM ends a plain-mode run early: the finding is saved and the run resumes on the
same corpus until the budget is used. Every finding is replayed alone at once (at normal
priority): libFuzzer's timeouts are wall-clock, so a run paused by a benchmark (SIGSTOP, see
a benchmark wrapper) reports the unit it was in as a timeout or slow unit;
one that passes when replayed is moved to `artifacts/not-reproduced/`. It prints one
summary line per process and a total.

    python3 fuzz/cpu_budget.py TARGET SECONDS WORKDIR [--nice N]

WORKDIR gets `corpus/` (fresh inputs; seeded from fuzz/seeds/TARGET), `artifacts/` and
`log-K.txt`. Build first: `cargo fuzz build -s none` (from the repository root).
"""

import os
import re
import signal
import subprocess
import sys
import time

FUZZ = os.path.dirname(os.path.abspath(__file__))
BIN = os.path.join(FUZZ, "target/x86_64-unknown-linux-gnu/release")
SDL_TARGETS = {"lex_parse", "pipeline", "ir_roundtrip", "fmt"}
TICK = os.sysconf("SC_CLK_TCK")


def cpu_seconds(pid):
    """CPU time used so far, and whether the process is asleep (not runnable, not stopped)."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICK, fields[0] in "SD"  # utime + stime


def reproduces(target, artifact):
    """Whether the finding fails again when run alone (a slow unit: takes a second or more,
    a tenth of libFuzzer's threshold); if not, it is set aside."""
    t0 = time.time()
    replay = subprocess.run(
        [os.path.join(BIN, target), "-timeout=5", "-rss_limit_mb=2048", artifact],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    slow = os.path.basename(artifact).startswith("slow-unit")
    if (slow and time.time() - t0 < 1) or (not slow and replay.returncode == 0):
        aside = os.path.join(os.path.dirname(artifact), "not-reproduced")
        os.makedirs(aside, exist_ok=True)
        os.rename(artifact, os.path.join(aside, os.path.basename(artifact)))
        return False
    return True


def main():
    args = sys.argv[1:]
    nice = 0
    if "--nice" in args:
        i = args.index("--nice")
        nice = int(args[i + 1])
        del args[i : i + 2]
    target, budget, work = args[0], float(args[1]), os.path.abspath(args[2])
    for d in ("corpus", "artifacts"):
        os.makedirs(os.path.join(work, d), exist_ok=True)
    used, execs, run = 0.0, 0, 0
    wall0 = time.time()
    while used < budget - 1:
        run += 1
        cmd = [
            os.path.join(BIN, target),
            os.path.join(work, "corpus"),
            os.path.join(FUZZ, "seeds", target if target != "fmt" else "lex_parse"),
            "-max_len=8192",
            "-timeout=5",
            "-close_fd_mask=3",
            "-print_final_stats=1",
            f"-artifact_prefix={work}/artifacts/",
        ]
        if target in SDL_TARGETS:
            cmd.append("-dict=" + os.path.join(FUZZ, "sdl.dict"))
        artifacts = os.path.join(work, "artifacts")
        before = set(os.listdir(artifacts))
        log_path = os.path.join(work, f"log-{run}.txt")
        with open(log_path, "w") as log:
            p = subprocess.Popen(
                cmd, stdout=log, stderr=log, preexec_fn=lambda: os.nice(nice)
            )
            spent, idle = 0.0, 0
            while p.poll() is None:
                try:
                    now, asleep = cpu_seconds(p.pid)
                except (FileNotFoundError, ProcessLookupError, IndexError):
                    break
                # Asleep without using CPU for two minutes is stuck, not starved or paused
                # (libFuzzer's timeout handler has been seen to deadlock after a pause).
                idle = idle + 1 if now == spent and asleep else 0
                spent = now
                if used + spent >= budget:
                    p.send_signal(signal.SIGINT)
                    p.wait()
                    break
                if idle > 60:
                    p.kill()
                    p.wait()
                    break
                time.sleep(2)
            p.wait()
        text = open(log_path, errors="replace").read()
        n = re.findall(r"stat::number_of_executed_units:\s*(\d+)", text)
        last = re.findall(r"#(\d+)\s+\w+\s+cov: (\d+) ft: (\d+) corp: (\d+)", text)
        ran = int(n[-1]) if n else (int(last[-1][0]) if last else 0)
        used += spent
        execs += ran
        # The artifacts this process wrote (its log may stop before naming one).
        new = sorted(set(os.listdir(artifacts)) - before - {"not-reproduced"})
        found = [f for f in new if reproduces(target, os.path.join(artifacts, f))]
        cov = last[-1][1:] if last else ("?", "?", "?")
        print(
            f"{target} run {run}: {spent:.0f} CPU-s, {ran} execs, "
            f"cov {cov[0]} ft {cov[1]} corpus {cov[2]}, exit {p.returncode}, "
            f"findings {found or 'none'}",
            flush=True,
        )
        if p.returncode == 0 or (spent < 1 and not found):
            break  # finished on its own, or cannot start: do not spin
    wall = time.time() - wall0
    rate = execs / used if used else 0
    print(
        f"{target} total: {used:.0f} CPU-s in {wall:.0f} s wall, {execs} execs, "
        f"{rate:.0f} exec/CPU-s",
        flush=True,
    )


if __name__ == "__main__":
    main()
