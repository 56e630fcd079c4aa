#!/usr/bin/env python3
"""Write a LAMMPS data file of NPAIRS head-on equal-sphere pairs (in.impact_pairs).

usage: gen_pairs.py NPAIRS VC0 VMIN_FAC VMAX_FAC R RHO DT NTOUCH DATA SPEEDS

Pair k (k = 0..NPAIRS-1) has relative speed v_k = VC0 * VMIN_FAC *
(VMAX_FAC / VMIN_FAC)^(k / (NPAIRS-1)) (log spaced), sits at lattice site
(y, z) = (6 r i, 6 r j), spheres at x = -/+(r + g_k/2) moving at +-v_k/2 with
g_k = v_k * NTOUCH * DT (all pairs touch after NTOUCH steps).  The speeds are
also written, one per line, to SPEEDS.  stdlib only.
"""
import math
import sys


def main():
    n = int(sys.argv[1])
    vc0, fmin, fmax, r, rho, dt = (float(a) for a in sys.argv[2:8])
    ntouch = int(sys.argv[8])
    data, speeds = sys.argv[9], sys.argv[10]
    side = math.ceil(math.sqrt(n))
    s = 6.0 * r
    v = [vc0 * fmin * (fmax / fmin) ** (k / (n - 1)) for k in range(n)]
    xmax = 40.0 * r
    with open(data, "w") as f:
        f.write("head-on JKR pairs (gen_pairs.py)\n\n")
        f.write(f"{2 * n} atoms\n1 atom types\n\n")
        f.write(f"{-xmax:.10e} {xmax:.10e} xlo xhi\n")
        f.write(f"{-s:.10e} {s * side:.10e} ylo yhi\n")
        f.write(f"{-s:.10e} {s * side:.10e} zlo zhi\n\nAtoms # sphere\n\n")
        for k in range(n):
            y, z = s * (k % side), s * (k // side)
            x = r + 0.5 * v[k] * ntouch * dt
            f.write(f"{2 * k + 1} 1 {2 * r:.17e} {rho:.17e} {-x:.17e} {y:.17e} {z:.17e}\n")
            f.write(f"{2 * k + 2} 1 {2 * r:.17e} {rho:.17e} {x:.17e} {y:.17e} {z:.17e}\n")
        f.write("\nVelocities\n\n")
        for k in range(n):
            f.write(f"{2 * k + 1} {0.5 * v[k]:.17e} 0 0 0 0 0\n")
            f.write(f"{2 * k + 2} {-0.5 * v[k]:.17e} 0 0 0 0 0\n")
    with open(speeds, "w") as f:
        for x in v:
            f.write(f"{x:.17e}\n")


if __name__ == "__main__":
    main()
