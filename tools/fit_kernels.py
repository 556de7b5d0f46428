#!/usr/bin/env python3
"""Fits the polynomial coefficients of hubsim-core/src/tire/kernels.rs and prints them as Rust.

    pip install mpmath==1.4.1 && python3 tools/fit_kernels.py
    python3 tools/fit_kernels.py --check hubsim-core/src/tire/kernels.rs   # CI: constants agree

Each function is fitted after its range reduction (see the module docs of kernels.rs) with
mpmath.chebyfit at 50 significant digits; the coefficients are then rounded to the nearest
double and printed in their shortest round-trip form, lowest power first. The printed
"fit error" is chebyfit's bound on the polynomial, scaled to the error it causes in the function.
"""

import re
import sys

import mpmath as mp

mp.mp.dps = 50


def atan_p(t):
    """P(t) = (atan(s) - s)/(s t), s = sqrt(t)."""
    if t == 0:
        return mp.mpf(-1) / 3
    s = mp.sqrt(t)
    return (mp.atan(s) - s) / (s * t)


def sin_q(u):
    """Q(u) = (sin(r) - r)/(r u), r = sqrt(u)."""
    if u == 0:
        return mp.mpf(-1) / 6
    r = mp.sqrt(u)
    return (mp.sin(r) - r) / (r * u)


def exp_r(r):
    """R(r) = (exp(r) - 1 - r)/r^2."""
    if r == 0:
        return mp.mpf(1) / 2
    return (mp.exp(r) - 1 - r) / (r * r)


ARRAYS = {}
SCALARS = {}
LINES = []


def emit(name, f, interval, n, scale, what):
    poly, err = mp.chebyfit(f, interval, n, error=True)
    ARRAYS[name] = [float(c) for c in reversed(poly)]  # chebyfit gives the highest power first
    LINES.append(f"// {what}: fit error {mp.nstr(err * scale, 3)}")
    LINES.append(f"const {name}: [f64; {n}] = [")
    LINES.extend(f"    {c!r}," for c in ARRAYS[name])
    LINES.append("];")


tan2 = mp.tan(mp.pi / 8) ** 2
# atan(s) = s + s t P(t): an error e in P moves atan by s^3 e, at most tan^2(pi/8) e relative.
emit("ATAN_COEFFS", atan_p, [0, tan2], 10, tan2, "relative, atan on |s| <= tan(pi/8)")
half_pi_sq = (mp.pi / 2) ** 2
emit("SIN_COEFFS", sin_q, [0, half_pi_sq], 8, (mp.pi / 2) ** 3, "absolute, sin on |r| <= pi/2")
h = mp.log(2) / (2 * 64)
# The upper bound is nudged by 1e-7 of h: chebyfit on the exactly symmetric interval loses the
# even-degree fits to a cancellation.
emit("EXP_COEFFS", exp_r, [-h, h * (1 + mp.mpf("1e-7"))], 4, h * h, "absolute, exp(r) on |r| <= ln2/128")
# Without reduction for |x| <= 1/2 (the MF's pKx3*dfz): the same R on the wider interval.
emit("EXP_SMALL_COEFFS", exp_r, [-0.5, 0.5 * (1 + mp.mpf("1e-7"))], 11, 0.25 / mp.exp(-0.5),
     "relative, exp(x) on |x| <= 1/2")
ARRAYS["EXP_TABLE"] = [float(mp.mpf(2) ** (mp.mpf(j) / 64)) for j in range(64)]
LINES.append("const EXP_TABLE: [f64; 64] = [")
LINES.extend(f"    {c!r}," for c in ARRAYS["EXP_TABLE"])
LINES.append("];")

ln2_hi = mp.mpf(float(mp.log(2)))
# Keep 32 significant bits of ln 2, so that k * LN2_HI / 64 is exact for |k| < 2^21.
ln2_hi = mp.floor(ln2_hi * 2**32) / 2**32
SCALARS.update(
    TAN_PI_8=float(mp.tan(mp.pi / 8)),
    TAN_3PI_8=float(mp.tan(3 * mp.pi / 8)),
    FRAC_PI_2_LO=float(mp.pi / 2 - mp.mpf(float(mp.pi / 2))),
    FRAC_PI_4_LO=float(mp.pi / 4 - mp.mpf(float(mp.pi / 4))),
    PI_LO=float(mp.pi - mp.mpf(float(mp.pi))),
    LN2_HI=float(ln2_hi),
    LN2_LO=float(mp.log(2) - ln2_hi),
)
LINES.extend(f"const {k}: f64 = {v!r};" for k, v in SCALARS.items())


def rust_number(text):
    return float(text.replace("_", ""))


def check(path):
    """Exit 1 unless every constant in the Rust file equals the one computed here."""
    src = open(path, encoding="utf-8").read()
    bad = []
    for name, values in ARRAYS.items():
        m = re.search(r"const %s: \[f64; (\d+)\] = \[(.*?)\];" % name, src, re.S)
        got = [rust_number(x) for x in m.group(2).split(",") if x.strip()] if m else None
        if got != values:
            bad.append(name)
    for name, value in SCALARS.items():
        m = re.search(r"const %s: f64 = ([-0-9_.e]+);" % name, src)
        if not m or rust_number(m.group(1)) != value:
            bad.append(name)
    if bad:
        print(f"{path}: differs from tools/fit_kernels.py in {', '.join(bad)}", file=sys.stderr)
        sys.exit(1)
    print(f"{path}: {len(ARRAYS)} tables and {len(SCALARS)} constants agree")


if len(sys.argv) == 3 and sys.argv[1] == "--check":
    check(sys.argv[2])
else:
    print("\n".join(LINES))
