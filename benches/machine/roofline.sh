#!/bin/bash
# The machine's limits for the roofline estimate of docs/performance.md ("Where the
# time goes"): sustained triad bandwidth from memory, L3 and L2, and one core's peak
# double-precision FMA rate (4 lanes, 10 independent chains). Needs gcc.
# usage: benches/machine/roofline.sh
set -e
DIR=$(cd "$(dirname "$0")" && pwd)
OUT=$(mktemp -d)
gcc -O3 -march=native -o "$OUT/roofline" "$DIR/roofline.c"
"$OUT/roofline"
rm -rf "$OUT"
