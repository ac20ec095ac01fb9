#!/usr/bin/env python3
"""What the dashboard shows of Fig. 4 across processes (issue #19), read from /api/fleet as the
page reads it: the box where the right robot sees it (a box-pose producer connected through the
query protocol), the left robot's import fed by the right robot's export (what feeds each input,
from rt/comutar/robot_states), the left push's round won by a coalition of both robots, and each
robot's footprint. `comutar sim scenarios/box_push/fig4.json --processes --http 0`.

Usage: dashboard_fig4.py COMUTAR SCENARIO DOMAIN
"""
import json
import shutil
import sys
import tempfile
import time
import urllib.request

from comutar_run import Run


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    comutar, scenario, domain = sys.argv[1:]
    work = tempfile.mkdtemp(prefix="comutar_dashboard_fig4.")
    run = Run(comutar, scenario, domain, work)
    seen = {}
    try:
        url = run.url(90)
        deadline = time.time() + 90
        while url and time.time() < deadline and len(seen) < 4:
            try:
                with urllib.request.urlopen(url + "/api/fleet", timeout=5) as r:
                    look(json.loads(r.read()), seen)
            except OSError:
                pass
            time.sleep(0.3)
    finally:
        run.stop()
    missing = [w for w in ("box", "import fed by the right robot's export", "a coalition of both robots", "footprints")
               if w not in seen]
    if missing:
        print("FAIL: the dashboard's snapshot never showed: " + "; ".join(missing))
        print(run.tail())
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
