#!/usr/bin/env bash
# The same bits whatever the CPU helictl is built for: `.cargo/config.toml` builds for the
# CPU at hand (target-cpu=native); this builds helictl again for baseline x86-64 (SSE2) and
# checks that both write byte-identical outputs: the paper scenario (Dop853), a sampled-data
# scenario with model error (RK4, one lane), one with wind (the scalar path), turbulence and
# sensor noise (normal draws) and a Monte Carlo batch (four lanes). The native build runs a
# second time with glibc's math dispatched as for a CPU without FMA or AVX2 (its `exp` and
# `log` give other bits there): helictl's results must not depend on the C library.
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
for build in native portable plain-libc; do
  if [ "$build" = portable ]; then bin=target/portable/release; else bin=target/release; fi
  if [ "$build" = plain-libc ]; then tunables=glibc.cpu.hwcaps=-FMA,-AVX2; else tunables=; fi
  mkdir -p "$work/$build"
  # The same command line for all three (metrics.json records it): `helictl` from PATH, in a
  # directory of its own, writing relative outputs.
  (
    cd "$work/$build"
    export PATH="$repo/$bin:$PATH" GLIBC_TUNABLES="$tunables"
    for s in paper digital-100hz-mass-error gusty-hover dryden-moderate-helix digital-delay-noise; do
      helictl run "$repo/scenarios/$s.toml" --no-plots --out "$s" >/dev/null || [ $? -le 3 ]
    done
    helictl montecarlo "$repo/scenarios/montecarlo-paper.toml" --runs 8 --seed 3 --threads 2 \
      --out montecarlo >/dev/null
    rm -rf montecarlo/figures
  )
done
diff -r "$work/native" "$work/portable"
diff -r "$work/native" "$work/plain-libc"
echo "native and baseline x86-64 builds, and glibc's math without FMA, wrote the same bytes"
