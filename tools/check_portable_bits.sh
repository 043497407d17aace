#!/usr/bin/env bash
# The same bits whatever the CPU helictl is built for: `.cargo/config.toml` builds for the
# CPU at hand (target-cpu=native); this builds helictl again for baseline x86-64 (SSE2) and
# checks that both write byte-identical outputs: the paper scenario (Dop853), a sampled-data
# scenario with model error (RK4, one lane), one with wind (the scalar path) and a Monte
# Carlo batch (four lanes).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "$(uname -m)" != "x86_64" ]; then
  echo "not x86_64: nothing to compare"
  exit 0
fi
cargo build --release --quiet --bin helictl
RUSTFLAGS="-C target-cpu=x86-64" CARGO_TARGET_DIR=target/portable \
  cargo build --release --quiet --bin helictl
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
repo=$(pwd)
for build in native portable; do
  if [ "$build" = native ]; then bin=target/release; else bin=target/portable/release; fi
  mkdir -p "$work/$build"
  # The same command line for both (metrics.json records it): `helictl` from PATH, in a
  # directory of its own, writing relative outputs.
  (
    cd "$work/$build"
    export PATH="$repo/$bin:$PATH"
    for s in paper digital-100hz-mass-error gusty-hover; do
      helictl run "$repo/scenarios/$s.toml" --no-plots --out "$s" >/dev/null
    done
    helictl montecarlo "$repo/scenarios/montecarlo-paper.toml" --runs 8 --seed 3 --threads 2 \
      --out montecarlo >/dev/null
    rm -rf montecarlo/figures
  )
done
diff -r "$work/native" "$work/portable"
echo "native and baseline x86-64 builds wrote the same bytes"
