#!/bin/bash
# Oblique impacts side by side: jkrdem oblique and LAMMPS (the exported set's flat floor,
# fix wall/gran granular hertz/material with tangential mindlin), alumina on glass
# (d = 5 mm, 3.9 m/s, mu = 0.092, e_n = 0.98, no adhesion in effect, no rolling
# resistance), angles 0-80 degrees, all impacts in one LAMMPS run.
# usage: benches/oblique/lammps_oblique.sh OUTDIR [SLIP_RULE] [NANGLES] [STEP] [DIV]
#   SLIP_RULE: total (LAMMPS's rule, default) or spring; STEP: jkrdem's step (default
#   0.2); DIV: LAMMPS's dt = t_H / DIV (default 200), run for 3 t_H. Needs: cargo build
#   --release; lmp.
# Writes OUTDIR/compare.csv: angle,e_t_jkrdem,e_t_lammps,spin_jkrdem,spin_lammps,e_n_jkrdem,e_n_lammps
# and prints both codes' wall times and impact rates on one core each (jkrdem with
# RAYON_NUM_THREADS=1, LAMMPS on one MPI rank, one after the other), and their ratio.
# The speed benchmark of docs/performance.md: NANGLES = 20000.
set -e
OUT=$1; SLIP=${2:-total}; NA=${3:-41}; STEP=${4:-0.2}; DIV=${5:-200}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
JK=$ROOT/target/release/jkrdem
mkdir -p "$OUT"; cd "$OUT"
cat > alumina.toml <<EOT
kind = "packing"
name = "alumina_on_glass"
[particle]
radius = 2.5e-3
density = 4000.0
youngs = 3.8e11
poisson = 0.23
[contact]
surface_energy = 1e-9
damping = { restitution = 0.98 }
break_rule = "lammps"
[contact.resistance]
mu = 0.092
rolling = false
twisting = false
slip_rule = "$SLIP"
[partner]
kind = "wall"
youngs = 7e10
poisson = 0.25
[deposition]
count = 1
box_width = 4.0
velocity = 3.9
EOT
$JK export lammps alumina.toml --output export --overwrite > export.log
# The angles in chunks of 2000 (one command line each; the whole list is too long for
# one argument); the chunks' process starts are counted in jkrdem's time.
python3 -c "
na=$NA; a=[str(80.0*k/(na-1)) for k in range(na)]
for i in range(0, na, 2000): open(f'angles_{i//2000:04d}', 'w').write(','.join(a[i:i+2000]))"
cat > run_jk.sh <<EOT
set -e
: > jkrdem.csv
for f in angles_*; do
  $JK oblique --radius 2.5e-3 --density 4000 --youngs 3.8e11 --poisson 0.23 \\
    --surface-energy 1e-9 --restitution 0.98 --wall-youngs 7e10 --wall-poisson 0.25 --break lammps \\
    --friction 0.092 --no-rolling --slip-rule $SLIP --step $STEP --speed 3.9 --angle \$(cat \$f) > part.csv
  if [ -s jkrdem.csv ]; then tail -n +2 part.csv >> jkrdem.csv; else cat part.csv > jkrdem.csv; fi
done
EOT
RAYON_NUM_THREADS=1 /usr/bin/time -f "%e" -o time_jk bash run_jk.sh
python3 - "$NA" <<'PY'
import math, sys, json
na = int(sys.argv[1]); r = 2.5e-3; rho = 4000.0; v = 3.9
ang = [80.0 * k / (na - 1) for k in range(na)]
side = math.ceil(math.sqrt(na)); s = 4 * r
with open("oblique.data", "w") as f:
    f.write(f"oblique impacts\n\n{na} atoms\n1 atom types\n\n")
    f.write(f"{-s} {s*side} xlo xhi\n{-s} {s*side} ylo yhi\n{-r} {40*r} zlo zhi\n\nAtoms # sphere\n\n")
    for k, a in enumerate(ang):
        f.write(f"{k+1} 1 {2*r} {rho} {s*(k%side)} {s*(k//side)} {r*1.0001}\n")
    f.write("\nVelocities\n\n")
    for k, a in enumerate(ang):
        t = math.radians(a)
        f.write(f"{k+1} {v*math.sin(t):.17e} 0 {-v*math.cos(t):.17e} 0 0 0\n")
PY
DT=$(python3 -c "import json;print(json.load(open('export/export.json'))['export']['laws'][1]['hertz_time']/$DIV)")
cat > in.oblique <<EOT
units si
atom_style sphere
atom_modify map array
boundary f f f
read_data oblique.data
include export/jkrdem.lammps
include export/floor.lammps
timestep $DT
fix nve all nve/sphere
neighbor 1e-4 bin
thermo 0
run $((3 * DIV))
write_dump all custom final.dump id vx vz omegay modify sort id format float %.17g
EOT
/usr/bin/time -f "%e" -o time_lmp lmp -in in.oblique -log log.oblique -screen none
python3 - <<'PY'
import csv, math
jk = list(csv.DictReader(open("jkrdem.csv")))
lines = open("final.dump").read().split("ITEM: ATOMS")[-1].strip().splitlines()[1:]
lm = [list(map(float, l.split())) for l in lines]
v = 3.9
with open("compare.csv", "w") as f:
    f.write("angle,e_t_jkrdem,e_t_lammps,spin_jkrdem,spin_lammps,e_n_jkrdem,e_n_lammps\n")
    for row, (i, vx, vz, wy) in zip(jk, lm):
        a = float(row["angle"]); t = math.radians(a)
        vt, vn = v * math.sin(t), v * math.cos(t)
        et_l = vx / vt if vt > 0 else float("nan")
        f.write(f"{a},{row['e_t']},{et_l},{row['spin_out']},{wy},{row['e_n']},{vz/vn}\n")
PY
# Engine rates, loops only: LAMMPS's "Loop time" (no start-up, no setup) and jkrdem's
# library loop on one thread (examples/oblique_bench.rs: the same N impacts, 0-80 degrees,
# same step; e_n = 0.98, rolling resistance on, Marshall break: a little more work than
# the exported set).
RAYON_NUM_THREADS=1 $ROOT/target/release/examples/oblique_bench $STEP $NA > bench_jk.txt
python3 - "$NA" <<'PY'
import sys, re
n = int(sys.argv[1]); jk = float(open("time_jk").read()); lm = float(open("time_lmp").read())
loop = float(re.search(r"Loop time of ([0-9.eE+-]+)", open("log.oblique").read()).group(1))
b = open("bench_jk.txt").read()
rate = float(re.search(r"([0-9.eE+-]+) impacts/s", b).group(1))
print(f"{n} impacts, wall with start-up: jkrdem CLI {jk:.2f} s, LAMMPS {lm:.2f} s; "
      f"loops: jkrdem {rate:.3e} impacts/s, LAMMPS {n/loop:.3e} impacts/s ({loop:.2f} s), ratio {rate*loop/n:.1f}")
print(b.strip())
PY
