#!/usr/bin/env bash
# LAMMPS vs our impact engine: undamped head-on impacts of equal JKR spheres.
#
#   benches/impact_vs_lammps.sh [NPAIRS] [DT]      (defaults 500, 2e-11)
#
# One LAMMPS run (1 MPI rank) holds all NPAIRS pairs (benches/lammps/in.impact_pairs);
# runs at DT/2, DT/4, DT/8 check the time-step convergence, and one runs on 2 MPI
# ranks if mpirun is there.  Our engine (examples/impact_cases.rs, `lammps` break
# rule, particle partner, same r, rho, E, nu, gamma) runs the same speeds.
# Output: benches/lammps/out/ (data, dumps, logs) and a report on stdout.
set -euo pipefail
cd "$(dirname "$0")/.."
NPAIRS=${1:-500}
DT=${2:-2e-11}
R=5e-6 RHO=2500 E=7e10 NU=0.17 GAM=0.05 NTOUCH=20
LO=1.05 HI=50
OUT=benches/lammps/out
mkdir -p "$OUT"

cargo build --release --example impact_cases >/dev/null 2>&1
BIN=target/release/examples/impact_cases
VC0=$($BIN $R $RHO $E $NU $GAM --vc0)

echo "# LAMMPS vs jkrdem: $NPAIRS head-on pairs, r=$R rho=$RHO E=$E nu=$NU gamma=$GAM, undamped"
echo "# v_c0 (lammps rule, particle pair) = $VC0 m/s; dt = $DT s (checks: DT/2, DT/4, DT/8)"
echo "# machine: $(nproc) cores, $(lscpu | grep 'Model name' | sed 's/ \+/ /g')"
echo "# $(lmp -h | grep -m1 'Large-scale')"

runl() { # dt tag [mpi prefix...]
    local dt=$1 tag=$2; shift 2
    python3 benches/lammps/gen_pairs.py "$NPAIRS" "$VC0" $LO $HI $R $RHO "$dt" $NTOUCH \
        "$OUT/pairs_$tag.data" "$OUT/speeds_$tag.txt"
    local t0 t1
    t0=$(date +%s.%N)
    "$@" lmp -in benches/lammps/in.impact_pairs -log "$OUT/log_$tag.lammps" -screen none \
        -var data "$OUT/pairs_$tag.data" -var dump "$OUT/final_$tag.dump" \
        -var E $E -var nu $NU -var gam $GAM -var r $R -var dt "$dt" -var ntouch $NTOUCH
    t1=$(date +%s.%N)
    local loop steps
    loop=$(grep -m1 '^Loop time' "$OUT/log_$tag.lammps" | awk '{print $4}')
    steps=$(grep -m1 '^Loop time' "$OUT/log_$tag.lammps" | awk '{print $9}')
    python3 -c "
w=$t1-$t0; l=$loop; n=$NPAIRS
print(f'| $tag | {$dt:g} | $steps | {w:.3f} | {l:.3f} | {l/n:.3e} | {w/n:.3e} |')"
    grep -m1 '^Loop time' "$OUT/log_$tag.lammps" >"$OUT/loop_$tag.txt"
}

echo
echo "| LAMMPS run | dt [s] | steps | wall [s] | Loop time [s] | loop time / pair [s] | wall / pair [s] |"
echo "|---|---|---|---|---|---|---|"
runl "$DT" np1
for f in 2 4 8; do
    runl "$(python3 -c "print($DT/$f)")" "np1_dt_$f"
done
if command -v mpirun >/dev/null; then
    runl "$DT" np2 mpirun --allow-run-as-root -np 2
fi

# our engine on the same speeds (1 thread; timing inside, median of 5)
$BIN $R $RHO $E $NU $GAM <"$OUT/speeds_np1.txt" >"$OUT/ours.csv" 2>"$OUT/ours.err"
OURS_T=$(grep time_per_impact_s "$OUT/ours.err" | cut -d= -f2)
LOOP=$(awk '{print $4}' "$OUT/loop_np1.txt")
echo
python3 -c "
o=$OURS_T; l=$LOOP/$NPAIRS
print(f'time per impact: LAMMPS (1 rank, loop time / pairs) {l:.3e} s, ours (1 thread) {o:.3e} s, ratio LAMMPS/ours = {l/o:.0f}')"
echo
python3 benches/lammps/compare.py "$OUT/speeds_np1.txt" "$OUT/final_np1.dump" "$OUT/ours.csv" "$VC0" \
    "$OUT/final_np1_dt_2.dump" "dt/2" "$OUT/final_np1_dt_4.dump" "dt/4" \
    "$OUT/final_np1_dt_8.dump" "dt/8" \
    $( [ -f "$OUT/final_np2.dump" ] && echo "$OUT/final_np2.dump np2" )
