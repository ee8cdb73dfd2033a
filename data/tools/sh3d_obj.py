#!/usr/bin/env python3
"""Sweet Home 3D catalog + OBJ helpers (analysis aid, stdlib only).

OBJ grouping follows tobj-style behaviour: every `o` or `g` line starts a new
group (named by the rest of the line; an empty name is kept as ''), `usemtl`
does not start a group. Faces before any o/g go to group ''. A polygon with n
vertices counts n-2 triangles.
"""
import re, sys, os, json

def read_catalog(libdir):
    props = {}
    with open(os.path.join(libdir, 'PluginFurnitureCatalog.properties'), encoding='latin-1') as f:
        for line in f:
            line = line.rstrip('\n')
            m = re.match(r'([A-Za-z]+)#(\d+)=(.*)', line)
            if m:
                v = m.group(3).encode('latin-1').decode('unicode_escape') if '\\u' in m.group(3) else m.group(3)
                props.setdefault(int(m.group(2)), {})[m.group(1)] = v
    return props

def model_path(entry):
    p = entry['model']
    return p[1:] if p.startswith('/') else p

def parse_obj(path):
    """-> (groups: list of dict(name, tris, mats:set, faces: list of face vertex index lists,
    runs: the run of each face, fmats: the material of each face)), verts

    A run is a stretch of the file between two o/g/usemtl lines: the importer (tobj) keeps
    the vertices of each run apart, so connected components never cross a run boundary."""
    verts = []
    groups = []
    cur = None
    mat = None
    run = 0
    byname = {}
    def newgroup(name):
        # tobj: an empty name becomes 'unnamed_object'; faces of groups with
        # the same name (or split by usemtl) end up in one group here
        name = name or 'unnamed_object'
        if name in byname:
            return byname[name]
        g = {'name': name, 'tris': 0, 'mats': set(), 'faces': [], 'runs': [], 'fmats': []}
        groups.append(g); byname[name] = g
        return g
    with open(path, encoding='latin-1') as f:
        for line in f:
            if line.startswith('v '):
                t = line.split()
                verts.append((float(t[1]), float(t[2]), float(t[3])))
            elif line.startswith('f '):
                if cur is None:
                    cur = newgroup('')
                idx = []
                for tok in line.split()[1:]:
                    i = int(tok.split('/')[0])
                    idx.append(i - 1 if i > 0 else len(verts) + i)
                if len(idx) >= 3:
                    cur['tris'] += len(idx) - 2
                    cur['faces'].append(idx)
                    cur['runs'].append(run)
                    cur['fmats'].append(mat)
                    cur['mats'].add(mat)
            elif line.startswith('o ') or line.startswith('g ') or line.strip() in ('o', 'g'):
                cur = newgroup(line[1:].strip())
                run += 1
            elif line.startswith('usemtl'):
                mat = line[6:].strip()
                run += 1
    return [g for g in groups if g['tris'] > 0], verts

def canonical(verts, up, size):
    """apply up conversion ('y': (x,y,z)->(x,-z,y)) then scale the bbox to size (metres),
    translate so the bbox min is at the origin (only for ordering/inspection)."""
    if up == 'y':
        vs = [(x, -z, y) for (x, y, z) in verts]
    else:
        vs = list(verts)
    lo = [min(v[k] for v in vs) for k in range(3)]
    hi = [max(v[k] for v in vs) for k in range(3)]
    sc = [size[k] / (hi[k] - lo[k]) if hi[k] > lo[k] else 1.0 for k in range(3)]
    return [tuple((v[k] - lo[k]) * sc[k] for k in range(3)) for v in vs]

def bbox(verts, faces):
    lo = [1e30]*3; hi = [-1e30]*3
    for fc in faces:
        for i in fc:
            v = verts[i]
            for k in range(3):
                if v[k] < lo[k]: lo[k] = v[k]
                if v[k] > hi[k]: hi[k] = v[k]
    return lo, hi

def components_of_group(g, faces=None):
    """connected components of a group as the importer finds them (vertices shared within a
    run) -> list of lists of face indices, in the order of their first face"""
    idx = range(len(g['faces'])) if faces is None else faces
    parent = {}
    def find(x):
        while parent.setdefault(x, x) != x:
            parent[x] = parent[parent[x]]; x = parent[x]
        return x
    for k in idx:
        fc, r = g['faces'][k], g['runs'][k]
        root = find((r, fc[0]))
        for i in fc[1:]:
            ri = find((r, i))
            if ri != root: parent[ri] = root
    comps, order = {}, []
    for k in idx:
        key = find((g['runs'][k], g['faces'][k][0]))
        if key not in comps:
            comps[key] = []; order.append(key)
        comps[key].append(k)
    return [comps[key] for key in order]

def components(faces):
    """connected components of faces by shared vertex index -> list of face lists"""
    parent = {}
    def find(x):
        while parent.setdefault(x, x) != x:
            parent[x] = parent[parent[x]]; x = parent[x]
        return x
    for fc in faces:
        r = find(fc[0])
        for i in fc[1:]:
            ri = find(i)
            if ri != r: parent[ri] = r
    comps = {}
    for fc in faces:
        comps.setdefault(find(fc[0]), []).append(fc)
    return list(comps.values())
