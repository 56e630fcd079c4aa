#!/usr/bin/env python3
"""Compare LAMMPS pair impacts with our engine (benches/impact_vs_lammps.sh).

usage: compare.py SPEEDS FINAL_DUMP OURS_CSV VC0 [FINAL_DUMP_2 LABEL_2 ...]

Prints a markdown table of e(v) for a subset of cases and the maximum
differences.  The extra dumps (e.g. the dt/2 run) are compared with the first.
stdlib only.
"""
import math
import sys


def read_dump(path):
    vx = {}
    with open(path) as f:
        lines = f.read().splitlines()
    i = lines.index(next(l for l in lines if l.startswith("ITEM: ATOMS")))
    for l in lines[i + 1:]:
        p = l.split()
        vx[int(p[0])] = float(p[2])
    return vx


def lammps_e(speeds, dump):
    vx = read_dump(dump)
    return [(vx[2 * k + 2] - vx[2 * k + 1]) / v for k, v in enumerate(speeds)]


def main():
    speeds = [float(l) for l in open(sys.argv[1]) if l.strip()]
    e_l = lammps_e(speeds, sys.argv[2])
    rows = list(open(sys.argv[3]))[1:]
    ours = [float(r.split(",")[1]) for r in rows]
    vc0 = float(sys.argv[4])
    ex = [math.sqrt(1 - (vc0 / v) ** 2) if v > vc0 else 0.0 for v in speeds]
    n = len(speeds)
    print(f"pairs: {n}, v/v_c0 from {speeds[0] / vc0:.3f} to {speeds[-1] / vc0:.3f}\n")
    print("| v/v_c0 | e_exact | e_ours | e_lammps | e_lammps - e_ours | e_lammps - e_exact |")
    print("|---|---|---|---|---|---|")
    for k in sorted(set([0, 1, 2, 5, n // 10, n // 4, n // 2, 3 * n // 4, n - 1])):
        print(f"| {speeds[k] / vc0:.4f} | {ex[k]:.6f} | {ours[k]:.6f} | {e_l[k]:.6f} "
              f"| {e_l[k] - ours[k]:+.2e} | {e_l[k] - ex[k]:+.2e} |")
    d = lambda a, b: max(abs(x - y) for x, y in zip(a, b))
    print()
    print(f"max |e_lammps - e_ours|  = {d(e_l, ours):.3e}")
    print(f"max |e_lammps - e_exact| = {d(e_l, ex):.3e}")
    print(f"max |e_ours - e_exact|   = {d(ours, ex):.3e}")
    far = [k for k in range(n) if speeds[k] >= 1.5 * vc0]
    print(f"same, v >= 1.5 v_c0: lammps-ours {max(abs(e_l[k] - ours[k]) for k in far):.3e}, "
          f"lammps-exact {max(abs(e_l[k] - ex[k]) for k in far):.3e}")
    # mean signed difference: a systematic offset points at a parameter mapping error
    print(f"mean (e_lammps - e_exact) = {sum(a - b for a, b in zip(e_l, ex)) / n:+.3e}")
    # sticking velocity implied by LAMMPS, v_c0' = v sqrt(1 - e^2) (median over
    # v < 3 v_c0, where e is most sensitive to it): tests the E*, gamma, R*, m* mapping
    implied = lambda e: sorted(v * math.sqrt(1 - x * x) / vc0
                               for v, x in zip(speeds, e) if v < 3 * vc0)
    med = lambda a: a[len(a) // 2]
    print(f"implied v_c0(lammps) / v_c0(ours), median over v < 3 v_c0: {med(implied(e_l)):.6f}")
    print()
    print("| LAMMPS run | max abs(e - e_exact) | same, v >= 1.5 v_c0 | max abs(e - e(dt)) | implied v_c0 ratio |")
    print("|---|---|---|---|---|")
    extra = [sys.argv[2], "dt"] + sys.argv[5:]
    for j in range(0, len(extra), 2):
        e2 = lammps_e(speeds, extra[j])
        print(f"| {extra[j + 1]} | {d(e2, ex):.3e} "
              f"| {max(abs(e2[k] - ex[k]) for k in far):.3e} | {d(e2, e_l):.3e} "
              f"| {med(implied(e2)):.6f} |")


if __name__ == "__main__":
    main()
