#!/usr/bin/env python3
"""Writes the seed corpora into fuzz/seeds/<target>/ (stdlib only; not committed).

Seeds are the small files of fame-cli's bad-input corpus, a few hand-made valid files and,
when given (`--extra DIR`), files written by `fame` (a canonical GLB, a small knowledge base,
a run.json). `run.sh seed` runs this, fuzzes from the seeds, and `cmin` keeps what adds
coverage in fuzz/corpus/<target>/, which is committed.
"""
import os, shutil, struct, sys

here = os.path.dirname(os.path.abspath(__file__))
bad = os.path.join(here, '..', 'fame-cli', 'tests', 'data', 'bad-inputs')
seeds = os.path.join(here, 'seeds')

def read(path):
    with open(path, 'rb') as f:
        return f.read()

def put(target, name, data):
    folder = os.path.join(seeds, target)
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, name), 'wb') as f:
        f.write(data if isinstance(data, bytes) else data.encode())

shutil.rmtree(seeds, ignore_errors=True)
CUBE = b'''o box
v 0 0 0
v 1 0 0
v 0 1 0
v 1 1 0
v 0 0 1
v 1 0 1
v 0 1 1
v 1 1 1
usemtl wood
f 1 3 4 2
f 5 6 8 7
usemtl metal
f 1 2 6 5
f 3 7 8 4
f 1 5 7 3
f 2 4 8 6
g legs
v 3 0 0
v 4 0 0
v 3 1 0
f 9 10 11
v 6 0 0
v 7 0 0
v 6 1 0
f 12 13 14
'''
RICH_SIDECAR = b'''{"format": "fame-sidecar/1", "name": "rich", "categories": ["chair"], "up": "y",
 "size": [1, 2, 3], "split": [{"group": "legs", "by": "components"}, {"group": "box", "by": "material"}],
 "parts": [{"name": "seat", "groups": ["box.wood"], "label": "sitting"},
           {"name": "leg", "groups": ["legs.0", "legs.1"], "label": "support"}],
 "drop": ["box.metal"], "symmetry": [["seat", "leg"]],
 "contacts": [{"parts": ["seat", "leg"], "position": [0, 0, 1]}]}'''
put('obj', 'cube.obj', CUBE)
put('obj', 'rich.obj', CUBE + b'\0' + RICH_SIDECAR)
for name in sorted(os.listdir(bad)):
    path = os.path.join(bad, name)
    if name.endswith('.obj'):
        data = read(path)
        side = path[:-4] + '.fame.json'
        if os.path.exists(side):
            data += b'\0' + read(side)
        put('obj', name, data)
    elif name.endswith('.glb'):
        put('glb', name, read(path))
    elif name.endswith('.off'):
        data = read(path)
        seg = path[:-4] + '.seg'
        if os.path.exists(seg):
            data += b'\0' + read(seg)
        put('off', name, data)
    elif name.endswith('.xml'):
        put('mjcf', name, read(path))

def stl_binary(triangles):
    out = b'\0' * 80 + struct.pack('<I', len(triangles))
    for t in triangles:
        out += struct.pack('<12fH', 0, 0, 0, *[c for v in t for c in v], 0)
    return out

V = [(x, y, z) for z in (0, 1) for y in (0, 1) for x in (0, 1)]
FACES = [(0, 2, 3), (0, 3, 1), (4, 5, 7), (4, 7, 6), (0, 1, 5), (0, 5, 4),
         (2, 6, 7), (2, 7, 3), (0, 4, 6), (0, 6, 2), (1, 3, 7), (1, 7, 5)]
cube_stl = stl_binary([tuple(V[i] for i in f) for f in FACES])
ascii_stl = 'solid cube\n' + ''.join(
    'facet normal 0 0 0\nouter loop\n' + ''.join('vertex %g %g %g\n' % V[i] for i in f) + 'endloop\nendfacet\n'
    for f in FACES[:4]) + 'endsolid cube\n'
put('stl', 'cube.stl', cube_stl)
put('stl', 'cube-ascii.stl', ascii_stl)
for name in sorted(os.listdir(os.path.join(bad, 'mjcf'))):
    put('stl', name, read(os.path.join(bad, 'mjcf', name)))
MJCF = b'''<mujoco model="chair_fuzz"><compiler meshdir="m"/>
<asset><mesh file="leg.stl" name="leg" scale="0.5 0.5 0.5"/><mesh file="seat.stl" name="seat"/></asset>
<equality><weld body1="0_part0" body2="1_part1"/></equality>
<worldbody>
<body name="0_part0" pos="0 0 0" quat="1 0 0 0"><geom type="mesh" mesh="leg" pos="0 0 0.1" quat="0.7071 0.7071 0 0"/>
<site name="leg-seat,0,180,conn_site" pos="0 0 0.5"/></body>
<body name="1_part1" pos="0 0 0.5" quat="1 0 0 0"><geom type="mesh" mesh="seat"/>
<site name="seat-leg,0,180,conn_site" pos="0 0 0"/>
<body name="2_part2" pos="1 0 0"><geom type="mesh" mesh="seat"/></body></body>
</worldbody></mujoco>
'''
put('mjcf', 'chair.xml', MJCF + b'\0' + cube_stl)
put('mjcf', 'chair-ascii.xml', MJCF + b'\0' + ascii_stl.encode())
ikea = os.path.join(here, '..', '..', 'shared', 'data', 'ikea-furniture', 'objects', 'chair_agne_0007.xml')
for candidate in [ikea, '/work/shared/data/ikea-furniture/objects/chair_agne_0007.xml']:
    if os.path.exists(candidate):
        put('mjcf', 'chair_agne_0007.xml', read(candidate) + b'\0' + cube_stl)
        break
put('off', 'cube.off', 'OFF\n8 6 0\n' + ''.join('%g %g %g\n' % v for v in V) +
    '4 0 2 3 1\n4 4 5 7 6\n4 0 1 5 4\n4 2 6 7 3\n4 0 4 6 2\n4 1 3 7 5\n' + '\0' + '1\n1\n2\n2\n3\n3\n')
put('off', 'coff.off', 'COFF8 2 0 # comment\n' + ''.join('%g %g %g 255 0 0\n' % v for v in V) + '3 0 1 2\n3 4 5 6 1 2 3\n')
# Point sets: a cube's corners and face centres, split in two, with and without normals.
CUBE_POINTS = V + [(0.5, 0.5, 0), (0.5, 0.5, 1), (0.5, 0, 0.5), (0.5, 1, 0.5), (0, 0.5, 0.5), (1, 0.5, 0.5)]
put('pts', 'cube.pts', ''.join('%g %g %g\n' % p for p in CUBE_POINTS) + '\0' +
    ''.join('%d\n' % (1 + (i % 2)) for i in range(len(CUBE_POINTS))))
put('pts', 'cube-normals.pts', '# with normals\n' + ''.join(
    '%g %g %g %g %g %g\n' % (p + tuple(c - 0.5 for c in p)) for p in CUBE_POINTS))
put('pts', 'grid.pts', ''.join('%d %d %g\n' % (i % 6, i // 6, 0.1 * (i % 3)) for i in range(36)) + '\0' +
    ''.join('%d\n' % (i // 12) for i in range(36)))
put('pts', 'labelled.txt', ''.join('%g %g %g %g %g %g %d.000000\n' % (p + tuple(c - 0.5 for c in p) + (12 + i % 3,))
                                   for i, p in enumerate(CUBE_POINTS)))
put('pts', 'labelled4.pts', ''.join('%g %g %g %d\n' % (p + (i % 2,)) for i, p in enumerate(CUBE_POINTS)))
put('pts', 'bad-count.pts', '0 0 0\n1 0\n')
put('pts', 'bad-seg.pts', '0 0 0\n1 0 0\n\0' + '7\n')
extra = sys.argv[sys.argv.index('--extra') + 1] if '--extra' in sys.argv else None
if extra:
    for name in sorted(os.listdir(extra)):
        data = read(os.path.join(extra, name))
        if name.endswith('.glb'):
            put('glb', name, data)
        elif name.startswith('kb'):
            put('kb', name, data)
        elif name.startswith('run'):
            put('run', name, data)
for target in sorted(os.listdir(seeds)):
    print(target, len(os.listdir(os.path.join(seeds, target))))
