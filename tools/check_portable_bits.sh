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
for build in native portable; do
  if [ "$build" = native ]; then bin=target/release/helictl; else bin=target/portable/release/helictl; fi
  for s in paper digital-100hz-mass-error gusty-hover; do
    "$bin" run "scenarios/$s.toml" --no-plots --out "$work/$build/$s" >/dev/null
  done
  "$bin" montecarlo scenarios/montecarlo-paper.toml --runs 8 --seed 3 --threads 2 \
    --out "$work/$build/montecarlo" >/dev/null
  rm -rf "$work/$build/montecarlo/figures"
done
diff -r "$work/native" "$work/portable"
echo "native and baseline x86-64 builds wrote the same bytes"
