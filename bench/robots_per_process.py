#!/usr/bin/env python3
"""What hosting robots together saves in `comutar sim --processes` (issue #20 item 1, docs/fleet.md).

Generates a scenario of N robots (copies of scenarios/transport_survey/r1.json on a grid) with N/2
transports, then runs it with `--robots-per-process K` for each K given, one after the other, on
one domain. For each run it prints: the robot processes; the wall seconds from the command's start
to the simulator's clock starting (every robot on the domain with its devices); the CPU seconds of
the whole run (the simulator, the dispatcher and every robot process, reaped: RUSAGE_CHILDREN); the
peak resident memory of all of them together (sampled every 0.2 s from /proc); the simulated
seconds per wall second; and how many tasks completed. The first K is the baseline of the ratios.

Usage: bench/robots_per_process.py [--build build] [--robots 12] [--per-process 1,4,12]
                                   [--speed 4] [--duration 60] [--domain 62]
"""
import argparse
import json
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SURVEY = os.path.join(ROOT, "scenarios", "transport_survey")
ROWS = [-5, 5, 3.5, -2]  # y of the start rows, 8 robots each, clear of the world's obstacles


def write_scenario(folder, robots, duration):
    """N robots on a 2 m grid over the survey world, N/2 transports between its sides."""
    shutil.copy(os.path.join(SURVEY, "world.json"), folder)
    with open(os.path.join(SURVEY, "r1.json")) as f:
        manifest = json.load(f)
    placements, script, tasks = [], [], []
    for i in range(robots):
        rid = f"r{i + 1}"
        manifest["id"] = rid
        with open(os.path.join(folder, f"{rid}.json"), "w") as f:
            json.dump(manifest, f)
        x, y = -7 + 2 * (i % 8), ROWS[(i // 8) % len(ROWS)]
        placements.append({"manifest": f"{rid}.json", "pose": [x, y, 0]})
        script += [{"at": 0, "robot": rid, "activate": "localize"}, {"at": 0, "robot": rid, "activate": "avoid"}]
    for k in range(max(1, robots // 2)):
        y = -4 + (k % 5) * 2
        tasks.append({"id": f"t{k + 1}", "kind": "transport", "at": 0.1 + 0.5 * k,
                      "params": {"producer_x": -5, "producer_y": y, "consumer_x": 5, "consumer_y": y, "trips": 1,
                                 "corridor": 3, "weight": 2}})
    scenario = {"name": f"robots_per_process_{robots}", "world": "world.json", "duration": duration, "time_step": 0.05,
                "allocation": "auction", "tasks": tasks, "robots": placements, "supervision": {"multitask": True},
                "script": script}
    path = os.path.join(folder, "scenario.json")
    with open(path, "w") as f:
        json.dump(scenario, f, indent=1)
    return path


def descendants_rss(pid):
    """Resident kB of pid and every process below it."""
    children = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
            children.setdefault(int(fields[1]), []).append(int(entry))
        except OSError:
            continue
    total, todo = 0, [pid]
    while todo:
        p = todo.pop()
        todo += children.get(p, [])
        try:
            with open(f"/proc/{p}/status") as f:
                m = re.search(r"VmRSS:\s+(\d+)", f.read())
            total += int(m.group(1)) if m else 0
        except OSError:
            continue
    return total


def run(comutar, scenario, robots, per_process, args, out):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    log_path = os.path.join(out, "sim.log")
    cmd = [comutar, "sim", scenario, "--processes", "--robots-per-process", str(per_process), "--speed", str(args.speed),
           "-d", str(args.domain), "-w", "60", "-o", out, "--no-images"]
    start = time.monotonic()
    clock_at, peak = None, 0
    with open(log_path, "w") as log:
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
        while proc.poll() is None:
            peak = max(peak, descendants_rss(proc.pid))
            if clock_at is None:
                with open(log_path) as f:
                    if re.search(r"\[sim\] \d+ robot\(s\) on domain", f.read()):
                        clock_at = time.monotonic() - start
            time.sleep(0.2)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    with open(log_path) as f:
        text = f.read()
    m = re.search(r"([0-9.]+) s simulated in ([0-9.]+) s", text)
    if proc.returncode not in (0, 1) or m is None:
        sys.exit(f"error: the run with --robots-per-process {per_process} failed (exit {proc.returncode}); its log: {log_path}")
    started = len(re.findall(r"\] started robots? ", text))
    return {
        "per_process": per_process, "processes": started, "startup": clock_at or float("nan"),
        "cpu": (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime),
        "simulated": float(m.group(1)), "wall": float(m.group(2)), "rss_mb": peak / 1024.0,
        "completed": len(re.findall(r"\[sim\] task \S+: completed", text)),
    }


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--build", default=os.path.join(ROOT, "build"))
    p.add_argument("--robots", type=int, default=12)
    p.add_argument("--per-process", default="1,4,12")
    p.add_argument("--speed", type=float, default=4.0)
    p.add_argument("--duration", type=float, default=60.0)
    p.add_argument("--domain", type=int, default=62)
    args = p.parse_args()
    comutar = os.path.join(args.build, "bin", "comutar")
    if not os.access(comutar, os.X_OK):
        sys.exit(f"error: {comutar} is missing: build first (cmake/dev.sh build)")
    groupings = [int(k) for k in args.per_process.split(",")]
    if not 1 <= args.robots <= 8 * len(ROWS):
        sys.exit(f"error: --robots from 1 to {8 * len(ROWS)} (the start grid's places)")
    if any(k < 1 for k in groupings):
        sys.exit("error: --per-process takes counts of at least 1")
    work = tempfile.mkdtemp(prefix="comutar_rpp_")
    try:
        scenario = write_scenario(work, args.robots, args.duration)
        cpus = os.cpu_count()
        model = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
        print(f"# {args.robots} robots, {max(1, args.robots // 2)} transports, --speed {args.speed}, up to {args.duration} s "
              f"simulated; {cpus} cores, {model}; {time.strftime('%Y-%m-%d')}")
        print(f"{'per process':>11} {'processes':>9} {'startup s':>9} {'CPU s':>7} {'CPU/sim s':>9} {'peak MB':>8} "
              f"{'MB/robot':>8} {'x real':>6} {'tasks done':>10}  ratios to the first (CPU/sim s, MB)")
        base = None
        for k in groupings:
            out = os.path.join(work, f"k{k}")
            os.makedirs(out)
            r = run(comutar, scenario, args.robots, k, args, out)
            per_sim = r["cpu"] / max(r["simulated"], 1e-9)
            base = base or (per_sim, r["rss_mb"])
            print(f"{k:>11} {r['processes']:>9} {r['startup']:>9.1f} {r['cpu']:>7.1f} {per_sim:>9.2f} {r['rss_mb']:>8.0f} "
                  f"{r['rss_mb'] / args.robots:>8.1f} {r['simulated'] / max(r['wall'], 1e-9):>6.2f} {r['completed']:>10}  "
                  f"{per_sim / base[0]:.2f} {r['rss_mb'] / base[1]:.2f}", flush=True)
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
