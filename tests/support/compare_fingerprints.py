#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Runs two builds' backend_fingerprint programs and checks that they computed the same numbers.

    compare_fingerprints.py NATIVE_PROGRAM KOKKOS_PROGRAM

Both print "backend <name>" and then "name value" lines (backend_fingerprint.cpp). The backends
must differ (else the comparison proves nothing), the names must be the same, counts (integers:
iterations, convergence flags) equal, and real values equal to round-off:
|a - b| <= 1e-12 max(|a|, |b|). Why 1e-12: on one thread both backends run the same operations in
the same order (Kokkos' Serial reduces in index order, as the native Serial does), so the values
are expected bitwise equal; 1e-12 (about 10^4 units in the last place) leaves room for a
compiler's different evaluation of one partial sum, and none for a different algorithm or an
iteration more or less (a CG iterate differs from the next one by far more). Exit status 0 when
all agree; otherwise every disagreement is listed and the status is 1.
"""
import subprocess
import sys

RELATIVE_TOLERANCE = 1e-12


def run(program):
    out = subprocess.run([program], check=True, capture_output=True, text=True).stdout
    backend, values = None, {}
    for line in out.splitlines():
        name, value = line.split(" ", 1)
        if name == "backend":
            backend = value
        else:
            values[name] = value
    if backend is None or not values:
        sys.exit(f"{program}: no fingerprint in its output")
    return backend, values


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    (native_backend, native), (other_backend, other) = run(sys.argv[1]), run(sys.argv[2])
    print(f"comparing {native_backend} ({sys.argv[1]}) with {other_backend} ({sys.argv[2]})")
    if native_backend == other_backend:
        sys.exit(f"both programs ran the {native_backend} backend: nothing is compared")
    failures = []
    if set(native) != set(other):
        failures.append(f"different quantities: {sorted(set(native) ^ set(other))}")
    worst = 0.0
    for name in sorted(set(native) & set(other)):
        a, b = native[name], other[name]
        if "." not in a and "e" not in a and "." not in b and "e" not in b:
            if a != b:
                failures.append(f"{name}: {a} vs {b}")
            continue
        x, y = float(a), float(b)
        scale = max(abs(x), abs(y))
        rel = abs(x - y) / scale if scale > 0 else 0.0
        worst = max(worst, rel)
        if not rel <= RELATIVE_TOLERANCE:
            failures.append(f"{name}: {a} vs {b} (relative difference {rel:.3g})")
    print(f"{len(native)} quantities, largest relative difference {worst:.3g} "
          f"(allowed {RELATIVE_TOLERANCE:g})")
    for f in failures:
        print("DIFFERS", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
