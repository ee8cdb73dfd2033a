#!/usr/bin/env python3
"""Dump per-body geometry and site names of IKEA MJCF models (analysis aid).

usage: ikea_dump.py [IKEA_DIR] [model ...]  -> prints one line per body, and
writes nothing. Also importable: body_info(ikea_dir, model).
"""
import math, os, struct, sys, json
import xml.etree.ElementTree as ET

def qmul_vec(q, v):
    w, x, y, z = q
    n = math.sqrt(w*w+x*x+y*y+z*z) or 1.0
    w, x, y, z = w/n, x/n, y/n, z/n
    # rotation matrix
    r = [[1-2*(y*y+z*z), 2*(x*y-w*z), 2*(x*z+w*y)],
         [2*(x*y+w*z), 1-2*(x*x+z*z), 2*(y*z-w*x)],
         [2*(x*z-w*y), 2*(y*z+w*x), 1-2*(x*x+y*y)]]
    return [sum(r[i][j]*v[j] for j in range(3)) for i in range(3)]

def euler_to_quat(e):
    # MuJoCo default eulerseq xyz (intrinsic)
    ax, ay, az = e
    def q(axis, a):
        s = math.sin(a/2); c = math.cos(a/2)
        return [c] + [s if i == axis else 0.0 for i in range(3)]
    def mul(a, b):
        w1, x1, y1, z1 = a; w2, x2, y2, z2 = b
        return [w1*w2-x1*x2-y1*y2-z1*z2, w1*x2+x1*w2+y1*z2-z1*y2,
                w1*y2-x1*z2+y1*w2+z1*x2, w1*z2+x1*y2-y1*x2+z1*w2]
    return mul(mul(q(0, ax), q(1, ay)), q(2, az))

def fl(s, d):
    return [float(t) for t in s.split()] if s else d

def read_stl(path):
    with open(path, 'rb') as f:
        data = f.read()
    n = struct.unpack_from('<I', data, 80)[0]
    if 84 + 50*n == len(data):
        verts = []
        for i in range(n):
            off = 84 + 50*i + 12
            vs = struct.unpack_from('<9f', data, off)
            verts.extend([vs[0:3], vs[3:6], vs[6:9]])
        return n, verts
    # ASCII fallback
    verts = []
    for line in data.decode('ascii', 'replace').splitlines():
        t = line.split()
        if t and t[0] == 'vertex':
            verts.append(tuple(float(a) for a in t[1:4]))
    return len(verts)//3, verts

def geom_quat(g):
    if g.get('quat'):
        return fl(g.get('quat'), None)
    if g.get('euler'):
        return euler_to_quat(fl(g.get('euler'), None))
    return [1, 0, 0, 0]

def body_info(ikea_dir, model):
    objdir = os.path.join(ikea_dir, 'objects')
    root = ET.parse(os.path.join(objdir, model + '.xml')).getroot()
    meshes = {}
    for m in root.iter('mesh'):
        meshes[m.get('name')] = (m.get('file'), fl(m.get('scale'), [1, 1, 1]))
    welds = []
    for w in root.iter('weld'):
        welds.append((w.get('body1'), w.get('body2')))
    bodies = {}
    for b in root.find('worldbody').findall('body'):
        bpos = fl(b.get('pos'), [0, 0, 0]); bq = fl(b.get('quat'), [1, 0, 0, 0])
        lo = [1e9]*3; hi = [-1e9]*3; tris = 0; files = []
        for g in b.findall('geom'):
            if g.get('type') != 'mesh' or not g.get('mesh'):
                continue
            f, sc = meshes[g.get('mesh')]
            files.append(f)
            n, vs = read_stl(os.path.join(objdir, f))
            tris += n
            gp = fl(g.get('pos'), [0, 0, 0]); gq = geom_quat(g)
            for v in vs:
                p = qmul_vec(gq, [v[0]*sc[0], v[1]*sc[1], v[2]*sc[2]])
                p = [p[i]+gp[i] for i in range(3)]
                p = qmul_vec(bq, p)
                p = [p[i]+bpos[i] for i in range(3)]
                for i in range(3):
                    lo[i] = min(lo[i], p[i]); hi[i] = max(hi[i], p[i])
        sites = []
        for s in b.findall('site'):
            nm = s.get('name', '')
            if 'conn_site' in nm:
                sites.append(nm.split(',')[0])
        bodies[b.get('name')] = dict(files=files, tris=tris, lo=lo, hi=hi, sites=sites,
            welds=sorted({w[1] if w[0] == b.get('name') else w[0] for w in welds if b.get('name') in w}))
    return bodies

def main():
    ikea = sys.argv[1] if len(sys.argv) > 1 else '../shared/data/ikea-furniture'
    models = sys.argv[2:] or sorted(f[:-4] for f in os.listdir(os.path.join(ikea, 'objects')) if f.endswith('.xml'))
    for m in models:
        bi = body_info(ikea, m)
        lo = [min(b['lo'][i] for b in bi.values()) for i in range(3)]
        hi = [max(b['hi'][i] for b in bi.values()) for i in range(3)]
        c = [(lo[i]+hi[i])/2 for i in range(3)]
        print('== %s  bodies=%d tris=%d  ext=%s  centre=%s' % (m, len(bi), sum(b['tris'] for b in bi.values()),
              ' '.join('%.3f' % (hi[i]-lo[i]) for i in range(3)), ' '.join('%.3f' % v for v in c)))
        for name, b in bi.items():
            sz = [b['hi'][i]-b['lo'][i] for i in range(3)]
            cc = [(b['hi'][i]+b['lo'][i])/2 - c[i] for i in range(3)]
            print('  %-10s %-28s t=%5d size=%s ctr=%s zr=[%.3f,%.3f] sites=%s' % (name, ','.join(os.path.basename(f) for f in b['files'])[:28], b['tris'],
                  ' '.join('%.3f' % v for v in sz), ' '.join('%+.3f' % v for v in cc), b['lo'][2], b['hi'][2],
                  '|'.join(sorted(set(b['sites'])))[:90]))

if __name__ == '__main__':
    main()
