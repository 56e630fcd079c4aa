#!/bin/bash
# Where the packing engine's time goes: perf profiles (sampled, call graphs from DWARF
# line tables) of a deposition and of the packed bed, one thread, the throughput.sh
# scene (in.pack cloud of N spheres, E/100, sds mapping).
# usage: benches/pack/profile.sh OUTDIR [N] [LW] [WINDOW]
# Builds the examples with line tables into OUTDIR/target (a separate build: minutes),
# deposits to t = 2.5e-4 s and runs WINDOW packed-bed steps (default 40000) under
# `perf record`, then prints the self time by function of the whole run and of the
# window alone (the samples after the deposition, by time share). Needs perf.
set -e
OUT=$1; N=${2:-2000}; LW=${3:-12}; W=${4:-40000}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
mkdir -p "$OUT"; OUT=$(cd "$OUT" && pwd)
(cd "$ROOT" && CARGO_PROFILE_RELEASE_DEBUG=line-tables-only cargo build --release --examples --target-dir "$OUT/target")
BIN=$OUT/target/release/examples
cd "$OUT"
sed -e "s/^count = .*/count = $N/" -e "s/^box_width = .*/box_width = $LW/" -e "s/^max_time = .*/max_time = 2.5e-4/" \
    -e "s/^rest_energy = .*/rest_energy = 1e-12/" "$ROOT/benches/pack/peer_template.toml" > jk.toml
KROLL=$(python3 -c "
import math
E,nu,g,Rs=7e8,0.17,0.05,2.5e-6
Es=E/(2*(1-nu**2)); print(repr(2*Es*(9*math.pi*g*Rs**2/Es)**(1/3)))")
sed -i -e "s/^rolling_damping = .*/rolling_damping = 0.7906\nrolling_stiffness = $KROLL\nrolling_friction = 0.1/" \
    -e "s/^surface_energy = 1e-9/surface_energy = 1e-9\nresistance = { mu = 0.5, damping = 0.0642, rolling = false, twisting = false }/" jk.toml
PACK_BENCH_THREADS=1 PACK_BENCH_RAYON=0 perf record -F 499 -g --call-graph dwarf,8192 -o perf.data \
    "$BIN/pack_bench" jk.toml "$W" | tee bench.txt
DEP=$(sed -n 's/^deposition: .* wall \([0-9.]*\) s.*/\1/p' bench.txt)
WIN=$(sed -n 's/^packed window (team): .* steps, \([0-9.]*\) s.*/\1/p' bench.txt)
FROM=$(python3 -c "print(int(100 * $DEP / ($DEP + $WIN)) + 2)")
echo "== whole run (deposition ${DEP} s, window ${WIN} s): self time"
perf report -i perf.data --no-children --sort sym --stdio -g none 2>/dev/null | grep '%' | grep -v '^#' | head -12
echo "== the packed-bed window (samples from ${FROM}% of the run on): self time"
perf report -i perf.data --time "${FROM}%-100%" --no-children --sort sym --stdio -g none 2>/dev/null | grep '%' | grep -v '^#' | head -12
echo "== the window, inclusive (inlined frames)"
perf report -i perf.data --time "${FROM}%-100%" --children --sort sym --stdio -g none 2>/dev/null | grep '%' | grep -v '^#' \
    | grep -E 'run$|flush|evaluate_batch|kernel|to_tangent_plane|min_image|one \(inlined|drift|rebuild|pair_candidates|check_drift|wall_step' | head -20
