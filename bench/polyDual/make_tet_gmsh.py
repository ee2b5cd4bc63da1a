#!/usr/bin/env python3
"""Write a jittered Kuhn/Freudenthal tetrahedral block as a gmsh 2.2 ASCII .msh file,
for gmshToFoam (so that the tet polyMesh is made by OpenFOAM's own tools).

N x N x N cubes of size 1/N, each split into 6 tets around its main diagonal
(conforming); interior points jittered by up to JITTER * h (deterministic).
Boundary triangles get one physical group per box side (xMin ... zMax).

Usage: make_tet_gmsh.py N out.msh [jitter]
"""
import random
import sys

n = int(sys.argv[1])
out = sys.argv[2]
jitter = float(sys.argv[3]) if len(sys.argv) > 3 else 0.1
h = 1.0 / n
rng = random.Random(1912)


def pid(i, j, k):
    return i + (n + 1) * (j + (n + 1) * k)


pts = []
for k in range(n + 1):
    for j in range(n + 1):
        for i in range(n + 1):
            p = [i * h, j * h, k * h]
            for d, c in enumerate((i, j, k)):
                r = rng.uniform(-jitter, jitter) * h
                if 0 < c < n:
                    p[d] += r
            pts.append(p)

perms = [(0, 1, 2), (0, 2, 1), (1, 0, 2), (1, 2, 0), (2, 0, 1), (2, 1, 0)]
tets = []
for k in range(n):
    for j in range(n):
        for i in range(n):
            for p in perms:
                c = [i, j, k]
                t = [pid(*c)]
                for s in range(3):
                    c[p[s]] += 1
                    t.append(pid(*c))
                # even permutations of the axes give positive tets
                if p in ((0, 2, 1), (1, 0, 2), (2, 1, 0)):
                    t[1], t[2] = t[2], t[1]
                tets.append(t)

# boundary triangles: each cube face on the box split along the diagonal the Kuhn
# tets use (through the lower corner of the cube's main diagonal direction).
names = ['xMin', 'xMax', 'yMin', 'yMax', 'zMin', 'zMax']
tris = []
for axis in range(3):
    a1, a2 = (axis + 1) % 3, (axis + 2) % 3
    for side in range(2):
        for u in range(n):
            for v in range(n):
                def corner(du, dv):
                    c = [0, 0, 0]
                    c[axis] = side * n
                    c[a1] = u + du
                    c[a2] = v + dv
                    return pid(*c)
                q0, q1, q2, q3 = corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)
                # the Kuhn diagonal of this face joins (0,0) and (1,1)
                tris.append((q0, q1, q2, 2 * axis + side))
                tris.append((q0, q2, q3, 2 * axis + side))

with open(out, 'w') as fh:
    fh.write('$MeshFormat\n2.2 0 8\n$EndMeshFormat\n')
    fh.write('$PhysicalNames\n%d\n' % (len(names) + 1))
    fh.write('3 1 "internal"\n')
    for i, nm in enumerate(names):
        fh.write('2 %d "%s"\n' % (i + 2, nm))
    fh.write('$EndPhysicalNames\n$Nodes\n%d\n' % len(pts))
    fh.write(''.join('%d %.12g %.12g %.12g\n' % (i + 1, p[0], p[1], p[2])
                     for i, p in enumerate(pts)))
    fh.write('$EndNodes\n$Elements\n%d\n' % (len(tris) + len(tets)))
    lines = []
    e = 1
    for a, b, c, s in tris:
        lines.append('%d 2 2 %d %d %d %d %d\n' % (e, s + 2, s + 2, a + 1, b + 1, c + 1))
        e += 1
    for t in tets:
        lines.append('%d 4 2 1 1 %d %d %d %d\n' % (e, t[0] + 1, t[1] + 1, t[2] + 1, t[3] + 1))
        e += 1
    fh.write(''.join(lines))
    fh.write('$EndElements\n')
print('wrote', out, 'points', len(pts), 'tets', len(tets), 'boundary triangles', len(tris))
