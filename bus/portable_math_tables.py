#!/usr/bin/env python3
"""Prints the constant tables of bus/portable_math.hpp, computed to 60 digits and rounded to the
nearest double (Python's float(Decimal) rounds correctly). Run it to check or regenerate them:
    python3 bus/portable_math_tables.py
Nothing here is needed at build time; the header holds the output."""
from decimal import Decimal, getcontext
from fractions import Fraction
import math

getcontext().prec = 60


def pi():
    # Machin: pi = 16 atan(1/5) - 4 atan(1/239)
    return 16 * atan_small(Decimal(1) / 5) - 4 * atan_small(Decimal(1) / 239)


def atan_small(x):
    term, total, n, x2 = x, Decimal(0), 1, x * x
    while True:
        t = term / n
        if abs(t) < Decimal(10) ** -70:
            return total
        total += t if (n // 2) % 2 == 0 else -t
        term *= x2
        n += 2


def atan(x):  # any |x| <= 1: halve the argument twice, atan(x) = 2 atan(x / (1 + sqrt(1 + x^2)))
    for _ in range(3):
        x = x / (1 + (1 + x * x).sqrt())
    return 8 * atan_small(x)


def sin_cos(x):
    s, c, term, n = Decimal(0), Decimal(0), Decimal(1), 0
    while abs(term) > Decimal(10) ** -70 or n < 4:
        if n % 4 == 0:
            c += term
        elif n % 4 == 1:
            s += term
        elif n % 4 == 2:
            c -= term
        else:
            s -= term
        n += 1
        term = term * x / n
    return s, c


def exp(x):
    total, term, n = Decimal(1), Decimal(1), 1
    while abs(term) > Decimal(10) ** -70:
        term = term * x / n
        total += term
        n += 1
    return total


def ln2():  # 2 atanh(1/3)
    x, total, term, n = Decimal(1) / 3, Decimal(0), Decimal(1) / 3, 1
    while term > Decimal(10) ** -70:
        total += term / n
        term *= x * x
        n += 2
    return 2 * total


def hexd(d):
    # sin(pi), cos(pi / 2), ...: zero to 60 digits is zero
    return (0.0 if abs(d) < Decimal(10) ** -50 else float(d)).hex()


def split(value, bits, count):
    """value as `count` parts, each but the last of `bits` significant bits, the last rounded."""
    parts = []
    rest = Fraction(value)
    for _ in range(count - 1):
        e = math.floor(math.log2(abs(float(rest))))  # truncate rest to `bits` significant bits
        scale = Fraction(2) ** (bits - 1 - e)
        head = Fraction(int(rest * scale)) / scale
        parts.append(float(head))
        assert Fraction(parts[-1]) == head
        rest -= head
    parts.append(float(rest))
    return parts


PI = pi()
print("// pi / 32 in four parts (24, 24, 24 and 53 significant bits): k * part is exact for |k| < 2^29")
for name, p in zip(("kPio32a", "kPio32b", "kPio32c", "kPio32d"), split(Fraction(PI / 32), 24, 4)):
    print(f"constexpr double {name} = {p.hex()};")
print(f"constexpr double k32OverPi = {hexd(32 / PI)};")
print(f"constexpr double kPi = {hexd(PI)};  // the double nearest pi")
print(f"constexpr double kPiLo = {hexd(PI - Decimal(float(PI)))};  // pi - kPi")
print(f"constexpr double kPio2 = {hexd(PI / 2)};")
print(f"constexpr double kPio2Lo = {hexd(PI / 2 - Decimal(float(PI / 2)))};")
print("// sin(j pi / 32), j = 0..63 (and cos(j pi / 32) = sin((j + 16) pi / 32))")
print("constexpr double kSinTable[64] = {")
print(",\n".join("    " + hexd(sin_cos(j * PI / 32)[0]) for j in range(64)) + "};")
print("// atan(i / 16), i = 0..16")
print("constexpr double kAtanTable[17] = {")
print(",\n".join("    " + hexd(atan(Decimal(i) / 16)) for i in range(17)) + "};")
L2 = ln2()
print("// ln 2 / 64 in two parts (the first of 36 significant bits): n * part is exact for |n| < 2^17")
for name, p in zip(("kLn2o64a", "kLn2o64b"), split(Fraction(L2 / 64), 36, 2)):
    print(f"constexpr double {name} = {p.hex()};")
print(f"constexpr double k64OverLn2 = {hexd(64 / L2)};")
print("// ln 2 in two parts (the first of 32 significant bits): e * part is exact for |e| < 2^21")
for name, p in zip(("kLn2a", "kLn2b"), split(Fraction(L2), 32, 2)):
    print(f"constexpr double {name} = {p.hex()};")
print("// 2^(j / 64), j = 0..63")
print("constexpr double kExp2Table[64] = {")
print(",\n".join("    " + hexd(exp(j * L2 / 64)) for j in range(64)) + "};")
