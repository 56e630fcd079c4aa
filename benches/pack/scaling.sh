#!/bin/bash
# Packed-bed cost in N: one-thread particle-steps/s of the throughput.sh scene (in.pack
# cloud, E/100, sds mapping) at several N, the box width growing with sqrt(N) so the bed
# is as tall at every N (N = 2000 at LW = 12), and the peak memory per particle.
# usage: benches/pack/scaling.sh OUTDIR BIN_DIR [NS] [WINDOW] [MAX_TIME]
#   BIN_DIR: a folder holding pack_bench (e.g. target/release/examples, or a copy of it)
#   NS (default "2000 8000 32000"), WINDOW: timed bed steps (default 5000),
#   MAX_TIME: the deposition time before the window (default 2.5e-4 s, as throughput.sh;
#   the same at every N).
# Prints per N: the window's particle-steps/s (spinning team of 1 thread), its ratio to
# the first N, the same from the leader thread's CPU time where pack_bench reports it (a
# rate that other processes on a loaded machine lower far less), the contacts and
# pair-list entries per particle, and the peak RSS per particle (/usr/bin/time -v of the
# whole process, deposition included).
set -e
OUT=$1; BIN=$(cd "$2" && pwd); NS=${3:-"2000 8000 32000"}; W=${4:-5000}; MAXT=${5:-2.5e-4}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
mkdir -p "$OUT"; cd "$OUT"
KROLL=$(python3 -c "
import math
E,nu,g,Rs=7e8,0.17,0.05,2.5e-6
Es=E/(2*(1-nu**2)); print(repr(2*Es*(9*math.pi*g*Rs**2/Es)**(1/3)))")
rm -f scaling.txt
for N in $NS; do
  LW=$(python3 -c "import math; print(repr(12.0 * math.sqrt($N / 2000)))")
  sed -e "s/^count = .*/count = $N/" -e "s/^box_width = .*/box_width = $LW/" -e "s/^max_time = .*/max_time = $MAXT/" \
      -e "s/^rest_energy = .*/rest_energy = 1e-12/" \
      -e "s/^rolling_damping = .*/rolling_damping = 0.7906\nrolling_stiffness = $KROLL\nrolling_friction = 0.1/" \
      -e "s/^surface_energy = 1e-9/surface_energy = 1e-9\nresistance = { mu = 0.5, damping = 0.0642, rolling = false, twisting = false }/" \
      "$ROOT/benches/pack/peer_template.toml" > jk_$N.toml
  PACK_BENCH_THREADS=1 PACK_BENCH_RAYON=0 /usr/bin/time -v "$BIN/pack_bench" jk_$N.toml $W > run_$N.txt 2> time_$N.txt
  RSS=$(sed -n 's/.*Maximum resident set size (kbytes): //p' time_$N.txt)
  echo "N $N LW $LW rss_kb $RSS $(grep -E '^(deposition|contacts|packed window \(team\))' run_$N.txt | tr '\n' ' ')" | tee -a scaling.txt
done
python3 - <<'PY'
import re
rows = []
for line in open("scaling.txt"):
    n = int(re.search(r"^N (\d+)", line)[1])
    rss = int(re.search(r"rss_kb (\d+)", line)[1])
    rate = float(re.search(r"packed window \(team\):.*?([0-9.e+]+) particle-steps/s", line)[1])
    dep = float(re.search(r"deposition:.*?([0-9.e+]+) particle-steps/s", line)[1])
    pp = int(re.search(r"contacts: (\d+) particle-particle", line)[1])
    ent = int(re.search(r"(\d+) pair-list entries", line)[1])
    c = re.search(r"([0-9.e+]+) particle-steps per cpu-s", line)
    rows.append((n, rate, dep, pp, ent, rss, float(c[1]) if c else float("nan")))
r0, c0 = rows[0][1], rows[0][6]
print(f"{'N':>6} {'window /s':>10} {'ratio':>6} {'per cpu-s':>10} {'ratio':>6} {'deposition /s':>13} {'contacts/N':>10} {'entries/N':>9} {'RSS MB':>7} {'RSS B/particle':>14}")
for n, rate, dep, pp, ent, rss, cpu in rows:
    print(f"{n:>6} {rate:>10.3e} {rate / r0:>6.3f} {cpu:>10.3e} {cpu / c0:>6.3f} {dep:>13.3e} {pp / n:>10.2f} {ent / n:>9.2f} {rss / 1024:>7.1f} {rss * 1024 / n:>14.0f}")
if len(rows) > 1:
    (n0, m0), (n1, m1) = (rows[0][0], rows[0][5]), (rows[-1][0], rows[-1][5])
    print(f"marginal memory: {(m1 - m0) * 1024 / (n1 - n0):.0f} B per particle (peak RSS, N = {n0} to {n1})")
PY
