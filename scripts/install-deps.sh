#!/usr/bin/env bash
# Installs every build and test dependency of aerotune: Debian packages,
# and the npm packages pinned in third_party/node/package-lock.json (the
# report's charting library, embedded at build time, and the browser
# driver of its test, which drives Debian's chromium: nothing downloads a
# browser). Idempotent: what is present is left alone; prints what it did.
# Usage: scripts/install-deps.sh [--fixtures]
#   --fixtures  also install the independent tools (python3-scipy, and
#               python3-matplotlib for docs/figures/) that the
#               scripts under tests/fixtures/ use to regenerate fixtures.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libeigen3-dev libnlopt-cxx-dev coinor-libipopt-dev libsundials-dev
  libyaml-cpp-dev libcli11-dev libfmt-dev nlohmann-json3-dev libkissfft-dev
  libceres-dev
  libgtest-dev libgmock-dev libbenchmark-dev valgrind
  chromium chromium-driver
)
# Node.js and npm: Debian's, unless a node with npm is already installed.
if ! command -v npm >/dev/null 2>&1; then packages+=(nodejs npm); fi
if [[ "${1:-}" == "--fixtures" ]]; then
  packages+=(python3-numpy python3-scipy python3-yaml python3-matplotlib octave octave-control)
fi

# libceres-dev depends on libatlas-base-dev, whose BLAS and LAPACK outrank
# the reference ones in the alternatives system: when this script brings
# ATLAS in, the reference libraries the other dependencies were built and
# tested against stay selected.
atlas_before=no
if dpkg-query -W -f='${Status}' libatlas3-base 2>/dev/null | grep -q "install ok installed"; then
  atlas_before=yes
fi

missing=()
for p in "${packages[@]}"; do
  if dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    :
  else
    missing+=("$p")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
else
  if [[ $(id -u) -ne 0 ]]; then SUDO=sudo; else SUDO=; fi
  echo "install-deps: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
  echo "install-deps: installed ${#missing[@]} package(s)"
  if [[ $atlas_before == no ]]; then
    arch_dir=/usr/lib/x86_64-linux-gnu
    for link in libblas.so.3 libblas.so liblapack.so.3 liblapack.so; do
      name="${link}-x86_64-linux-gnu"
      family="${link%%.so*}"; family="${family#lib}"
      reference="$arch_dir/$family/$link"
      if [[ -e $reference ]] && update-alternatives --query "$name" 2>/dev/null | grep -q "^Value: .*/atlas/"; then
        $SUDO update-alternatives --quiet --set "$name" "$reference"
        echo "install-deps: kept the reference $link selected (not ATLAS's)"
      fi
    done
  fi
fi

# The npm packages, exactly as the lock file pins them; again only when the
# installed tree was made from another lock file.
node_dir="$(cd "$(dirname "$0")/.." && pwd)/third_party/node"
stamp="$node_dir/node_modules/.aerotune-package-lock.json"
if [[ -f "$stamp" ]] && cmp -s "$stamp" "$node_dir/package-lock.json"; then
  echo "install-deps: npm packages already installed (third_party/node)"
else
  echo "install-deps: npm ci in third_party/node"
  (cd "$node_dir" && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund --loglevel=error)
  cp "$node_dir/package-lock.json" "$stamp"
fi
