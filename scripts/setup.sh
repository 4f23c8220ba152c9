#!/usr/bin/env bash
# Installs everything demx needs on Debian 12 (run as root): the C libraries its crates link
# (HDF5, fontconfig/freetype for plots), the three codes it cross-validates against (LIGGGHTS 3.8,
# YADE 2023.02 and LAMMPS 29 Sep 2021, Debian's packages), a Rust toolchain when none is present,
# and builds demx.
# Each stage prints a line when it starts and its duration when it ends; apt's own output goes
# to /tmp/demx-setup-apt.log (its last lines are shown if it fails).
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
cd "$(dirname "$0")/.."

stage() {
    local what=$1
    shift
    local t0=$SECONDS
    echo "setup: $what ..."
    "$@"
    echo "setup: $what done in $((SECONDS - t0)) s"
}

apt_log=/tmp/demx-setup-apt.log
apt_quiet() {
    if ! "$@" >>"$apt_log" 2>&1; then
        tail -n 30 "$apt_log" >&2
        echo "setup: '$*' failed (full log: $apt_log)" >&2
        return 1
    fi
}

: >"$apt_log"
stage "apt-get update" apt_quiet apt-get update
stage "apt-get install (HDF5, fonts, LIGGGHTS, YADE, LAMMPS: a few minutes on a bare machine)" \
    apt_quiet apt-get install -y build-essential pkg-config curl ca-certificates \
    libhdf5-dev libfontconfig1-dev libfreetype-dev liggghts yade lammps
if ! command -v cargo >/dev/null 2>&1; then
    if [ -f "$HOME/.cargo/env" ]; then . "$HOME/.cargo/env"; fi
fi
if ! command -v cargo >/dev/null 2>&1; then
    stage "Rust toolchain (rustup)" sh -c 'curl -sSf https://sh.rustup.rs | sh -s -- -y --profile minimal'
    . "$HOME/.cargo/env"
fi
stage "cargo build --release (several minutes on 2 cores)" cargo build --release
echo "demx built: $(pwd)/target/release/demx"
