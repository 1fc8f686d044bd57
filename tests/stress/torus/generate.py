#!/usr/bin/env python3
"""Ray sets with 50-digit reference roots for the ray-torus stress test (tests/tests/stress.rs).

Mirrors `make_rays` and `reference` of ../shared/bench/torus_quartic_error.py, with the
standard library's `random` instead of numpy (same distributions, its own stream), so the only
dependency is mpmath.  Torus: centre 0, axis z, ring radius R = 1, tube radius r.  A ray is
o + t d with |d| = 1 in float64; the reference is the smallest positive real root of the
quartic (x^2+y^2+z^2+R^2-r^2)^2 - 4R^2(x^2+y^2) = 0 computed by mpmath.polyroots at 50 digits
on the exact float64 ray (a root counts as real when |Im| <= 1e-25 max(1, |Re|)).

Each set is written to SET.csv: `#` comment lines (R, r, how made), then one ray per line:
`ox,oy,oz,dx,dy,dz,t` with every float in shortest round-trip form (Python repr), and `t`
either the reference root or `miss`.  Rays where polyroots does not converge are left out
(counted in the header).

Usage: python generate.py [N]   (N rays per set, default 300)
"""
import math, os, random, sys
import mpmath as mp

mp.mp.dps = 50
HERE = os.path.dirname(os.path.abspath(__file__))

# (file stem, ray kind, tube radius r).  R = 1 always.  The torus_quartic_error.py sets use
# r = 0.3 (and 1e-3 for "thin"); the SDL generic torus has r = 0.2 (docs/language.md §2.4), so the four
# general sets are also made for r = 0.2, usable against a fixed-tube torus.
SETS = [
    ("near_r0.3", "near", 0.3),
    ("far1e3_r0.3", "far1e3", 0.3),
    ("far1e5_r0.3", "far1e5", 0.3),
    ("grazing_r0.3", "grazing", 0.3),
    ("thin_r1e-3", "thin", 1e-3),
    ("near_r0.2", "near", 0.2),
    ("far1e3_r0.2", "far1e3", 0.2),
    ("far1e5_r0.2", "far1e5", 0.2),
    ("grazing_r0.2", "grazing", 0.2),
]


def norm(v):
    n = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    return [v[0] / n, v[1] / n, v[2] / n]


def rand_unit(rng):
    return norm([rng.gauss(0, 1), rng.gauss(0, 1), rng.gauss(0, 1)])


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def make_ray(kind, rng, R, r):
    if kind in ("near", "far1e3", "far1e5"):
        dist = {"near": 5.0, "far1e3": 1e3, "far1e5": 1e5}[kind]
        o = [x * dist for x in rand_unit(rng)]
        tgt = [rng.uniform(-(R + r), R + r), rng.uniform(-(R + r), R + r), rng.uniform(-r, r)]
        d = [tgt[i] - o[i] for i in range(3)]
    elif kind == "thin":
        o = [x * 5.0 for x in rand_unit(rng)]
        th = rng.uniform(0, 2 * math.pi)
        c = [R * math.cos(th), R * math.sin(th), 0.0]
        tgt = [c[i] + rng.uniform(-1.5 * r, 1.5 * r) for i in range(3)]
        d = [tgt[i] - o[i] for i in range(3)]
    elif kind == "grazing":
        th, ph = rng.uniform(0, 2 * math.pi), rng.uniform(0, 2 * math.pi)
        c = [R * math.cos(th), R * math.sin(th), 0.0]
        n = [math.cos(th) * math.cos(ph), math.sin(th) * math.cos(ph), math.sin(ph)]
        p = [c[i] + r * n[i] for i in range(3)]
        tan = norm(cross(n, rand_unit(rng)))
        ang = rng.uniform(-1e-3, 1e-3)
        d = [tan[i] * math.cos(ang) - n[i] * math.sin(ang) for i in range(3)]
        o = [p[i] - 5.0 * d[i] for i in range(3)]
    else:
        raise ValueError(kind)
    return o, norm(d)


def coeffs(o, d, R, r):
    g = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
    h = 2 * (o[0] * d[0] + o[1] * d[1] + o[2] * d[2])
    k = o[0] * o[0] + o[1] * o[1] + o[2] * o[2] + R * R - r * r
    R4 = 4 * R * R
    c4 = g * g
    c3 = 2 * g * h
    c2 = h * h + 2 * g * k - R4 * (d[0] * d[0] + d[1] * d[1])
    c1 = 2 * h * k - 2 * R4 * (o[0] * d[0] + o[1] * d[1])
    c0 = k * k - R4 * (o[0] * o[0] + o[1] * o[1])
    return c0, c1, c2, c3, c4


def reference(o, d, R, r):
    om = [mp.mpf(x) for x in o]
    dm = [mp.mpf(x) for x in d]
    c = coeffs(om, dm, mp.mpf(R), mp.mpf(r))
    try:
        rts = mp.polyroots([c[4], c[3], c[2], c[1], c[0]], maxsteps=200, extraprec=200)
    except mp.libmp.NoConvergence:
        return "fail"
    real = [x.real for x in rts if abs(mp.im(x)) <= mp.mpf(10) ** -25 * max(1, abs(x.real))]
    pos = [x for x in real if x > 0]
    return float(min(pos)) if pos else None


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 300
    for stem, kind, r in SETS:
        R = 1.0
        # One stream per set, so regenerating one set does not change the others.
        rng = random.Random(f"sdlc-torus-{stem}")
        lines, fails, hits = [], 0, 0
        for _ in range(n):
            o, d = make_ray(kind, rng, R, r)
            t = reference(o, d, R, r)
            if t == "fail":
                fails += 1
                continue
            hits += t is not None
            vals = [repr(float(x)) for x in o + d] + ["miss" if t is None else repr(t)]
            lines.append(",".join(vals))
        with open(os.path.join(HERE, stem + ".csv"), "w") as f:
            f.write(f"# torus R=1 r={r!r} set={kind} rays={len(lines)} hits={hits} "
                    f"dropped_no_convergence={fails}\n")
            f.write("# made by generate.py (mpmath polyroots, 50 digits); columns ox,oy,oz,dx,dy,dz,t\n")
            f.write("\n".join(lines) + "\n")
        print(f"{stem}: {len(lines)} rays, {hits} hits, {fails} dropped", flush=True)


if __name__ == "__main__":
    main()
