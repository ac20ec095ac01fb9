# Who ran which task when, from the robots' own logs (issue #16): a robot holds a task from its
# line "task T (ROUND): in the coalition of R/..., started" (R itself: the holder, not a member)
# until "task T (ROUND) withdrawn by ...", "task T (ROUND): held still, ..." (its lease lapsed:
# it is not stepped and does not move; "task T (ROUND): goes on, ..." opens it again),
# "task T (ROUND): let go, ..." (at its "since t=",
# when its process last ran before a pause; a withdraw taken on resuming from a pause counts from
# the pause too), or the end of its
# process (the simulator's "[sim t=X] the process of robot R ended on its own", from sim.log,
# read first). Prints every holding, then each pair of different robots holding the same task at
# the same time for more than TOL seconds, and exits 1 if there is one.
# Usage: awk -v tol=0.1 -f holders.awk sim.log r1.log r2.log ...
function num(s) { sub(/^t=/, "", s); return s + 0 }
function close_at(key, t) { if (key in open_at) { n++; task[n] = open_task[key]; who[n] = open_robot[key];
                              rnd[n] = open_round[key]; from[n] = open_at[key]; to[n] = t; closed_by[n] = who[n]; delete open_at[key] } }
function next_death(r, t,   k, best) { best = end_t
  for (k = 1; k <= deaths[r]; k++) if (death[r, k] >= t && death[r, k] < best) best = death[r, k]
  return best }
function flush(r,   key) { for (key in open_at) if (open_robot[key] == r) close_at(key, next_death(r, open_at[key])) }
BEGIN { end_t = 1e12; if (tol == "") tol = 0.1 }
FNR == 1 && NR != 1 { if (robot != "") flush(robot); robot = "" }
NR == FNR {  # sim.log
  if (match($0, /^\[sim t=[0-9.]+\] the process of robot [^ ]+ ended on its own/)) {
    split(substr($0, RSTART, RLENGTH), w, " "); r = w[7]; t = num(w[2]); deaths[r]++; death[r, deaths[r]] = t
  }
  if (match($0, /all tasks completed: total [0-9.]+/)) { split(substr($0, RSTART, RLENGTH), w, " "); end_t = w[5] + 0 }
  next
}
# "[R t=T] this process did not run for G s since t=X": R ran nothing after X until it resumed;
# a withdraw it took on resuming (stamped with the clock it then had, after X) ended the holding
# at X, as a let-go does.
match($0, /^\[[^ ]+ t=[0-9.e+-]+\] this process did not run for [0-9.]+ s since t=[0-9.]+/) {
  split(substr($0, 2), w, " "); r = w[1]; robot = r; x = $0; sub(/.* since t=/, "", x); x += 0
  for (i = 1; i <= n; i++) if (closed_by[i] == r && to[i] > x) to[i] = x
  next
}
match($0, /^\[[^ ]+ t=[0-9.e+-]+\] task [^ ]+ \([^)]*\)/) {
  split(substr($0, 2, RLENGTH - 1), w, " "); r = w[1]; robot = r; t = num(w[2]); id = w[4]; round = w[5]
  gsub(/[():]/, "", round)
  key = r SUBSEP id SUBSEP round
  if ($0 ~ /: in the coalition of [^ ]+, started/) {
    lead = $0; sub(/.*: in the coalition of /, "", lead); sub(/\/.*/, "", lead)
    if (lead != r) next
    # an interval still open from a process that has died since is closed at its death
    for (k in open_at) if (open_robot[k] == r && next_death(r, open_at[k]) <= t) close_at(k, next_death(r, open_at[k]))
    open_at[key] = t; open_task[key] = id; open_robot[key] = r; open_round[key] = round; led[key] = 1
  } else if ($0 ~ /: goes on, /) {
    if ((key in led) && !(key in open_at)) { open_at[key] = t; open_task[key] = id; open_robot[key] = r; open_round[key] = round }
  } else if ($0 ~ /: held still, / || $0 ~ / withdrawn by /) {
    close_at(key, t)
  } else if ($0 ~ /: let go, /) {  # "... did not run for 6.1 s since t=12.30, ...": it stopped then
    since = $0
    if (sub(/.* since t=/, "", since)) t = since + 0
    close_at(key, t)
  }
}
END {
  if (robot != "") flush(robot)
  bad = 0
  for (i = 1; i <= n; i++) printf "holding: %s %s %s from t=%.2f to t=%.2f\n", task[i], who[i], rnd[i], from[i], (to[i] >= 1e12 ? -1 : to[i])
  for (i = 1; i <= n; i++) for (j = i + 1; j <= n; j++) {
    if (task[i] != task[j] || who[i] == who[j]) continue
    lo = (from[i] > from[j] ? from[i] : from[j]); hi = (to[i] < to[j] ? to[i] : to[j])
    if (hi - lo > tol) { bad++; printf "TWO HOLDERS: %s held by %s (%s) and %s (%s) from t=%.2f to t=%.2f\n", task[i], who[i], rnd[i], who[j], rnd[j], lo, hi }
  }
  printf "%d holding(s), %d overlap(s) of two holders\n", n, bad
  exit bad > 0
}
