#!/bin/bash
# The exported set of studies/pack_peer.toml in LAMMPS and the study in jkrdem, on the
# same initial clouds (jkrdem's RSA, written as LAMMPS data by lammps_bridge), the same
# dt and stop criterion; both beds analysed by jkrdem's structure analysis.
# usage: benches/pack/export_peer.sh "SEEDS" OUTDIR      e.g. benches/pack/export_peer.sh "1 2 3" /tmp/xpeer
# Needs: cargo build --release --examples; lmp (Debian's lammps). NO_LAMMPS=1: jkrdem only.
# Writes OUTDIR/results.csv: code,seed,phi,phi_voro,Z,Z_no_rattlers,steps,cpu_s,wall_s
set -e
SEEDS=$1; OUT=$2
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
JK=$ROOT/target/release/jkrdem
BR=$ROOT/target/release/examples/lammps_bridge
STUDY=$ROOT/studies/pack_peer.toml
mkdir -p "$OUT"; cd "$OUT"
N=$(grep -m1 '^count' $STUDY | awk '{print $3}'); LW=$(grep -m1 '^box_width' $STUDY | awk '{print $3}')
$JK export lammps $STUDY --output export --overwrite > export.log
[ -f results.csv ] || echo "code,seed,phi,phi_voro,Z,Z_no_rattlers,steps,cpu_s,wall_s" > results.csv
for S in $SEEDS; do
  sed "s/^seed = .*/seed = $S/; s/^name = .*/name = \"pack_peer_$S\"/" $STUDY > jk_$S.toml
  RAYON_NUM_THREADS=1 /usr/bin/time -f "%U %e" -o time_jk_$S $JK run jk_$S.toml --output jk_$S --quiet > /dev/null
  python3 -c "import json;a=json.load(open('jk_$S/summary.json'));t=open('time_jk_$S').read().split();print(','.join(map(str,['jkrdem',$S,a['structure']['packing_fraction'],a['structure']['packing_fraction_voronoi'],a['structure']['coordination_number'],a['structure']['coordination_number_no_rattlers'],a['steps'],t[0],t[1]])))" >> results.csv
  if [ -z "$NO_LAMMPS" ]; then
    $BR cloud $N $LW 0.25 $S cloud_${N}.data
    /usr/bin/time -f "%U %e" -o time_lmp_$S lmp -in $ROOT/benches/pack/in.pack_export -var N $N -var Lw $LW -var Efac 0.01 \
      -var inc export/jkrdem.lammps -var floor export/floor.lammps -var mode settle -var tag s$S -log log.s$S > /dev/null
    A=$($BR analyze final_s$S.dump pairs_s$S.dump 3 3)
    STEPS=$(grep -m1 "^Loop time" log.s$S | awk '{print $9}')
    python3 -c "import json;a=json.loads('$A');a=a.get('structure',a);t=open('time_lmp_$S').read().split();print(','.join(map(str,['lammps',$S,a['packing_fraction'],a['packing_fraction_voronoi'],a['coordination_number'],a['coordination_number_no_rattlers'],$STEPS,t[0],t[1]])))" >> results.csv
  fi
  tail -2 results.csv
done
