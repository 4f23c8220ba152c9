#!/usr/bin/env bash
# Installs everything demx needs on Debian 12 (run as root): the C libraries its crates link
# (HDF5, fontconfig/freetype for plots), the two codes it cross-validates against (LIGGGHTS 3.8 and
# YADE 2023.02, Debian's packages), a Rust toolchain when none is present, and builds demx.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq build-essential pkg-config curl ca-certificates \
    libhdf5-dev libfontconfig1-dev libfreetype-dev liggghts yade >/dev/null
if ! command -v cargo >/dev/null 2>&1; then
    if [ -f "$HOME/.cargo/env" ]; then . "$HOME/.cargo/env"; fi
fi
if ! command -v cargo >/dev/null 2>&1; then
    curl -sSf https://sh.rustup.rs | sh -s -- -y --profile minimal
    . "$HOME/.cargo/env"
fi
cd "$(dirname "$0")/.."
cargo build --release
echo "demx built: $(pwd)/target/release/demx"
