#!/bin/bash
# Side-by-side deposition: LAMMPS (in.pack, pair granular jkr) and jkrdem on the same
# initial clouds (jkrdem's RSA, written as LAMMPS data), same dt, mapped settings.
# usage: benches/pack/peer.sh N LW SEEDS NPACKED THREADS OUTDIR [MAPPING]
#   e.g. benches/pack/peer.sh 2000 12 "1 2 3 4 5" 0 1 /tmp/peer2000 sds
# MAPPING: seed (default; jkrdem's own rolling law, Eq. 1d, and the full law at the
#   wall) or sds (the peer-mapping options: rolling_stiffness = LAMMPS k_roll,
#   rolling_friction = mu_r, rolling damping as g_roll; wall without rolling and
#   twisting resistance, as LAMMPS wall/gran). NO_LAMMPS=1 skips the LAMMPS runs.
# Writes OUTDIR/results.csv: code,seed,phi,phi_voro,Z,Z_no_rattlers,steps,cpu_s,wall_s,packed_pss
set -e
N=$1; LW=$2; SEEDS=$3; NPACKED=$4; THREADS=${5:-1}; OUT=$6; MAPPING=${7:-seed}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BR=$ROOT/target/release/examples/lammps_bridge
PK=$ROOT/target/release/examples/pack
mkdir -p "$OUT"; cd "$OUT"
EFAC=0.01
# dt: LAMMPS 0.02 t_Hertz(U0); jkrdem f_c = dt / t_c (python: same constants)
FC=$(python3 -c "
import math
r,rho,E,nu,U=5e-6,2500,7e10*$EFAC,0.17,0.5
m=rho*4/3*math.pi*r**3; Es=E/(2*(1-nu**2)); tH=2.868*((m/2)**2/((r/2)*Es**2*U))**0.2
print(0.02*tH/(r*(rho**2/(E**2*U))**0.2))")
# LAMMPS sds rolling (in.pack): k_roll = 2 E* a_eq [N/m]; g_roll = sqrt(m* k_roll)
# acts as a couple R* g_roll v_roll, i.e. jkrdem alpha_r = sqrt(R*^2 m* / I*) = sqrt(5/8).
KROLL=$(python3 -c "
import math
E,nu,g,Rs=7e10*$EFAC,0.17,0.05,2.5e-6
Es=E/(2*(1-nu**2)); print(repr(2*Es*(9*math.pi*g*Rs**2/Es)**(1/3)))")
if [ "$MAPPING" = sds ]; then
  ROLL="rolling_damping = 0.7906    # = LAMMPS g_roll (sqrt(5/8))
rolling_stiffness = $KROLL   # LAMMPS sds k_roll [N/m]
rolling_friction = 0.1       # LAMMPS sds mu_r"
  WALLRES="resistance = { mu = 0.5, damping = 0.0642, rolling = false, twisting = false }"
else
  ROLL="rolling_damping = 1.0     # ~ LAMMPS sds g_roll = 0.5 x critical"
  WALLRES=""
fi
echo "code,seed,phi,phi_voro,Z,Z_no_rattlers,steps,cpu_s,wall_s,packed_pss" > results.csv
for S in $SEEDS; do
  $BR cloud $N $LW 0.25 $S cloud_${N}.data
  if [ -z "$NO_LAMMPS" ]; then
  /usr/bin/time -f "%U %e" -o time_lmp_$S mpirun --allow-run-as-root --oversubscribe -np $THREADS lmp -in $ROOT/benches/pack/in.pack -var N $N -var Lw $LW -var Efac $EFAC \
      -var mode settle -var tag s$S -var npacked $NPACKED -log log.s$S > /dev/null
  A=$($BR analyze final_s$S.dump pairs_s$S.dump 3 3)
  STEPS=$(grep -m1 "^Loop time" log.s$S | awk '{print $9}')
  PK_LMP=$(grep "^Loop time" log.s$S | sed -n 3p | awk -v n=$N -v s=$NPACKED '{ if (s>0) printf "%g", n*s/$4; else print 0 }')
  python3 -c "import json;a=json.loads('$A');a=a.get('structure',a);t=open('time_lmp_$S').read().split();print(','.join(map(str,['lammps',$S,a['packing_fraction'],a['packing_fraction_voronoi'],a['coordination_number'],a['coordination_number_no_rattlers'],$STEPS,t[0],t[1],'$PK_LMP'])))" >> results.csv
  fi
  cat > jk_$S.toml <<EOT
kind = "packing"
name = "peer_$S"
[particle]
radius = 5e-6
density = 2500.0
youngs = $(python3 -c "print(7e10*$EFAC)")
poisson = 0.17
[contact]
surface_energy = 0.05
damping = { restitution = 0.9 }
break_rule = "lammps"
[contact.resistance]
mu = 0.5
theta_crit = 0.05
damping = 0.0642          # eta_T = eta_N at ah = 1 (LAMMPS mindlin damping 1.0)
$ROLL
[partner]
kind = "wall"
youngs = $(python3 -c "print(7e10*$EFAC)")
poisson = 0.17
surface_energy = 1e-9
$WALLRES
[deposition]
count = $N
box_width = $LW
velocity = 0.5
gravity = 9.81
cloud_fraction = 0.25
seed = $S
[run]
time_step_factor = $FC
rest_energy = 3e-4
rest_time = 0
rest_includes_rotation = false
max_time = 2e-2
extra_steps = $NPACKED
EOT
  RAYON_NUM_THREADS=$THREADS /usr/bin/time -f "%U %e" -o time_jk_$S $PK jk_$S.toml jk_$S > /dev/null 2>&1
  python3 -c "import json;a=json.load(open('jk_$S/summary.json'));t=open('time_jk_$S').read().split();print(','.join(map(str,['jkrdem',$S,a['structure']['packing_fraction'],a['structure']['packing_fraction_voronoi'],a['structure']['coordination_number'],a['structure']['coordination_number_no_rattlers'],a['steps'],t[0],t[1],a['packed_particle_steps_per_s']])))" >> results.csv
  tail -2 results.csv
done
