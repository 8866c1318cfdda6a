#!/usr/bin/env python3
"""Two beads in simple shear under the stokes scheme's step: does the
height a bead ends at after riding over another depend on the step?

Diameter 1 (lengths in d), relative position r = r_i - r_j, shear rate g:
the relative velocity is g r_z along x. A step of f = g dt moves r_x by
f r_z (the advection of both beads), then an overlap (|r| < 1) is
projected out along r, as the stokes scheme's sweeps do for a pair alone.
The bead starts 1.5 d upstream with impact parameter b (height) and
offset y across the flow, at a random phase within a step, and is
followed until 1.5 d downstream. Prints, for each f, the mean of the final
height minus b over (b, y) weighted by the flux b (beads reach the other
at a rate proportional to their height difference): the displacement
across the layers a collision gives. Pure Python, no arguments.

  python3 tools/diagnostics/two_bead_shear.py
"""
import math
import random


def final_height(b, y, f, phase):
    x, z = -1.5 - phase * f * b, b
    while x <= 1.5:
        x += f * z
        r = math.sqrt(x * x + y * y + z * z)
        if r < 1.0:
            x, y, z = x / r, y / r, z / r
    return z


def main():
    random.seed(1)
    samples = [(random.random(), random.uniform(-1.0, 1.0), random.random()) for _ in range(20000)]
    print("step f = g dt | mean height gained in a collision (flux-weighted, d)")
    for f in (0.4, 0.2, 0.1, 0.0667, 0.0333, 0.0167):
        s = w = 0.0
        for b, y, ph in samples:
            s += b * (final_height(b, y, f, ph) - b)
            w += b
        print("%13.4f | %.4f" % (f, s / w))


if __name__ == "__main__":
    main()
