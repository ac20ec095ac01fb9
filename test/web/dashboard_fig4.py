#!/usr/bin/env python3
"""What the dashboard shows of Fig. 4 across processes (issue #19), read from /api/fleet as the
page reads it: the box where the right robot sees it (a box-pose producer connected through the
query protocol), the left robot's import fed by the right robot's export (what feeds each input,
from rt/comutar/robot_states), the left push's round won by a coalition of both robots, and each
robot's footprint. `comutar sim scenarios/box_push/fig4.json --processes --http 0`.

Usage: dashboard_fig4.py COMUTAR SCENARIO DOMAIN
"""
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import urllib.request


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    comutar, scenario, domain = sys.argv[1:]
    work = tempfile.mkdtemp(prefix="comutar_dashboard_fig4.")
    log = os.path.join(work, "sim.log")
    run = subprocess.Popen([comutar, "sim", scenario, "--processes", "--speed", "2", "-d", domain, "-o",
                            os.path.join(work, "out"), "--no-images", "--http", "0"],
                           stdout=open(log, "w"), stderr=subprocess.STDOUT, start_new_session=True)
    seen = {}
    try:
        url = None
        deadline = time.time() + 90
        while time.time() < deadline and len(seen) < 4:
            if url is None:
                m = re.search(r"HTTP on (http://127\.0\.0\.1:\d+)/", open(log, errors="replace").read())
                url = m.group(1) if m else None
            if run.poll() is not None and url is None:
                break
            if url:
                try:
                    with urllib.request.urlopen(url + "/api/fleet", timeout=5) as r:
                        s = json.loads(r.read())
                except OSError:
                    s = None
                if s:
                    look(s, seen)
            time.sleep(0.3)
    finally:
        if run.poll() is None:
            os.killpg(run.pid, signal.SIGTERM)
            try:
                run.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(run.pid, signal.SIGKILL)
    missing = [w for w in ("box", "import fed by the right robot's export", "a coalition of both robots", "footprints")
               if w not in seen]
    if missing:
        print("FAIL: the dashboard's snapshot never showed: " + "; ".join(missing))
        print(open(log, errors="replace").read()[-5000:])
        shutil.rmtree(work, ignore_errors=True)
        sys.exit(1)
    print("ok: " + "; ".join(f"{k} ({v})" for k, v in seen.items()))
    shutil.rmtree(work, ignore_errors=True)


def look(s, seen):
    for b in s.get("boxes", []):
        if isinstance(b.get("x"), (int, float)) and isinstance(b.get("y"), (int, float)):
            seen.setdefault("box", f"{b['id']} at ({b['x']:.2f}, {b['y']:.2f})")
    robots = {r["id"]: r for r in s.get("robots", [])}
    for a in robots.get("left", {}).get("actions", []):
        for i in a.get("inputs", []):
            if i["source"].startswith("right/export_data/"):
                seen.setdefault("import fed by the right robot's export", f"left/{a['instance']}.{i['port']} <- {i['source']}")
    for a in s.get("auctions", []):
        w = a.get("winner") or {}
        robots_in = {m.split("/")[0] for m in w.get("coalition", [])}
        if {"left", "right"} <= robots_in:
            seen.setdefault("a coalition of both robots", f"{a['task']}: {' '.join(w['coalition'])}")
    radii = [r.get("footprint_radius") for r in robots.values()]
    if len(radii) == 2 and all(isinstance(x, (int, float)) and x > 0 for x in radii):
        seen.setdefault("footprints", ", ".join(f"{k} {r['footprint_radius']} m" for k, r in robots.items()))


if __name__ == "__main__":
    main()
