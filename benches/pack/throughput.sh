#!/bin/bash
# Packed-bed throughput, jkrdem vs LAMMPS, same scene (in.pack cloud, E/100, dt = 0.02 t_Hertz).
# usage: benches/pack/throughput.sh N LW WINDOW OUTDIR [MAPPING] [REPS]
#   (e.g. 2000 12 5000 /tmp/tp2000; 8000 24 5000 /tmp/tp8000)
# REPS (default 3): rounds of jkrdem then LAMMPS, one after the other; each round's
#   ratios come from runs minutes apart, and summary.txt gives every round and the
#   median ratio over the rounds (the VM's speed drifts by tens of percent).
# MAPPING: sds (default: LAMMPS's constant rolling spring, rolling friction and damping
#   and a wall without rolling/twisting, as in peer.sh, i.e. the same physics as in.pack)
#   or seed (jkrdem's own rolling law).
# jkrdem is timed on 1 and 2 rayon threads and on a spinning team of 1 and 2 threads
# (the path `jkrdem pack` uses); the team lines are the ones to compare.
# jkrdem: deposit to t = 2.5e-4 s (the LAMMPS settle time of N = 2000, Lw = 12), then time
# WINDOW steps of the bed on 1 and on 2 rayon threads (examples/pack_bench.rs).
# LAMMPS: settle, then npacked = WINDOW steps on 1 and on 2 MPI ranks (3rd "Loop time").
set -e
N=$1; LW=$2; W=$3; OUT=$4; MAPPING=${5:-sds}; REPS=${6:-3}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
mkdir -p "$OUT"; cd "$OUT"
$ROOT/target/release/examples/lammps_bridge cloud $N $LW 0.25 1 cloud_${N}.data
sed -e "s/^count = .*/count = $N/" -e "s/^box_width = .*/box_width = $LW/" -e "s/^max_time = .*/max_time = 2.5e-4/" \
    -e "s/^rest_energy = .*/rest_energy = 1e-12/" $ROOT/benches/pack/peer_template.toml > jk.toml
if [ "$MAPPING" = sds ]; then
  KROLL=$(python3 -c "
import math
E,nu,g,Rs=7e8,0.17,0.05,2.5e-6
Es=E/(2*(1-nu**2)); print(repr(2*Es*(9*math.pi*g*Rs**2/Es)**(1/3)))")
  sed -i -e "s/^rolling_damping = .*/rolling_damping = 0.7906\nrolling_stiffness = $KROLL\nrolling_friction = 0.1/" \
      -e "s/^surface_energy = 1e-9/surface_energy = 1e-9\nresistance = { mu = 0.5, damping = 0.0642, rolling = false, twisting = false }/" jk.toml
fi
rm -f jkrdem.txt lammps.txt
for REP in $(seq 1 $REPS); do
  # rayon lines in the first round only (for reference; the team lines are compared)
  RAYON=0; [ "$REP" = 1 ] && RAYON=1
  PACK_BENCH_RAYON=$RAYON $ROOT/target/release/examples/pack_bench jk.toml $W | sed "s/^/round $REP: /" | tee -a jkrdem.txt
  for NP in 1 2; do
    mpirun --allow-run-as-root --oversubscribe -np $NP lmp -in $ROOT/benches/pack/in.pack -var N $N -var Lw $LW -var Efac 0.01 \
        -var mode settle -var tag np$NP -var npacked $W -var dumpfinal 0 -log log.np$NP > /dev/null
    grep "^Loop time" log.np$NP | sed -n 3p | awk -v n=$N -v w=$W -v np=$NP -v rep=$REP '{printf "round %d: lammps packed window: N %d, ranks %d, %d steps, %.2f s, %.3e particle-steps/s, %.3e per rank\n", rep, n, np, w, $4, n*w/$4, n*w/$4/np}' | tee -a lammps.txt
  done
done
python3 - > summary.txt <<'PY'
import re, statistics as st
jk, lm = {}, {}
for line in open("jkrdem.txt"):
    m = re.match(r"round (\d+): packed window \(team\): N \d+, threads (\d), .*, ([0-9.e+]+) particle-steps/s", line)
    if m: jk[(int(m[1]), int(m[2]))] = float(m[3])
for line in open("lammps.txt"):
    m = re.match(r"round (\d+): lammps packed window: N \d+, ranks (\d), .*, ([0-9.e+]+) particle-steps/s", line)
    if m: lm[(int(m[1]), int(m[2]))] = float(m[3])
rounds = sorted({r for r, _ in jk})
print("round, jkrdem 1 thread, LAMMPS 1 rank, ratio 1, jkrdem 2 threads, LAMMPS 2 ranks, ratio per core 2")
r1, r2 = [], []
for r in rounds:
    a, b, c, d = jk[(r, 1)], lm[(r, 1)], jk[(r, 2)], lm[(r, 2)]
    r1.append(a / b); r2.append(c / d)
    print(f"{r}, {a:.3e}, {b:.3e}, {a/b:.2f}, {c:.3e}, {d:.3e}, {c/d:.2f}")
med = lambda k, src: st.median(src[(r, k)] for r in rounds)
print(f"median, {med(1, jk):.3e}, {med(1, lm):.3e}, {st.median(r1):.2f}, {med(2, jk):.3e}, {med(2, lm):.3e}, {st.median(r2):.2f}")
PY
cat summary.txt
