#!/usr/bin/env bash
# The cost of a fleet against its size (issue #20 item 5): auction_dds_bench with the robots
# hosted by one `comutar fleet`-style process, for 2 to 200 robots, drawn with gnuplot. Each
# figure's title says the machine and the date, so that the next run's regressions show.
# Usage: bench/scale_curves.sh [build dir] [output dir] [sizes] [instances]
#   defaults: build, docs/images, 2,5,10,20,50,100,200, 1
# Writes <out>/scale_table.txt (the bench's table), scale_latency.png (award p50 and p99),
# scale_messages.png (DDS samples per auction) and scale_cost.png (CPU and memory per robot).
set -euo pipefail
build=${1:-build}
out=${2:-docs/images}
sizes=${3:-2,5,10,20,50,100,200}
instances=${4:-1}
bench="$build/bench/auction_dds_bench"
[ -x "$bench" ] || { echo "error: $bench is missing: build first (ninja -C $build auction_dds_bench)" >&2; exit 1; }
command -v gnuplot > /dev/null || { echo "error: gnuplot is missing (cmake/install-deps.sh installs it)" >&2; exit 1; }
mkdir -p "$out"
table="$out/scale_table.txt"
# Independent auctions only up to 20 robots: past that, N rounds at once outlast their windows.
# PLOT_ONLY=1 draws the figures again from the table a previous run left.
if [ -z "${PLOT_ONLY:-}" ]; then
  "$bench" --mode fleet --robots "$sizes" --instances "$instances" --independent-upto 20 --domain "${COMUTAR_BENCH_DOMAIN:-63}" \
    | tee "$table"
fi
data=$(mktemp)
trap 'rm -f "$data"' EXIT
grep -E '^ +[0-9]+ ' "$table" > "$data" || { echo "error: the bench printed no figures" >&2; exit 1; }
machine="$(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'), $(. /etc/os-release && echo "$PRETTY_NAME")"
when=$(date -u +%Y-%m-%d)
plot() {  # plot <png> <title> <ylabel> <gnuplot plot clauses> [more settings]
  gnuplot <<EOF
set terminal pngcairo size 900,560 font "sans,11" noenhanced
set output "$1"
set title "$2\n$machine, $when"
set xlabel "robots (one fleet process, one DDS participant)"
set ylabel "$3"
set logscale x
set xtics (2, 5, 10, 20, 50, 100, 200)
set grid
set key top left
${5:-}
plot $4
EOF
}
# Columns: 1 robots, 2 p50_ms, 3 p99_ms, 4 tasks/s, 5 samples/auc, 6 quality, 9 joint tasks/s, 11 joint samples per task,
# 14 cpu_s, 15 rss_MB/robot
plot "$out/scale_latency.png" "Award latency, one auction at a time" "ms" \
  "'$data' using 1:2 with linespoints lw 2 title 'p50', '$data' using 1:3 with linespoints lw 2 title 'p99'"
plot "$out/scale_messages.png" "DDS samples per auction" "samples" \
  "'$data' using 1:5 with linespoints lw 2 title 'single-task auction', '$data' using 1:11 with linespoints lw 2 title 'joint round, per task'"
plot "$out/scale_cost.png" "What each robot costs" "resident MB per robot" \
  "'$data' using 1:15 with linespoints lw 2 title 'resident MB per robot (left)', '$data' using 1:(1000*\$14/\$1) axes x1y2 with linespoints lw 2 title 'CPU ms per robot, whole run (right)'" \
  "set y2label 'CPU ms per robot'
set y2tics
set ytics nomirror"
echo "wrote $table, $out/scale_latency.png, $out/scale_messages.png, $out/scale_cost.png"
