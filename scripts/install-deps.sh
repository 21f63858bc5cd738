#!/usr/bin/env bash
# Installs the Debian 12 packages fieldtune needs, only when some are missing.
# Idempotent and quiet when everything is present. Run as root (or with sudo available).
# Usage: scripts/install-deps.sh [build|test|bench|all|runtime]   (default: test)
# runtime: only the shared libraries the built fieldtune binary loads (the Docker image's last stage, docker/Dockerfile).
set -euo pipefail

build_packages=(
  g++ cmake make pkg-config git ca-certificates
  libeigen3-dev libnlopt-cxx-dev libnlopt-dev libboost-math-dev
  libcpp-httplib-dev nlohmann-json3-dev libsqlite3-dev sqlite3
  zlib1g-dev  # gzip of the pre-rendered /model bodies (server/codec/gzip.cc)
  ccache  # rebuilds and the second and third trees of make test reuse objects
)
test_packages=(
  libgtest-dev libgmock-dev libbenchmark-dev python3 python3-yaml curl
  python3-jsonschema  # tests/api/openapi_contract.py: every API test exchange checked against schema/openapi.yaml
  python3-optuna  # the field simulator's TPE strategy (tests/sim/optuna_tpe.py, ctest field_sim_criteria, make sim)
  chromium nodejs npm  # dashboard browser tests (playwright-core drives /usr/bin/chromium); npm ci in scripts/install-web.sh
  fonts-wqy-microhei   # a CJK font, so the 中文 screenshots of the browser tests show glyphs
  # libFuzzer targets (tests/fuzz): clang 16, as clang 14 (Debian's default) cannot capture a structured binding in
  # a lambda (C++20), and libFuzzer's runtime, which clang only recommends.
  clang-16 libclang-rt-16-dev
  lld  # links the clang trees' executables (CMakeLists.txt: 2 s -> 0.4 s each under the sanitizers)
)
bench_packages=(
  python3-statsmodels python3-numpy wrk
)
runtime_packages=(  # every library `ldd fieldtune` lists (tests/deploy/dockerfile_check.py checks with dpkg -S)
  libc6 libgcc-s1 libstdc++6 libsqlite3-0 libnlopt0 libcpp-httplib0.11 libssl3 zlib1g libbrotli1
)

want=("${build_packages[@]}")
case "${1:-test}" in
  build) ;;
  test) want+=("${test_packages[@]}") ;;
  bench|all) want+=("${test_packages[@]}" "${bench_packages[@]}") ;;
  runtime) want=("${runtime_packages[@]}") ;;
  *) echo "install-deps: unknown set '$1' (build|test|bench|all|runtime)" >&2; exit 2 ;;
esac

missing=()
for pkg in "${want[@]}"; do
  # A nodejs build that bundles npm (e.g. NodeSource's) conflicts with Debian's npm package: an npm command is enough.
  if [ "$pkg" = npm ] && command -v npm >/dev/null 2>&1; then continue; fi
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$pkg")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
