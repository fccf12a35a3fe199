#!/usr/bin/env python3
"""Independent fixed-step Numba reference of the helical gear pair (MODEL.md).

What it is
----------
A self-contained (numpy + numba only) re-implementation of the 10-state
dimensionless bending-torsion-axial helical gear model of MODEL.md section 3,
written from the contract and checked line by line against
``src/model/helical.rs`` (mesh damping ``"always"``, the default).  It serves
two purposes: a cross-check of gearchaos' largest Lyapunov exponents and
chaotic/not-chaotic verdicts, and a speed baseline (a plain fixed-step
integrator with no shooting, no adaptive transient and no event location).

States ``[X, Y1, Z1, Y2, Z2, X', Y1', Z1', Y2', Z2']`` (lengths / b,
``' = d/dtau``, ``tau = w_n t``)::

    Delta  = cc (X + Y1 - Y2) + cs (Z1 - Z2) - E(tau)
    Delta' = cc (X' + Y1' - Y2') + cs (Z1' - Z2') - E'(tau)
    P      = kappa(tau) g(Delta) + 2 zeta_m Delta'        (damping in the gap too)
    g(D)   = D - 1 (D > 1),  0 (|D| <= 1),  D + 1 (D < -1)
    kappa  = 1 + sum_n (kappa_cos[n] cos(n Omega tau) + kappa_sin[n] sin(n Omega tau))
    E      = e_0 + e_a sin(Omega tau + phase)             (as helical.rs and MODEL.md)

    X''  = F_m - cc P
    Y1'' = -2 z1y r1y Y1' - r1y^2 Y1 - mu_1 cc P
    Z1'' = -2 z1z r1z Z1' - r1z^2 Z1 - mu_1 cs P
    Y2'' = -2 z2y r2y Y2' - r2y^2 Y2 + mu_2 cc P
    Z2'' = -2 z2z r2z Z2' - r2z^2 Z2 + mu_2 cs P

The tangent (variational) equations use the Jacobian of this field with the
piecewise slope of g (1 for Delta > 1 or Delta <= -1, 0 otherwise; the
convention of ``gap_slope`` in helical.rs), evaluated at each RK4 stage.

What it computes
----------------
For each of N speeds Omega (default 100, linearly spaced over 0.0273 .. 1.637,
the seed speed sweep's range): a fresh start from the static equilibrium at
mean stiffness and mean transmission error (the same formula as
``GearSystem::static_equilibrium``), classical RK4 with a fixed number of steps
per mesh period (default 256; no event location at the backlash switches),
a transient of 300 mesh periods, then 100 recorded mesh periods with a tangent
vector integrated alongside, renormalised every mesh period; the largest
Lyapunov exponent (Benettin) is ``sum(log growth) / (100 * 2 pi / Omega)`` per
unit tau.  A point is called chaotic when LLE > lle_tolerance (1e-3, the
default of ``classify.rs``; read from the summary's "classify" block when it
has one).  All points run one after another on ONE thread (no prange).

The dimensionless groups are read from a gearchaos ``summary.json``
("parameters" -> "dimensionless"), e.g. from
``gearchaos simulate studies/seed.toml --out /tmp/ref-x``.

Output: the total wall time (and process CPU time) of the N points,
excluding the JIT compile (a short point is run first to compile), and a CSV
``omega,lle,chaotic``.

How to run
----------
    python3 -m venv /tmp/numba-venv
    /tmp/numba-venv/bin/pip install numba numpy
    gearchaos simulate studies/seed.toml --out /tmp/ref-x      # any summary.json
    /tmp/numba-venv/bin/python benches/numba_reference.py /tmp/ref-x/summary.json \\
        --out /tmp/numba_reference.csv
    # a few speeds only (validation against `gearchaos simulate --omega W`):
    /tmp/numba-venv/bin/python benches/numba_reference.py /tmp/ref-x/summary.json \\
        --omega 0.5 1.0 1.5 --out /tmp/numba_check.csv

Options: --points N, --from A, --to B, --steps S (per mesh period),
--transient T, --record R (mesh periods), --omega W [W ...], --out CSV.
"""

import argparse
import json
import math
import os
import sys
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from numba import njit  # noqa: E402

# Layout of the flat parameter vector passed to the kernels.
#  0 cc, 1 cs, 2 mu1, 3 mu2, 4..7 2 zeta_b r (1y,1z,2y,2z), 8..11 r^2,
# 12 2 zeta_m, 13 F_m, 14 e_0, 15 e_a, 16 phase, 17 n_harm, 18.. cos, then sin
NPAR_FIXED = 18


def load_groups(path):
    """The dimensionless groups and the LLE tolerance of a summary.json."""
    with open(path) as fh:
        summary = json.load(fh)
    params = summary["parameters"]
    g = params["dimensionless"]
    damping = g.get("mesh_damping", "always")
    if damping != "always":
        sys.exit(f"mesh_damping = {damping!r}: this reference implements 'always' only")
    tol = params.get("classify", {}).get("lle_tolerance", 1e-3)
    return g, tol


def pack(g):
    """Flat float64 parameter vector of the groups `g`."""
    kc = list(g["kappa_cos"])
    ks = list(g["kappa_sin"])
    n = max(len(kc), len(ks))
    kc += [0.0] * (n - len(kc))
    ks += [0.0] * (n - len(ks))
    r = g["r"]
    zb = g["zeta_b"]
    p = [g["cc"], g["cs"], g["mu"][0], g["mu"][1]]
    p += [2.0 * zb[i] * r[i] for i in range(4)]
    p += [r[i] * r[i] for i in range(4)]
    p += [2.0 * g["zeta_m"], g["f_m"], g["e_0"], g["e_a"], g["phase"], float(n)]
    p += kc + ks
    return np.array(p, dtype=np.float64)


@njit(cache=False)
def static_equilibrium(par, x):
    """GearSystem::static_equilibrium: mean stiffness, mean TE, at rest."""
    cc, cs, mu1, mu2 = par[0], par[1], par[2], par[3]
    f_m, e_0 = par[13], par[14]
    p = f_m / cc
    y1 = -mu1 * cc * p / par[8]
    z1 = -mu1 * cs * p / par[9]
    y2 = mu2 * cc * p / par[10]
    z2 = mu2 * cs * p / par[11]
    if p > 0.0:
        delta = p + 1.0
    elif p < 0.0:
        delta = p - 1.0
    else:
        delta = 0.0
    x[0] = (delta + e_0 - cs * (z1 - z2)) / cc - y1 + y2
    x[1] = y1
    x[2] = z1
    x[3] = y2
    x[4] = z2
    for i in range(5, 10):
        x[i] = 0.0


@njit(cache=False)
def forcing_table(par, omega, steps, tab):
    """kappa, E, dE/dtau at the 2*steps half-step nodes of one mesh period.

    The forcing is periodic with the mesh period T = 2 pi / Omega and the
    steps divide it exactly, so node j (tau = j h / 2 + k T) repeats in every
    period.
    """
    n = int(par[17])
    e_0, e_a, phase = par[14], par[15], par[16]
    T = 2.0 * math.pi / omega
    for j in range(2 * steps + 1):
        tau = j * (T / (2 * steps))
        kap = 1.0
        for m in range(n):
            arg = (m + 1) * omega * tau
            kap += par[NPAR_FIXED + m] * math.cos(arg) + par[NPAR_FIXED + n + m] * math.sin(arg)
        tab[j, 0] = kap
        tab[j, 1] = e_0 + e_a * math.sin(omega * tau + phase)
        tab[j, 2] = e_a * omega * math.cos(omega * tau + phase)


@njit(cache=False, inline="always")
def field(par, kap, e, de, x, out):
    """Right-hand side at forcing (kap, e, de); returns the slope of g."""
    cc, cs, mu1, mu2 = par[0], par[1], par[2], par[3]
    d = cc * (x[0] + x[1] - x[3]) + cs * (x[2] - x[4]) - e
    dr = cc * (x[5] + x[6] - x[8]) + cs * (x[7] - x[9]) - de
    if d > 1.0:
        gd = d - 1.0
        slope = 1.0
    elif d < -1.0:
        gd = d + 1.0
        slope = 1.0
    elif d == -1.0:
        gd = 0.0
        slope = 1.0  # gap_slope(-1) = 1 (back-side side of the switch)
    else:
        gd = 0.0
        slope = 0.0
    p = kap * gd + par[12] * dr
    out[0] = x[5]
    out[1] = x[6]
    out[2] = x[7]
    out[3] = x[8]
    out[4] = x[9]
    out[5] = par[13] - cc * p
    out[6] = -par[4] * x[6] - par[8] * x[1] - mu1 * cc * p
    out[7] = -par[5] * x[7] - par[9] * x[2] - mu1 * cs * p
    out[8] = -par[6] * x[8] - par[10] * x[3] + mu2 * cc * p
    out[9] = -par[7] * x[9] - par[11] * x[4] + mu2 * cs * p
    return slope


@njit(cache=False, inline="always")
def tangent(par, kslope, v, out):
    """(df/dx) v with the mesh stiffness slope kappa g' = kslope."""
    cc, cs, mu1, mu2 = par[0], par[1], par[2], par[3]
    dd = cc * (v[0] + v[1] - v[3]) + cs * (v[2] - v[4])
    ddr = cc * (v[5] + v[6] - v[8]) + cs * (v[7] - v[9])
    dp = kslope * dd + par[12] * ddr
    out[0] = v[5]
    out[1] = v[6]
    out[2] = v[7]
    out[3] = v[8]
    out[4] = v[9]
    out[5] = -cc * dp
    out[6] = -par[4] * v[6] - par[8] * v[1] - mu1 * cc * dp
    out[7] = -par[5] * v[7] - par[9] * v[2] - mu1 * cs * dp
    out[8] = -par[6] * v[8] - par[10] * v[3] + mu2 * cc * dp
    out[9] = -par[7] * v[9] - par[11] * v[4] + mu2 * cs * dp


@njit(cache=False)
def lle_point(par, omega, steps, transient, record):
    """Benettin LLE per unit tau at one Omega (fresh start at equilibrium)."""
    T = 2.0 * math.pi / omega
    h = T / steps
    tab = np.empty((2 * steps + 1, 3))
    forcing_table(par, omega, steps, tab)
    x = np.empty(10)
    static_equilibrium(par, x)
    v = np.empty(10)
    for i in range(10):
        v[i] = 1.0 / math.sqrt(10.0)
    k1 = np.empty(10)
    k2 = np.empty(10)
    k3 = np.empty(10)
    k4 = np.empty(10)
    l1 = np.empty(10)
    l2 = np.empty(10)
    l3 = np.empty(10)
    l4 = np.empty(10)
    xs = np.empty(10)
    vs = np.empty(10)
    sum_log = 0.0
    for period in range(transient + record):
        with_tangent = period >= transient
        for s in range(steps):
            j = 2 * s
            ka, ea, da = tab[j, 0], tab[j, 1], tab[j, 2]
            kb, eb, db = tab[j + 1, 0], tab[j + 1, 1], tab[j + 1, 2]
            kc, ec, dc = tab[j + 2, 0], tab[j + 2, 1], tab[j + 2, 2]
            # stage 1
            c1 = field(par, ka, ea, da, x, k1)
            for i in range(10):
                xs[i] = x[i] + 0.5 * h * k1[i]
            if with_tangent:
                tangent(par, ka * c1, v, l1)
            # stage 2
            c2 = field(par, kb, eb, db, xs, k2)
            if with_tangent:
                for i in range(10):
                    vs[i] = v[i] + 0.5 * h * l1[i]
                tangent(par, kb * c2, vs, l2)
            for i in range(10):
                xs[i] = x[i] + 0.5 * h * k2[i]
            # stage 3
            c3 = field(par, kb, eb, db, xs, k3)
            if with_tangent:
                for i in range(10):
                    vs[i] = v[i] + 0.5 * h * l2[i]
                tangent(par, kb * c3, vs, l3)
            for i in range(10):
                xs[i] = x[i] + h * k3[i]
            # stage 4
            c4 = field(par, kc, ec, dc, xs, k4)
            if with_tangent:
                for i in range(10):
                    vs[i] = v[i] + h * l3[i]
                tangent(par, kc * c4, vs, l4)
            for i in range(10):
                x[i] += (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            if with_tangent:
                for i in range(10):
                    v[i] += (h / 6.0) * (l1[i] + 2.0 * l2[i] + 2.0 * l3[i] + l4[i])
        if not math.isfinite(x[0]) or abs(x[0]) > 1e6:
            return math.nan
        if with_tangent:
            nrm = 0.0
            for i in range(10):
                nrm += v[i] * v[i]
            nrm = math.sqrt(nrm)
            sum_log += math.log(nrm)
            for i in range(10):
                v[i] /= nrm
    return sum_log / (record * T)


@njit(cache=False)
def lle_sweep(par, omegas, steps, transient, record, out):
    """lle_point at every Omega, one after another (one thread)."""
    for k in range(omegas.shape[0]):
        out[k] = lle_point(par, omegas[k], steps, transient, record)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("summary", help="gearchaos summary.json (its parameters are used)")
    ap.add_argument("--points", type=int, default=100)
    ap.add_argument("--from", dest="lo", type=float, default=0.0273)
    ap.add_argument("--to", dest="hi", type=float, default=1.637)
    ap.add_argument("--omega", type=float, nargs="+", help="explicit speeds (instead of the grid)")
    ap.add_argument("--steps", type=int, default=256, help="RK4 steps per mesh period")
    ap.add_argument("--transient", type=int, default=300, help="transient mesh periods")
    ap.add_argument("--record", type=int, default=100, help="recorded mesh periods (LLE)")
    ap.add_argument("--out", default="numba_reference.csv", help="CSV of omega,lle,chaotic")
    args = ap.parse_args()

    groups, tol = load_groups(args.summary)
    par = pack(groups)
    if args.omega:
        omegas = np.array(args.omega, dtype=np.float64)
    else:
        omegas = np.linspace(args.lo, args.hi, args.points)

    # JIT compile on one short point (not timed).
    t0 = time.perf_counter()
    warm = np.empty(1)
    lle_sweep(par, omegas[:1].copy(), 16, 2, 2, warm)
    compile_s = time.perf_counter() - t0

    lle = np.empty(omegas.shape[0])
    t0 = time.perf_counter()
    c0 = time.process_time()
    lle_sweep(par, omegas, args.steps, args.transient, args.record, lle)
    total = time.perf_counter() - t0
    cpu = time.process_time() - c0

    chaotic = lle > tol
    with open(args.out, "w") as fh:
        fh.write("omega,lle,chaotic\n")
        for w, l, c in zip(omegas, lle, chaotic):
            fh.write(f"{w:.9e},{l:.9e},{int(c)}\n")
    print(
        f"numba reference: {len(omegas)} points, {args.steps} steps/period, "
        f"{args.transient}+{args.record} periods, lle_tolerance {tol:g}"
    )
    print(f"compile (excluded) {compile_s:.3f} s")
    print(f"chaotic points {int(chaotic.sum())} of {len(omegas)}")
    print(f"total time {total:.4f} s  ({total / len(omegas) * 1e3:.2f} ms per point), cpu {cpu:.4f} s")
    print(f"csv {args.out}")


if __name__ == "__main__":
    main()
