# Writes blade.stl beside this script: the tool of the LIGGGHTS comparison (the blade of
# solver/scenarios/soilbin_liggghts.json, generator "blade"): a flat blade 0.228 m wide at a 25 deg
# rake, 0.12 m along its slope, and a vertical shank 0.03 m wide up to z = 0.4 m. Metres; the
# leading edge at x = 0, z = 0 (the tool travels in +x, so its back is at -x).
import math
import os

w, L, rake, shank_w, shank_top = 0.228, 0.12, math.radians(25), 0.03, 0.4
dx, dz = L * math.cos(rake), L * math.sin(rake)


def quad(a, b, c, d):
    return [(a, b, c), (a, c, d)]


tris = quad((0, -w / 2, 0), (0, w / 2, 0), (-dx, w / 2, dz), (-dx, -w / 2, dz))
tris += quad((-dx, -shank_w / 2, dz), (-dx, shank_w / 2, dz), (-dx, shank_w / 2, shank_top), (-dx, -shank_w / 2, shank_top))
with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "blade.stl"), "w") as f:
    f.write("solid blade\n")
    for t in tris:
        f.write(" facet normal 0 0 0\n  outer loop\n")
        for v in t:
            f.write("   vertex %.6g %.6g %.6g\n" % v)
        f.write("  endloop\n endfacet\n")
    f.write("endsolid blade\n")
