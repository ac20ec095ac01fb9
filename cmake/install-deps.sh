#!/usr/bin/env bash
# Installs every Debian package comutar needs to build, test and run its demo.
# Idempotent: when everything is present it prints nothing and touches nothing.
set -euo pipefail

packages=(
  # toolchain
  g++ cmake ninja-build ccache pkg-config git
  # packaging: the .deb (cpack) computes its dependencies with dpkg-shlibdeps
  dpkg-dev file
  # DDS: Fast DDS 2.9, its IDL generator (needs a JRE, pulled by apt) and tools
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  # geometry and collision
  libeigen3-dev libfcl-dev libccd-dev
  # manifests, command line, logging
  nlohmann-json3-dev libcli11-dev libspdlog-dev
  # DDS Security: certificates and signed documents (libcrypto), and openssl to inspect them
  libssl-dev openssl
  # the task service's store and HTTP API (curl: the README's HTTP example)
  libsqlite3-dev libcpp-httplib-dev curl
  # tests: GoogleTest, JSON Schema validation of example manifests, Cyclone DDS interop
  libgtest-dev libgmock-dev python3 python3-jsonschema cyclonedds-dev cyclonedds-tools
  # the layout test measures function lengths with pmccabe; clang checks the lock annotations and
  # builds the fuzz harnesses (libFuzzer, ASan and UBSan runtimes: only recommended by clang)
  pmccabe clang libclang-rt-14-dev
  # fault tests: packet loss in a network namespace (ip netns, nftables drop rules)
  iproute2 nftables
  # the dashboard's browser test: a real Chromium driven through chromedriver by Selenium
  chromium chromium-driver python3-selenium
  # benchmarks and figures
  libbenchmark-dev gnuplot-nox
)

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "installed" ]] || missing+=("$p")
done
((${#missing[@]} == 0)) && exit 0

if [[ $(id -u) -ne 0 ]]; then
  echo "install-deps: missing packages: ${missing[*]}" >&2
  echo "install-deps: run as root (or: sudo $0)" >&2
  exit 1
fi
echo "install-deps: installing ${#missing[@]} package(s): ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
