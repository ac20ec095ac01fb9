#!/usr/bin/env bash
# Robots killed and paused at random moments (issue #16): `comutar sim fleet3.json --processes
# --restart-after 4`, three robots, two transports and a survey. FAULTS times, at moments, on
# robots and of kinds drawn from SEED, a robot's process is SIGKILLed (the simulator restarts it
# 4 s of mission time later, as a service manager would) or, with KINDS=kill,pause, paused
# (SIGSTOP for 1 to 8 s, then SIGCONT). Every task must complete, every killed robot must be
# restarted, and no task may ever have two running holders, checked from the robots' own logs
# (holders.awk). With LOSS > 0 the run goes over UDP in a namespace that drops LOSS % of the
# datagrams (exit 77, skipped, when that needs root and is not).
# Usage: random_faults.sh <comutar> <scenario dir> <seed> <domain> [faults=3] [kinds=kill] [loss=0] [speed=2]
# (TRANSPORT=udp in the environment: UDP only without loss; HOLDER_LEASE=L: the dispatcher's
# --holder-lease, 0 for no fencing; unset, its default.)
set -euo pipefail
comutar=$1
dir=$2
seed=$3
domain=$4
faults=${5:-3}
kinds=${6:-kill}
loss=${7:-0}
speed=${8:-2}
here=$(cd "$(dirname "$0")" && pwd)
if [[ "${RANDOM_FAULTS_INNER:-}" == 1 ]]; then  # the run and its faults (inside the namespace with LOSS)
  transport=()
  ((loss == 0)) || transport=(--transport udp)
  [[ -z "${TRANSPORT:-}" ]] || transport=(--transport "$TRANSPORT")  # e.g. udp without loss
  lease=()
  [[ -z "${HOLDER_LEASE:-}" ]] || lease=(--holder-lease "$HOLDER_LEASE")  # fencing (docs/auction.md)
  "$comutar" sim "$dir/fleet3.json" --processes --restart-after 4 --speed "$speed" -d "$domain" -o "$OUT" \
    --no-images "${transport[@]}" "${lease[@]}" > "$OUT/sim.log" 2>&1 &
  sim=$!
  for _ in $(seq 600); do grep -q "won by" "$OUT/sim.log" && break; sleep 0.1; done
  IFS=, read -r -a kind_list <<< "$kinds"
  RANDOM=$seed
  for k in $(seq "$faults"); do
    sleep "$((2 + RANDOM % 9)).$((RANDOM % 10))"  # 2.0 to 10.9 s of wall clock
    victim=r$((1 + RANDOM % 3))
    kind=${kind_list[$((RANDOM % ${#kind_list[@]}))]}
    pause="$((1 + RANDOM % 7)).$((RANDOM % 10))"  # drawn whatever the kind: a seed's moments stay put
    kill -0 "$sim" 2>/dev/null || break
    pid=$(sed -n "s/.*started robot $victim (pid \([0-9]*\),.*/\1/p" "$OUT/sim.log" | tail -1)
    if [[ -z "$pid" ]] || ! kill -0 "$pid" 2>/dev/null; then
      echo "fault $k: $victim not running" >> "$OUT/faults"
    elif [[ "$kind" == kill ]]; then
      kill -9 "$pid" && echo "fault $k: kill $victim (pid $pid)" >> "$OUT/faults"
    else
      kill -STOP "$pid" && echo "fault $k: pause $victim (pid $pid) ${pause} s" >> "$OUT/faults"
      sleep "$pause"
      kill -CONT "$pid"
    fi
  done
  wait "$sim"
  exit $?
fi
source "$here/../integration/prologue.sh"
test_prologue random_faults
mkdir -p "$work/out"
touch "$work/out/faults"
set +e
if ((loss == 0)); then
  OUT="$work/out" RANDOM_FAULTS_INNER=1 bash "$0" "$@" > "$work/run.log" 2>&1
else
  OUT="$work/out" RANDOM_FAULTS_INNER=1 "$here/lossy_netns.sh" "$loss" bash "$0" "$@" > "$work/run.log" 2>&1
fi
rc=$?
set -e
((rc == 77)) && { cat "$work/run.log"; exit 77; }
log="$work/out/sim.log"
made=$(grep -c "(pid" "$work/out/faults" || true)
killed=$(grep -c ": kill " "$work/out/faults" || true)
((made > 0)) || fail "seed $seed: no fault was made ($(tr '\n' ';' < "$work/out/faults"))"
((rc == 0)) || fail "seed $seed: the run failed (exit $rc) after: $(tr '\n' ';' < "$work/out/faults")"
grep -q "all tasks completed" "$log" || fail "seed $seed: not every task completed"
seen=$(grep -c "ended on its own (killed by signal 9)" "$log" || true)
((seen == killed)) || fail "seed $seed: ${killed} kill(s) made, the simulator saw ${seen}"
deaf=$(grep -l "clock has stood still" "$work/out"/r*.log || true)
[[ -z "$deaf" ]] || fail "seed $seed: a robot stopped after a fault, deaf to the simulator: ${deaf}"
restarted=$(grep -c "robot r[0-9]* restarts" "$log" || true)
((restarted == killed)) || fail "seed $seed: ${killed} kill(s), ${restarted} restart(s): $(grep "ended on its own" "$log" | tr "\n" ";")"
holders=$(awk -v tol=0.1 -f "$here/holders.awk" "$log" "$work/out"/r*.log) || {
  echo "$holders"; fail "seed $seed: a task had two running holders"; }
# Re-allocation: from a holder's end by a kill (mission time, the simulator's line) to the task's
# next holder's start.
realloc=$(awk '
  /^\[sim t=[0-9.]+\] the process of robot [^ ]+ ended on its own \(killed by signal 9\)/ {
    t = $2; sub(/^t=/, "", t); sub(/\]$/, "", t); died[$7, t + 0] = 1 }
  /^holding: / { n++; task[n] = $2; who[n] = $3; from[n] = substr($6, 3) + 0; to[n] = substr($8, 3) + 0 }
  END { for (i = 1; i <= n; i++) if ((who[i], to[i]) in died) {
          best = -1
          for (j = 1; j <= n; j++) if (task[j] == task[i] && j != i && from[j] >= to[i] && (best < 0 || from[j] < best)) best = from[j]
          if (best >= 0) printf "%s%s of %s %.1f s", (k++ ? ", " : ""), task[i], who[i], best - to[i] } }' \
  "$log" - <<< "$holders")
mission=$(grep -o 'all tasks completed: total [0-9.]*' "$log" | awk '{print $5}')
awards=$(grep -c "won by" "$log" || true)
what=$(sed -n 's/^fault [0-9]*: \(kill\|pause\) \(r[0-9]*\) (pid [0-9]*)\( [0-9.]* s\)\{0,1\}/\1 \2\3/p' "$work/out/faults" | paste -sd, -)
echo "seed $seed, ${loss} % loss: ${made} fault(s) (${what}), every task completed at t=${mission}, ${awards} award(s), $(tail -1 <<< "$holders"); re-allocated after a kill (mission s): ${realloc:-none held}"
