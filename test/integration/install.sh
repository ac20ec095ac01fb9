#!/usr/bin/env bash
# The install tree and the Debian package, as a packager and a user meet them (#14, item 9):
# `cmake --install` puts all 11 shipped plugins, the IDL, the JSON schemas, the scenarios as
# examples, the docs and the licence in the prefix; the installed CLI runs the README's
# scenarios from there (one across processes); pkg-config builds a plugin the installed CLI
# loads; `cpack` builds a .deb that installs under /usr, stripped, with its Debian dependencies.
# Usage: install.sh <comutar build dir>
set -euo pipefail
build=$1
source "$(dirname "$0")/prologue.sh"
test_prologue install

prefix="$work/prefix"
cmake --install "$build" --prefix "$prefix" > "$work/install.log" || fail "cmake --install failed"
comutar="$prefix/bin/comutar"
plugins="$prefix/lib/comutar/plugins"
for p in read_laser localize detect_obstacle detect_box push_box export_data import_data avoid_obstacle relay_data \
         transport survey; do
  [[ -f "$plugins/libcomutar_$p.so" ]] || fail "plugin $p is not installed"
  "$comutar" plugin-info "comutar_$p" > /dev/null || fail "the installed CLI cannot load comutar_$p"
done
[[ $(ls "$plugins" | wc -l) -eq 11 ]] || fail "expected 11 plugins in $plugins: $(ls "$plugins")"
for f in share/comutar/idl/comutar/msg/Auction.idl share/comutar/idl/comutar/msg/Framework.idl \
         share/comutar/idl/sensor_msgs/msg/LaserScan.idl share/comutar/idl/rmw_dds_common/msg/ParticipantEntitiesInfo.idl \
         share/comutar/ros2/comutar/package.xml share/comutar/ros2/comutar/msg/RobotAnnouncement.msg \
         share/comutar/schemas/robot.schema.json share/comutar/web/index.html share/comutar/web/dashboard.js \
         share/comutar/schemas/scenario.schema.json share/comutar/examples/scenarios/box_push/scenario.json \
         share/doc/comutar/plugin-guide.md share/doc/comutar/LICENSE share/doc/comutar/README.md; do
  [[ -f "$prefix/$f" ]] || fail "$f is not installed"
done
"$comutar" --version | grep -q "^comutar " || fail "the installed CLI has no --version"
# The installed IDL is the wire form, and another vendor's compiler takes every file unchanged.
grep -q "module msg { module dds_ {" "$prefix/share/comutar/idl/comutar/msg/Framework.idl" ||
  fail "the installed IDL does not name the types as the wire does"
grep -q "struct RobotAnnouncement_ {" "$prefix/share/comutar/idl/comutar/msg/Framework.idl" ||
  fail "the installed IDL has no RobotAnnouncement_"
idl_count=0
while IFS= read -r -d '' f; do
  idlc -x final -I "$prefix/share/comutar/idl" -o "$work/idlc" "$f" > "$work/idlc.log" 2>&1 ||
    fail "Cyclone's idlc rejects the installed $(basename "$f"): $(cat "$work/idlc.log")"
  idl_count=$((idl_count + 1))
done < <(mkdir -p "$work/idlc" && find "$prefix/share/comutar/idl" -name '*.idl' -print0)
(( idl_count >= 26 )) || fail "only $idl_count IDL files installed"

# The README's scenarios, run by the installed CLI from the installed examples.
ex="$prefix/share/comutar/examples/scenarios"
"$comutar" demo "$ex/admission_demo/scenario.json" > "$work/demo.log" || fail "demo failed"
"$comutar" sim "$ex/transport_survey/scenario.json" -o "$work/ts" > "$work/ts.log" || fail "transport_survey failed"
[[ -s "$work/ts/trajectories.png" ]] || fail "no figures from the installed CLI"
for s in box_push/scenario.json box_push/alone.json box_push/fault.json transport_survey/come_and_go.json; do
  "$comutar" sim "$ex/$s" --no-images -o "$work/run" > "$work/run.log" 2>&1 || fail "$s failed with the installed CLI"
done
"$comutar" sim "$ex/transport_survey/run_a.json" "$ex/transport_survey/run_b.json" "$ex/transport_survey/run_c.json" \
  --no-images -o "$work/fig9" > "$work/fig9.log" 2>&1 || fail "Fig. 9 failed with the installed CLI"
"$comutar" sim "$ex/box_push/fig4.json" --processes -d 211 -w 20 --no-images -o "$work/fig4" > "$work/fig4.log" 2>&1 ||
  fail "Fig. 4 across processes failed with the installed CLI"
grep -q "all tasks completed" "$work/fig4.log" || fail "Fig. 4 across processes did not complete"

# The installed dispatcher serves the installed dashboard.
"$comutar" dispatcher --store "$work/tasks.db" --http 0 -d 211 > "$work/dispatcher.log" 2>&1 &
dispatcher=$!
pids+=($dispatcher)
wait_for "$work/dispatcher.log" "dashboard from $prefix/share/comutar/web" 10 ||
  fail "the installed dispatcher does not serve the installed dashboard: $(cat "$work/dispatcher.log")"
port=$(grep -o "127.0.0.1:[0-9]*" "$work/dispatcher.log" | cut -d: -f2)
curl -sf "http://127.0.0.1:$port/" | grep -q "dashboard.js" || fail "the installed dashboard's page is not served"
kill "$dispatcher"

# pkg-config: a plugin built by hand against the installed SDK.
export PKG_CONFIG_PATH="$prefix/lib/pkgconfig"
[[ $(pkg-config --variable=plugindir comutar) -ef "$plugins" ]] || fail "pkg-config's plugindir is not $plugins"
cat > "$work/hello.cpp" <<'CPP'
#include <comutar/comutar.hpp>
namespace {
struct Hello final : comutar::Action {
  static comutar::ActionManifest manifest() { return {.name = "hello", .description = "says hello"}; }
  comutar::Status step(comutar::ActionContext&) override { return {}; }
  std::vector<comutar::ConstraintFunction> constraints(const comutar::ActionContext&) const override { return {}; }
};
}  // namespace
COMUTAR_PLUGIN("hello", registrar) { registrar.add_action<Hello>(); }
CPP
# shellcheck disable=SC2046
g++ -shared -fPIC -fvisibility=hidden -o "$work/libhello.so" "$work/hello.cpp" $(pkg-config --cflags --libs comutar) ||
  fail "a plugin does not build with pkg-config's flags"
"$comutar" plugin-info "$work/libhello.so" | grep -q '"name": "hello"' || fail "the pkg-config plugin does not load"

# The Debian package.
(cd "$build" && cpack -G DEB -B "$work/deb" > "$work/cpack.log" 2>&1) || fail "cpack failed: $(tail -5 "$work/cpack.log")"
deb=$(ls "$work"/deb/comutar_*.deb)
dpkg-deb -f "$deb" Depends > "$work/depends.txt"
for dep in libfastrtps libfcl libspdlog libstdc++6; do
  grep -q "$dep" "$work/depends.txt" || fail "the .deb does not depend on $dep: $(cat "$work/depends.txt")"
done
dpkg-deb -c "$deb" > "$work/contents.txt"
for f in ./usr/bin/comutar ./usr/lib/comutar/plugins/libcomutar_transport.so ./usr/share/comutar/idl/comutar/msg/Auction.idl \
         ./usr/share/comutar/web/index.html \
         ./usr/share/doc/comutar/LICENSE ./usr/lib/pkgconfig/comutar.pc; do
  grep -q " $f\$" "$work/contents.txt" || fail "the .deb has no $f"
done
dpkg-deb -x "$deb" "$work/root"
file "$work/root/usr/bin/comutar" | grep -q ", stripped" || fail "the packaged executable is not stripped"
echo "install: 11 plugins, $idl_count IDL files (idlc takes each), the ROS 2 package, schemas, examples, docs, the dashboard; the installed CLI ran the README's scenarios; pkg-config and the .deb work"
