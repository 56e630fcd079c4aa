#!/bin/bash
# Oblique impacts per second, whole process, one thread (issue 27 item 4): `BIN oblique`
# on N (default 5000) alumina-on-glass impacts (the case of examples/oblique_bench.rs:
# d = 5 mm, 3.9 m/s, mu = 0.092, e_n = 0.98, angles 0-80 degrees) at the default step,
# `--threads 1`, the CSV to /dev/null, timed around the process (start, parsing, model,
# impacts, CSV writing): impacts / wall time, REPS (default 20) runs, each printed with
# the median and the best.
# usage: benches/oblique/rate.sh BIN [N] [REPS]   (BIN: a jkrdem binary)
# Compare two binaries alternately: for r in 1 2 3; do rate.sh OLD; rate.sh NEW; done.
set -e
BIN=$1; N=${2:-5000}; REPS=${3:-20}
[ -x "$BIN" ] || { echo "usage: $0 BIN [N] [REPS]" >&2; exit 2; }
python3 - "$BIN" "$N" "$REPS" <<'EOF'
import statistics, subprocess, sys, time
bin, n, reps = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
angles = ",".join(repr(80.0 * k / max(n - 1, 1)) for k in range(n))
cmd = [bin, "oblique", "--threads", "1", "--radius", "2.5e-3", "--density", "4000", "--youngs", "3.8e11",
       "--poisson", "0.23", "--wall-youngs", "7e10", "--wall-poisson", "0.25", "--surface-energy", "1e-9",
       "--restitution", "0.98", "--friction", "0.092", "--speed", "3.9", "--angle", angles]
rates = []
for _ in range(reps):
    t = time.perf_counter()
    p = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    s = time.perf_counter() - t
    if p.returncode != 0:
        sys.exit(f"{bin} failed: {p.stderr.decode()}")
    rates.append(n / s)
print(f"{bin}: {n} impacts, {reps} runs, whole process, 1 thread: median {statistics.median(rates):.4e} /s, "
      f"best {max(rates):.4e} /s; runs: " + " ".join(f"{r:.3e}" for r in rates))
EOF
