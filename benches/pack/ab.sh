#!/bin/bash
# Packed-bed throughput of two jkrdem builds side by side (before/after a change), in
# one run, alternating: A, B, A, B, ... REPS rounds; prints each round's B/A ratio and
# the median.
# usage: benches/pack/ab.sh REPO_A REPO_B N LW WINDOW REPS THREADS OUTDIR
#   REPO_A, REPO_B: checkouts with `cargo build --release --examples` done (each reads
#   its own benches/pack/peer_template.toml, so the two may speak different study
#   dialects); THREADS: team size of the timed window (1 or 2).
# The scene is throughput.sh's (in.pack cloud, E/100, the sds mapping), deposited to
# t = 2.5e-4 s, then WINDOW steps of the bed are timed (examples/pack_bench.rs).
set -e
A=$(cd "$1" && pwd); B=$(cd "$2" && pwd); N=$3; LW=$4; W=$5; REPS=$6; TH=$7; OUT=$8
mkdir -p "$OUT"; cd "$OUT"
KROLL=$(python3 -c "
import math
E,nu,g,Rs=7e8,0.17,0.05,2.5e-6
Es=E/(2*(1-nu**2)); print(repr(2*Es*(9*math.pi*g*Rs**2/Es)**(1/3)))")
for side in A B; do
  ROOT=${!side}
  sed -e "s/^count = .*/count = $N/" -e "s/^box_width = .*/box_width = $LW/" -e "s/^max_time = .*/max_time = 2.5e-4/" \
      -e "s/^rest_energy = .*/rest_energy = 1e-12/" \
      -e "s/^rolling_damping = .*/rolling_damping = 0.7906\nrolling_stiffness = $KROLL\nrolling_friction = 0.1/" \
      -e "s/^surface_energy = 1e-9/surface_energy = 1e-9\nresistance = { mu = 0.5, damping = 0.0642, rolling = false, twisting = false }/" \
      "$ROOT/benches/pack/peer_template.toml" > jk_$side.toml
done
rm -f ab.txt
for REP in $(seq 1 $REPS); do
  for side in A B; do
    ROOT=${!side}
    PACK_BENCH_RAYON=0 PACK_BENCH_THREADS=$TH "$ROOT/target/release/examples/pack_bench" jk_$side.toml $W \
      | grep "packed window (team)" | sed "s/^/round $REP $side: /" | tee -a ab.txt
  done
done
python3 - <<'PY'
import re, statistics as st
r = {}
for line in open("ab.txt"):
    m = re.match(r"round (\d+) ([AB]): .*?([0-9.e+]+) particle-steps/s", line)
    if m: r[(int(m[1]), m[2])] = float(m[3])
rounds = sorted({k for k, _ in r})
ratios = [r[(k, "B")] / r[(k, "A")] for k in rounds]
for k, q in zip(rounds, ratios):
    print(f"round {k}: A {r[(k,'A')]:.3e}, B {r[(k,'B')]:.3e} particle-steps/s, B/A {q:.3f}")
print(f"median: A {st.median(r[(k,'A')] for k in rounds):.3e}, B {st.median(r[(k,'B')] for k in rounds):.3e}, B/A {st.median(ratios):.3f}")
PY
