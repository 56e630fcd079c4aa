#!/bin/bash
# Packed-bed throughput, jkrdem vs LAMMPS, same scene (in.pack cloud, E/100, dt = 0.02 t_Hertz).
# usage: benches/pack/throughput.sh N LW WINDOW OUTDIR [MAPPING]
#   (e.g. 2000 12 5000 /tmp/tp2000; 8000 24 5000 /tmp/tp8000)
# MAPPING: sds (default: LAMMPS's constant rolling spring, rolling friction and damping
#   and a wall without rolling/twisting, as in peer.sh, i.e. the same physics as in.pack)
#   or seed (jkrdem's own rolling law).
# jkrdem is timed on 1 and 2 rayon threads and on a spinning team of 1 and 2 threads
# (the path `jkrdem pack` uses); the team lines are the ones to compare.
# jkrdem: deposit to t = 2.5e-4 s (the LAMMPS settle time of N = 2000, Lw = 12), then time
# WINDOW steps of the bed on 1 and on 2 rayon threads (examples/pack_bench.rs).
# LAMMPS: settle, then npacked = WINDOW steps on 1 and on 2 MPI ranks (3rd "Loop time").
set -e
N=$1; LW=$2; W=$3; OUT=$4; MAPPING=${5:-sds}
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
$ROOT/target/release/examples/pack_bench jk.toml $W | tee jkrdem.txt
for NP in 1 2; do
  mpirun --allow-run-as-root --oversubscribe -np $NP lmp -in $ROOT/benches/pack/in.pack -var N $N -var Lw $LW -var Efac 0.01 \
      -var mode settle -var tag np$NP -var npacked $W -var dumpfinal 0 -log log.np$NP > /dev/null
  grep "^Loop time" log.np$NP | sed -n 3p | awk -v n=$N -v w=$W -v np=$NP '{printf "lammps packed window: N %d, ranks %d, %d steps, %.2f s, %.3e particle-steps/s, %.3e per rank\n", n, np, w, $4, n*w/$4, n*w/$4/np}' | tee -a lammps.txt
  grep -A1 "^Loop time" log.np$NP | grep "CPU use" | sed -n 2p | tee -a lammps.txt
done
