#!/usr/bin/env bash
# The task service's HTTP API (`comutar dispatcher --http`), driven by a real HTTP client
# (Python's urllib): it listens on 127.0.0.1 by default; a bad task is a 400 with its JSON path
# and stores nothing; 100 tasks posted back to back are each stored (201) and completed by two
# robot processes (test/data/quick: four 'quick' actions each), none twice; a task shows its
# history; unknown tasks are 404, and cancelling a finished one is a 409. Submitting and
# cancelling need the dispatcher's --http-token: without it a POST is a 401 and stores nothing.
# Usage: dispatcher_http.sh <comutar executable> <quick robots dir> <test plugin dir> <domain id>
set -euo pipefail
comutar=$1
dir=$2
plugins=$3
domain=$4
source "$(dirname "$0")/prologue.sh"
test_prologue dispatcher_http

"$comutar" dispatcher --store "$work/tasks.db" --http 0 --http-token t0ken -d "$domain" > "$work/dispatcher.log" 2>&1 &
pids+=($!)
for r in q1 q2; do
  "$comutar" -P "$plugins" robot "$dir/$r.json" -d "$domain" -t 300 > "$work/$r.log" 2>&1 &
  pids+=($!)
done
wait_for "$work/dispatcher.log" "HTTP on http://127.0.0.1:" 10 || fail "the HTTP API did not start on 127.0.0.1"
wait_for "$work/dispatcher.log" " is active" 10 || fail "the dispatcher did not become active"
port=$(grep -o "127.0.0.1:[0-9]*" "$work/dispatcher.log" | cut -d: -f2)
for _ in $(seq 100); do [ "$("$comutar" robots -d "$domain" -w 1 2>/dev/null | head -1)" = "2 robot(s) on domain $domain" ] && break; done

python3 - "$port" "$work" <<'PY' || fail "the HTTP API did not do its job"
import json, sys, time, urllib.error, urllib.request

port, work = sys.argv[1], sys.argv[2]
base = f"http://127.0.0.1:{port}/api/tasks"

def call(method, url, body=None, token="t0ken"):
    data = None if body is None else (body if isinstance(body, bytes) else json.dumps(body).encode())
    headers = {"Content-Type": "application/json"}
    if token:
        headers["Authorization"] = "Bearer " + token
    req = urllib.request.Request(url, data=data, method=method, headers=headers)
    try:
        with urllib.request.urlopen(req, timeout=15) as r:
            return r.status, json.loads(r.read())
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read())

# No token, or another: 401, nothing stored.
for token in (None, "guess"):
    code, reply = call("POST", base, {"kind": "quick"}, token=token)
    assert code == 401 and "token" in reply["error"], (token, code, reply)
print("http: a POST without the token is 401")

# Bad tasks: 400 with the JSON path, nothing stored.
for body, path in [({"kind": "quick", "params": {"ticks": "many"}}, "/params/ticks"),
                   ({"kind": "quick", "params": {"ticks": 0}}, "/params/ticks"),
                   ({"kind": "quik"}, "/kind"),
                   ({"kind": "quick", "colour": "red"}, "/colour"),
                   (b"{not json", "/")]:
    code, reply = call("POST", base, body)
    assert code == 400, (body, code, reply)
    assert reply["error"].startswith(path), (body, reply)
    assert "nothing stored" in reply["error"], reply
code, table = call("GET", base)
assert code == 200 and table == [], table
print("http: bad tasks are 400 with their JSON path; none stored")

# 100 tasks back to back.
start = time.monotonic()
for i in range(100):
    code, reply = call("POST", base, {"id": f"q{i:03d}", "kind": "quick", "params": {"ticks": 3, "label": f"n{i}"}})
    assert code == 201 and reply["id"] == f"q{i:03d}", (i, code, reply)
posted = time.monotonic() - start
code, reply = call("POST", base, {"id": "q000", "kind": "quick"})
assert code == 400 and "exists already" in reply["error"], reply
# The same submission again (a client's retry): acknowledged as before, nothing stored twice.
code, reply = call("POST", base, {"id": "q001", "kind": "quick", "params": {"ticks": 3, "label": "n1"}})
assert code == 201 and reply["id"] == "q001", (code, reply)
deadline = time.monotonic() + 120
while time.monotonic() < deadline:
    code, table = call("GET", base)
    states = {t["id"]: t["state"] for t in table}
    if len(states) == 100 and all(s == "completed" for s in states.values()):
        break
    time.sleep(0.5)
done = time.monotonic() - start
assert len(states) == 100, len(states)
assert all(s == "completed" for s in states.values()), {k: v for k, v in states.items() if v != "completed"}
print(f"http: 100 tasks stored in {posted:.2f} s and completed in {done:.1f} s")

code, one = call("GET", base + "/q042")
assert code == 200, one
steps = [s["what"] for s in one["history"]]
assert steps[0] == "submitted" and "allocated" in steps and steps[-1] == "completed", steps
assert one["params"] == {"ticks": 3, "label": "n42"}, one["params"]
assert one["coalition"] and one["progress"] == 1.0, one
code, reply = call("DELETE", base + "/q042")
assert code == 409 and "completed already" in reply["error"], (code, reply)
code, reply = call("GET", base + "/nope")
assert code == 404, (code, reply)
code, reply = call("DELETE", base + "/nope")
assert code == 404, (code, reply)
code, reply = call("GET", f"http://127.0.0.1:{port}/api/robots")
assert code == 404 and "no such resource" in reply["error"], (code, reply)
print("http: history, 404 and 409 as documented")
PY
for i in $(seq -f "%03g" 0 99); do
  n=$(cat "$work/q1.log" "$work/q2.log" | grep -c "task q$i (.*started" || true)
  [ "$n" = 1 ] || fail "q$i started $n times"
done
echo "dispatcher_http: every task ran once"
