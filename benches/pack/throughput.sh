#!/bin/bash
# Packed-bed throughput, jkrdem vs LAMMPS, same scene (in.pack cloud, E/100, dt = 0.02 t_Hertz).
# usage: benches/pack/throughput.sh N LW WINDOW OUTDIR   (e.g. 2000 12 5000 /tmp/tp2000; 8000 24 5000 /tmp/tp8000)
# jkrdem: deposit to t = 2.5e-4 s (the LAMMPS settle time of N = 2000, Lw = 12), then time
# WINDOW steps of the bed on 1 and on 2 rayon threads (examples/pack_bench.rs).
# LAMMPS: settle, then npacked = WINDOW steps on 1 and on 2 MPI ranks (3rd "Loop time").
set -e
N=$1; LW=$2; W=$3; OUT=$4
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
mkdir -p "$OUT"; cd "$OUT"
$ROOT/target/release/examples/lammps_bridge cloud $N $LW 0.25 1 cloud_${N}.data
sed -e "s/^count = .*/count = $N/" -e "s/^box_width = .*/box_width = $LW/" -e "s/^max_time = .*/max_time = 2.5e-4/" \
    -e "s/^rest_energy = .*/rest_energy = 1e-12/" $ROOT/benches/pack/peer_template.toml > jk.toml
$ROOT/target/release/examples/pack_bench jk.toml $W | tee jkrdem.txt
for NP in 1 2; do
  mpirun --allow-run-as-root --oversubscribe -np $NP lmp -in $ROOT/benches/pack/in.pack -var N $N -var Lw $LW -var Efac 0.01 \
      -var mode settle -var tag np$NP -var npacked $W -var dumpfinal 0 -log log.np$NP > /dev/null
  grep "^Loop time" log.np$NP | sed -n 3p | awk -v n=$N -v w=$W -v np=$NP '{printf "lammps packed window: N %d, ranks %d, %d steps, %.2f s, %.3e particle-steps/s, %.3e per rank\n", n, np, w, $4, n*w/$4, n*w/$4/np}' | tee -a lammps.txt
  grep -A1 "^Loop time" log.np$NP | grep "CPU use" | sed -n 2p | tee -a lammps.txt
done
