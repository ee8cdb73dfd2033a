#!/usr/bin/env python3
"""Generate data/annotations/furniture_bench/<name>.json (fame-assembly/1) from the
furniture-bench kits (PyPI furniture-bench 0.1, MIT; extracted by
data/tools/fetch-furniture-bench.sh), stdlib only.

Each kit ships one OBJ per part in the part's own frame, and the assembled pose of every
part relative to the base part in its furniture class (furniture_bench/furniture/<kit>.py,
`assembled_rel_poses`, built with furniture_bench.utils.pose.get_mat / rot_mat): the pose
numbers are copied into POSES below, and this script multiplies them out. The base part's
frame has its "down" along +y (+z for the round table), so a half turn about x puts the
kit upright (canonical +z up). The kits are table-top models (10 to 20 cm); each is scaled
uniformly to a typical real height of its kind (HEIGHT). The lamp is left out (no lamp
category).

usage: gen_furniture_bench.py WHEEL_DIR [OUT_DIR]
"""
import json, math, os, sys
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from semantic import sem

S, P, L, T, R, N = 'support', 'placement', 'leaning', 'sitting', 'storage', None
MESH = 'furniture_bench/assets/furniture/mesh'
PI = math.pi


def rot(angles):
    """furniture_bench.utils.pose.rot_mat: Rz @ Ry @ Rx."""
    x, y, z = angles
    rx = [[1, 0, 0], [0, math.cos(x), -math.sin(x)], [0, math.sin(x), math.cos(x)]]
    ry = [[math.cos(y), 0, math.sin(y)], [0, 1, 0], [-math.sin(y), 0, math.cos(y)]]
    rz = [[math.cos(z), -math.sin(z), 0], [math.sin(z), math.cos(z), 0], [0, 0, 1]]
    return mul3(rz, mul3(ry, rx))


def mul3(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def mat(pos, angles):
    """furniture_bench.utils.pose.get_mat: a 4 x 4 pose (rows)."""
    r = rot(angles) if any(angles) else [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    return [r[0] + [pos[0]], r[1] + [pos[1]], r[2] + [pos[2]], [0, 0, 0, 1]]


def mul4(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(4)) for j in range(4)] for i in range(4)]


I4 = mat([0, 0, 0], [0, 0, 0])
HALF_TURN_X = [1, 0, 0, 0, -1, 0, 0, 0, -1]

# kit -> (category, library name, up, height in metres, [(part, mesh, label, semantic, pose)], symmetry, note)
KITS = {
 'square_table': ('table', 'table_furniture_bench_square', 'y', 0.74, [
    ('top', 'square_table/square_table_top.obj', P, 'top', I4),
    ('leg_1', 'square_table/square_table_leg1.obj', S, 'leg', mat([-0.05625, 0.046875, -0.05625], [0, 0, 0])),
    ('leg_2', 'square_table/square_table_leg2.obj', S, 'leg', mat([0.05625, 0.046875, -0.05625], [0, 0, 0])),
    ('leg_3', 'square_table/square_table_leg3.obj', S, 'leg', mat([-0.05625, 0.046875, 0.05625], [0, 0, 0])),
    ('leg_4', 'square_table/square_table_leg4.obj', S, 'leg', mat([0.05625, 0.046875, 0.05625], [0, 0, 0]))],
    [['leg_1', 'leg_2', 'leg_3', 'leg_4']], 'furniture_bench/furniture/square_table.py'),
 'desk': ('desk', 'desk_furniture_bench', 'y', 0.74, [
    ('top', 'desk/desk_top.obj', P, 'top', I4),
    ('leg_1', 'desk/desk_leg1.obj', S, 'leg', mat([-0.080, 0.065625, -0.05], [0, 0, 0])),
    ('leg_2', 'desk/desk_leg2.obj', S, 'leg', mat([-0.080, 0.065625, 0.05], [0, 0, 0])),
    ('leg_3', 'desk/desk_leg3.obj', S, 'leg', mat([0.080, 0.065625, -0.05], [0, 0, 0])),
    ('leg_4', 'desk/desk_leg4.obj', S, 'leg', mat([0.080, 0.065625, 0.05], [0, 0, 0]))],
    [['leg_1', 'leg_2', 'leg_3', 'leg_4']], 'furniture_bench/furniture/desk.py; the source calls it a desk (a 1.4 : 1 top on four legs)'),
 'round_table': ('table', 'table_furniture_bench_round', 'z', 0.74, [
    ('top', 'round_table/round_table_top.obj', P, 'top', I4),
    ('column', 'round_table/round_table_leg.obj', S, 'column', mat([0, 0, 0.044375], [PI / 2, 0, PI + PI / 36])),
    ('base', 'round_table/round_table_base.obj', S, 'base',
     mul4(mat([0, 0, 0.044375], [PI / 2, 0, PI + PI / 36]), mat([0, 0.053125, 0], [-PI / 2, PI / 2, 0])))],
    [], 'furniture_bench/furniture/round_table.py'),
 'stool': ('stool', 'stool_furniture_bench', 'y', 0.45, [
    ('seat', 'stool/stool_seat.obj', T, 'seat', I4),
    ('leg_1', 'stool/stool_leg1.obj', S, 'leg', mat([0, 0.045, 0.040542], [0, PI / 2, 0])),
    ('leg_2', 'stool/stool_leg2.obj', S, 'leg', mul4(mat([0, 0, 0], [0, 2 * PI / 3, 0]), mat([0, 0.045, 0.040542], [0, PI / 2, 0]))),
    ('leg_3', 'stool/stool_leg3.obj', S, 'leg', mul4(mat([0, 0, 0], [0, 4 * PI / 3, 0]), mat([0, 0.045, 0.040542], [0, PI / 2, 0])))],
    [], 'furniture_bench/furniture/stool.py; three legs'),
 'chair': ('chair', 'chair_furniture_bench', 'y', 0.85, [
    ('seat', 'chair/chair_seat.obj', T, 'seat', I4),
    ('leg_frame_left', 'chair/chair_leg1.obj', S, 'leg', mat([-0.03375, 0.045, -0.01875], [0, PI / 2, 0])),
    ('leg_frame_right', 'chair/chair_leg2.obj', S, 'leg', mat([0.03375, 0.045, -0.01875], [0, PI / 2, 0])),
    ('back', 'chair/chair_back.obj', L, 'back', mat([0, -0.0325, 0.05025], [0, 0, 0])),
    ('nut_right', 'chair/chair_nut1.obj', N, 'decoration', mat([0.035, 0, 0.0795], [-PI / 2, 0, 0])),
    ('nut_left', 'chair/chair_nut2.obj', N, 'decoration', mat([-0.035, 0, 0.0795], [-PI / 2, 0, 0]))],
    [['leg_frame_left', 'leg_frame_right']], 'furniture_bench/furniture/chair.py; the nuts fix the back'),
 'cabinet': ('cabinet', 'cabinet_furniture_bench', 'y', 0.9, [
    ('body', 'cabinet/cabinet_body.obj', S, 'body', I4),
    ('door_left', 'cabinet/cabinet_door_left.obj', N, 'door', mat([-0.02275, -0.0375, 0.025], [0, PI / 2, 0])),
    ('door_right', 'cabinet/cabinet_door_right.obj', N, 'door', mat([-0.0275, -0.0375, -0.025], [0, PI / 2, 0])),
    ('top', 'cabinet/cabinet_top.obj', P, 'top', mat([0.0, -0.07750, 0], [0, -PI / 2, 0]))],
    [], 'furniture_bench/furniture/cabinet.py'),
 'drawer': ('cabinet', 'cabinet_furniture_bench_drawers', 'y', 0.7, [
    ('box', 'drawer/drawer_box.obj', S, 'body', I4),
    ('drawer_top', 'drawer/drawer_container_top.obj', R, 'drawer', mat([0, -0.0345, 0.008], [0, 0, 0])),
    ('drawer_bottom', 'drawer/drawer_container_bottom.obj', R, 'drawer', mat([0, 0.0105, 0.008], [0, 0, 0]))],
    [], 'furniture_bench/furniture/drawer.py; a box with two drawers: a small chest of drawers (a cabinet by the taxonomy)'),
}
# Kits with more source triangles than DECIMATE_OVER are decimated to about MAX_TRIANGLES
# (as gen_sh3d.py does).
DECIMATE_OVER = 20000
MAX_TRIANGLES = 12000


def obj_stats(path):
    verts, tris = [], 0
    with open(path) as f:
        for line in f:
            if line.startswith('v '):
                verts.append(tuple(float(x) for x in line.split()[1:4]))
            elif line.startswith('f '):
                tris += len(line.split()) - 3
    return verts, tris


def canonical_z(v, up):
    """The canonical height of a kit-frame point: half turn about x, then the up axis."""
    x, y, z = v[0], -v[1], -v[2]
    return z if up == 'z' else y


def build(wheel, kit):
    cat, name, up, height, parts, symmetry, note = KITS[kit]
    zs, tris = [], 0
    out_parts = []
    for pname, mesh, label, semantic, pose in parts:
        verts, n = obj_stats(os.path.join(wheel, MESH, mesh))
        tris += n
        for v in verts:
            p = [sum(pose[i][k] * v[k] for k in range(3)) + pose[i][3] for i in range(3)]
            zs.append(canonical_z(p, up))
        d = {'name': pname, 'file': MESH + '/' + mesh}
        if label is not None:
            d['label'] = label
        d['semantic'] = sem(pname, cat, semantic)
        if pose is not I4:
            d['transform'] = [round(x, 12) for row in pose for x in row]
        out_parts.append(d)
    scale = round(height / (max(zs) - min(zs)), 4)
    ann = {'format': 'fame-assembly/1', 'name': name, 'categories': [cat], 'rotation': HALF_TURN_X, 'up': up,
           'scale': scale}
    if tris > DECIMATE_OVER:
        ann['max_triangles'] = MAX_TRIANGLES
    ann['parts'] = out_parts
    if symmetry:
        ann['symmetry'] = symmetry
    meta = {'source': 'furniture-bench', 'library': 'furniture-bench', 'path': MESH + '/' + kit, 'category': cat,
            'name': name, 'licence': 'MIT', 'creator': 'CLVR lab @ KAIST (furniture-bench)', 'catalog_name': kit,
            'triangles': tris, 'parts': len(out_parts), 'note': 'Assembled from %s; scaled by %s to %.2f m.' % (note, scale, height)}
    return ann, meta


def main():
    wheel = sys.argv[1]
    outdir = sys.argv[2] if len(sys.argv) > 2 else 'data/annotations/furniture_bench'
    os.makedirs(outdir, exist_ok=True)
    metas = []
    for kit in sorted(KITS):
        ann, meta = build(wheel, kit)
        fn = os.path.join(outdir, ann['name'] + '.json')
        with open(fn, 'w') as f:
            json.dump(ann, f, indent=1); f.write('\n')
        meta['annotation'] = os.path.relpath(fn, os.path.join(outdir, '..', '..'))
        metas.append(meta)
        print(meta['name'], meta['triangles'], meta['parts'], ann['scale'])
    with open(os.path.join(outdir, '..', 'furniture_bench_meta.json'), 'w') as f:
        json.dump({'models': metas, 'skipped': {'lamp': 'a lamp: no lamp category in the library'}}, f, indent=1)
        f.write('\n')


if __name__ == '__main__':
    main()
