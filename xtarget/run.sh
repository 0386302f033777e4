#!/usr/bin/env bash
# Cross-target check: the flight software computes bit-identical results on the host and
# on both flight targets.
#
# 1. `sil fly` flies the default scenario on the host with the bus trace on
#    (`sim.capture=true`) and writes `trace.bin`: every uplink byte the flight software
#    received and every downlink byte it emitted, step by step (`fsw::replay`).
# 2. `sil bus replay` replays it into a fresh flight software on the host.
# 3. `xtarget` is built with the trace embedded for the host, `thumbv7em-none-eabihf` (twice:
#    as the target defaults, single-precision FPU with doubles in software, and with
#    `-C target-cpu=cortex-m7`, the Cortex-M7's double-precision FPU of STM32H7-class flight
#    computers) and `riscv32imac-unknown-none-elf`, and the three target builds run under
#    QEMU's user-mode emulators (`qemu-arm`, `qemu-riscv32`; Debian package
#    `qemu-user-static`).
# Every replay compares each downlink byte with the recording and prints one summary line;
# the check passes when every run succeeds and all the lines are equal.
#
# Usage: xtarget/run.sh [--set KEY=VALUE ...]   (scenario overrides for the recorded flight)
# Needs: the Rust targets (`rustup target add thumbv7em-none-eabihf
# riscv32imac-unknown-none-elf`) and qemu-arm(-static), qemu-riscv32(-static) on PATH.
set -euo pipefail
cd "$(dirname "$0")/.."

emulator() {
  for c in "$1-static" "$1"; do
    if command -v "$c" >/dev/null 2>&1; then echo "$c"; return 0; fi
  done
  echo "xtarget/run.sh: $1 not found (Debian: apt-get install qemu-user-static)" >&2
  return 1
}
QEMU_ARM=$(emulator qemu-arm)
QEMU_RV32=$(emulator qemu-riscv32)

dir=target/xtarget
mkdir -p "$dir"
cargo build --release -q -p sil
target/release/sil fly --set sim.capture=true "$@" --out "$dir/fly" >/dev/null
trace="$(pwd)/$dir/fly/trace.bin"
echo "trace: $trace ($(wc -c <"$trace") bytes)"

declare -A line
line[host-sil]=$(target/release/sil bus replay "$trace")

export RLV_TRACE="$trace"
cargo build --release -q -p xtarget
line[host-xtarget]=$(target/release/xtarget)
for t in thumbv7em-none-eabihf riscv32imac-unknown-none-elf; do
  cargo build --release -q -p xtarget --target "$t"
done
# The double-precision build has its own target directory, so that the two builds do not
# replace each other.
m7=target/xtarget-cortex-m7
CARGO_TARGET_DIR=$m7 RUSTFLAGS="-C target-cpu=cortex-m7" \
  cargo build --release -q -p xtarget --target thumbv7em-none-eabihf
# The emulated replays run side by side (about 2 minutes each with doubles in software,
# 15 s with the Cortex-M7's). The emulated stack is 256 MiB: the flight software lives on it
# (about 2 MB).
t0=$SECONDS
$QEMU_ARM -s 268435456 target/thumbv7em-none-eabihf/release/xtarget >"$dir/thumbv7em.out" &
arm=$!
$QEMU_RV32 -s 268435456 target/riscv32imac-unknown-none-elf/release/xtarget >"$dir/riscv32imac.out" &
rv=$!
status=0
# Both ARM builds call themselves `thumbv7em` in their progress lines: this one's are tagged.
$QEMU_ARM -s 268435456 "$m7/thumbv7em-none-eabihf/release/xtarget" >"$dir/cortex-m7.out" \
  2> >(sed -u 's/^/[cortex-m7] /' >&2) ||
  { echo "thumbv7em-none-eabihf (cortex-m7): exit status $?" >&2; status=1; }
wait $arm || { echo "thumbv7em-none-eabihf: exit status $?" >&2; status=1; }
wait $rv || { echo "riscv32imac-unknown-none-elf: exit status $?" >&2; status=1; }
echo "emulated replays: $((SECONDS - t0)) s wall, side by side"
line[thumbv7em-none-eabihf]=$(cat "$dir/thumbv7em.out")
line[thumbv7em-cortex-m7-fp64]=$(cat "$dir/cortex-m7.out")
line[riscv32imac-unknown-none-elf]=$(cat "$dir/riscv32imac.out")

ref=${line[host-sil]}
for k in host-sil host-xtarget thumbv7em-none-eabihf thumbv7em-cortex-m7-fp64 \
  riscv32imac-unknown-none-elf; do
  printf '%-30s %s\n' "$k" "${line[$k]}"
  [ "${line[$k]}" = "$ref" ] || { echo "xtarget/run.sh: $k differs from the host" >&2; status=1; }
done
case "$ref" in
  "replay steps="*) ;;
  *) echo "xtarget/run.sh: the host replay failed" >&2; status=1 ;;
esac
[ $status -eq 0 ] && echo "xtarget/run.sh: identical on the host and the three target builds"
exit $status
