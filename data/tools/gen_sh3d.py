#!/usr/bin/env python3
"""Generate data/annotations/sweethome3d/<library>/<model>.fame.json sidecars from the
decision table in sh3d_table.py. Group references may be unique prefixes of the OBJ group
name (resolved here to the exact name); split pieces are '<group>.<k>', '<group>.<material>'
or '<group>.<piece>' with <group> given exactly or by prefix.

Splits with targets ('into') are checked here the way the importer applies them (the same
components, the same normalised frame): every component or triangle must find a target,
every target must get something, and no centre may sit within 1e-5 of a box face (where f32
and f64 could disagree).

usage: gen_sh3d.py SH3F_DIR [OUT_DIR] [--only NAME ...] [--show]
  (SH3F_DIR holds the extracted .sh3f ZIPs, one folder per library, e.g. /tmp/sh3f/Scopia/...;
  --show prints every piece of every split)
"""
import json, os, sys
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sh3d_obj import read_catalog, model_path, parse_obj, components_of_group
from semantic import sem
from sh3d_table import *
from sh3d_wave2 import WAVE2

TABLE.update(WAVE2)

# Shapes with more source triangles than this are decimated to about DECIMATE_TO at import
# (vertex clustering), to keep the library under about 60 MB.
DECIMATE_OVER = 20000
DECIMATE_TO = 12000


def resolve(ref, names, splits):
    """ref -> exact reference string (group, or a piece of a split group)"""
    if ref in names:
        return ref
    for g in splits:
        if ref.startswith(g + '.'):
            return ref
    cands = [n for n in names if n.startswith(ref)]
    if len(cands) == 1:
        return cands[0]
    # a piece by prefix: '<prefix>.<suffix>' where <prefix> is a prefix of the piece's group
    for g in splits:
        for cut in range(len(ref)):
            if ref[cut] == '.' and ref[:cut] and g.startswith(ref[:cut]):
                return g + ref[cut:]
    for cut in sorted((k for k in range(len(ref)) if ref[k] == '.'), reverse=True):
        prefix, suffix = ref[:cut], ref[cut:]
        cands = [n for n in names if n.endswith(suffix) and n[:len(n) - len(suffix)].startswith(prefix)]
        if len(cands) == 1:
            return cands[0]
    raise KeyError('cannot resolve %r among %s' % (ref, names))


def orientation(entry):
    """(x, y, z) of the file -> the canonical orientation (modelRotation, then Y up)."""
    rot = [float(x) for x in entry['modelRotation'].split()] if 'modelRotation' in entry else None
    def orient(v):
        if rot:
            v = (rot[0] * v[0] + rot[1] * v[1] + rot[2] * v[2], rot[3] * v[0] + rot[4] * v[1] + rot[5] * v[2],
                 rot[6] * v[0] + rot[7] * v[1] + rot[8] * v[2])
        return (v[0], -v[2], v[1])
    return rot, orient


class Piece:
    """A group, or a piece of a split: faces of one OBJ group (indices into it)."""
    def __init__(self, name, group, faces):
        self.name, self.group, self.faces = name, group, faces

    n_tris = None  # set by a split by faces, whose pieces may share a polygon

    def tris(self):
        if self.n_tris is not None:
            return self.n_tris
        return sum(len(self.group['faces'][k]) - 2 for k in self.faces)


def split_pieces(piece, by, into, verts, frame, show):
    """The pieces of a split of `piece`, as the importer makes them."""
    g = piece.group
    lo, ext = frame
    def norm(p):
        return [(p[a] - lo[a]) / ext[a] if ext[a] > 0 else 0.5 for a in range(3)]
    def near_face(c, boxes):
        for b in boxes:
            if b is None:
                continue
            for a in range(3):
                for edge in (b[0][a], b[1][a]):
                    if abs(c[a] - edge) < 1e-5:
                        return True
        return False
    if by == 'material':
        order, out = [], {}
        for k in piece.faces:
            m = g['fmats'][k]
            if m not in out:
                order.append(m); out[m] = []
            out[m].append(k)
        return [Piece('%s.%s' % (piece.name, m if m is not None else 'none'), g, out[m]) for m in order]
    if by == 'components' and not into:
        comps = components_of_group(g, piece.faces)
        def key(c):
            pts = [verts[i] for k in c for i in g['faces'][k]]
            return (min(p[0] for p in pts), min(p[1] for p in pts), min(p[2] for p in pts))
        comps.sort(key=key)
        return [Piece('%s.%d' % (piece.name, k), g, c) for k, c in enumerate(comps)]
    names = []
    for t in into:
        if t[0] not in names:
            names.append(t[0])
    out = {n: [] for n in names}
    def target(c, e):
        for t in into:
            cb, eb = t[1], t[2] if len(t) > 2 else None
            inside = lambda b, p: b is None or all(b[0][a] <= p[a] <= b[1][a] for a in range(3))
            if inside(cb, c) and inside(eb, e):
                return t[0]
        raise ValueError('%s: a %s centred at %s matches no target' % (piece.name, by, c))
    boxes = [t[1] for t in into]
    if by == 'faces':
        # The importer splits triangles (fans of each polygon); a polygon's triangles may
        # part ways, so count them one by one.
        for k in piece.faces:
            f = g['faces'][k]
            for j in range(1, len(f) - 1):
                tri = [verts[f[0]], verts[f[j]], verts[f[j + 1]]]
                c = norm([sum(p[a] for p in tri) / 3 for a in range(3)])
                if near_face(c, boxes):
                    print('  warning: %s: a triangle centroid %s lies on a box face' % (piece.name, c))
                out[target(c, [0, 0, 0])].append((k, j))
        pieces = []
        for n in names:
            p = Piece('%s.%s' % (piece.name, n), g, sorted({k for k, _ in out[n]}))
            p.n_tris = len(out[n])
            pieces.append(p)
    else:
        for comp in components_of_group(g, piece.faces):
            pts = [verts[i] for k in comp for i in g['faces'][k]]
            l = [min(p[a] for p in pts) for a in range(3)]
            h = [max(p[a] for p in pts) for a in range(3)]
            c = norm([(l[a] + h[a]) / 2 for a in range(3)])
            e = [(h[a] - l[a]) / ext[a] if ext[a] > 0 else 0 for a in range(3)]
            if near_face(c, boxes) or near_face(e, [t[2] for t in into if len(t) > 2]):
                print('  warning: %s: a component centre %s lies on a box face' % (piece.name, c))
            out[target(c, e)].extend(comp)
        pieces = [Piece('%s.%s' % (piece.name, n), g, sorted(out[n])) for n in names]
    for p in pieces:
        if not p.faces:
            raise ValueError('%s: nothing goes to %r' % (piece.name, p.name))
        if show:
            n = getattr(p, 'n_tris', None) or p.tris()
            idx = [i for k in p.faces for i in g['faces'][k]]
            l = norm([min(verts[i][a] for i in idx) for a in range(3)])
            h = norm([max(verts[i][a] for i in idx) for a in range(3)])
            print('    %-40s %6d tris  lo=(%.2f %.2f %.2f) hi=(%.2f %.2f %.2f)' % (p.name, n, *l, *h))
    return pieces


def build(root, lib, cid, show=False):
    cat, name, parts, extra = TABLE[(lib, cid)]
    catalog = read_catalog(os.path.join(root, lib))
    e = catalog[cid]
    path = model_path(e)
    groups, raw = parse_obj(os.path.join(root, lib, path))
    rot, orient = orientation(e)
    verts = [orient(v) for v in raw]
    used = {i for g in groups for f in g['faces'] for i in f}
    lo = [min(verts[i][a] for i in used) for a in range(3)]
    hi = [max(verts[i][a] for i in used) for a in range(3)]
    frame = (lo, [hi[a] - lo[a] for a in range(3)])
    pieces = {g['name']: Piece(g['name'], g, list(range(len(g['faces'])))) for g in groups}
    order = [g['name'] for g in groups]
    split = []
    for rule in extra.get('split', []):
        g, by = rule[0], rule[1]
        into = rule[2] if len(rule) > 2 else []
        exact = g if g in pieces else resolve(g, list(pieces), [])
        new = split_pieces(pieces[exact], by, into, verts, frame, show)
        at = order.index(exact)
        order[at:at + 1] = [p.name for p in new]
        del pieces[exact]
        for p in new:
            assert p.name not in pieces, (name, p.name)
            pieces[p.name] = p
        s = {'group': exact, 'by': by}
        if into:
            s['into'] = []
            for t in into:
                d = {'name': t[0]}
                if t[1] is not None:
                    d['center'] = t[1]
                if len(t) > 2 and t[2] is not None:
                    d['extent'] = t[2]
                s['into'].append(d)
        split.append(s)
    drop = [r[1:] if r.startswith('=') else (r if r in pieces else resolve(r, list(pieces), [])) for r in extra.get('drop', [])]
    def norm_box(piece):
        idx = [i for k in piece.faces for i in piece.group['faces'][k]]
        l = [min(verts[i][a] for i in idx) for a in range(3)]
        h = [max(verts[i][a] for i in idx) for a in range(3)]
        c = [((l[a] + h[a]) / 2 - lo[a]) / frame[1][a] if frame[1][a] > 0 else 0.5 for a in range(3)]
        e = [(h[a] - l[a]) / frame[1][a] if frame[1][a] > 0 else 0 for a in range(3)]
        return c, e
    def inside(b, p):
        return b is None or all(b[0][a] <= p[a] <= b[1][a] for a in range(3))
    out_parts, seen = [], set()
    for part in parts:
        pn, refs, lab = part[:3]
        expanded = []
        for r in refs:
            if isinstance(r, Sel):
                hits = [n for n in order if n not in seen and n not in drop and n not in expanded
                        and (r.name is None or r.name in n)
                        and inside(r.center, norm_box(pieces[n])[0]) and inside(r.extent, norm_box(pieces[n])[1])]
                expanded.extend(hits)
            else:
                expanded.append(r)
        if not expanded and refs and all(isinstance(r, Sel) and r.optional for r in refs):
            continue
        assert expanded, (name, pn, 'the selectors of this part match nothing')
        rs = []
        for r in expanded:
            x = r[1:] if r.startswith('=') else (r if r in pieces else resolve(r, list(pieces), []))
            assert x in pieces, (name, r, x)
            assert x not in seen, (name, 'used twice', x)
            seen.add(x)
            rs.append(x)
        d = {'name': pn, 'groups': rs}
        if lab is not None:
            d['label'] = lab
        d['semantic'] = sem(pn, cat, part[3] if len(part) > 3 else None)
        out_parts.append(d)
    left = [p for p in order if p not in seen and p not in drop]
    assert not left, (name, 'groups in no part', left)
    size = [round(float(e['width']) / 100, 5), round(float(e['depth']) / 100, 5), round(float(e['height']) / 100, 5)]
    sc = {'format': 'fame-sidecar/1', 'name': name, 'categories': [cat]}
    if rot:
        sc['rotation'] = rot
    sc['up'] = 'y'
    sc['size'] = size
    if split:
        sc['split'] = split
    sc['parts'] = out_parts
    if drop:
        sc['drop'] = drop
    if extra.get('symmetry'):
        sc['symmetry'] = extra['symmetry']
    tris = sum(pieces[p].tris() for p in order if p not in drop)
    max_triangles = extra.get('max_triangles', DECIMATE_TO if tris > DECIMATE_OVER else None)
    if max_triangles:
        sc['max_triangles'] = max_triangles
    meta = {'source': 'sweethome3d', 'library': lib, 'path': path, 'category': cat,
            'name': '%s_%s' % (cat, name), 'licence': LICENCE[lib], 'creator': e.get('creator', ''),
            'catalog_name': e.get('name', ''), 'catalog_id': cid, 'triangles': tris, 'parts': len(out_parts),
            'note': extra.get('note', '')}
    if max_triangles:
        meta['max_triangles'] = max_triangles
    return sc, meta


def main():
    args = sys.argv[1:]
    show = '--show' in args
    args = [a for a in args if a != '--show']
    only = []
    if '--only' in args:
        i = args.index('--only')
        only, args = args[i + 1:], args[:i]
    root = args[0]
    outdir = args[1] if len(args) > 1 else 'data/annotations/sweethome3d'
    metas = []
    names = set()
    for (lib, cid) in sorted(TABLE):
        cat, name = TABLE[(lib, cid)][:2]
        full = '%s_%s' % (cat, name)
        assert full not in names, full
        names.add(full)
        if only and full not in only:
            continue
        if show:
            print(full)
        try:
            sc, meta = build(root, lib, cid, show)
        except Exception as e:
            raise SystemExit('%s (%s #%d): %s: %s' % (full, lib, cid, type(e).__name__, e))
        model = os.path.splitext(os.path.basename(meta['path']))[0]
        d = os.path.join(outdir, lib); os.makedirs(d, exist_ok=True)
        fn = os.path.join(d, model + '.fame.json')
        with open(fn, 'w') as f:
            json.dump(sc, f, indent=1); f.write('\n')
        meta['annotation'] = os.path.relpath(fn, os.path.join(outdir, '..', '..'))
        metas.append(meta)
        print(meta['name'], lib, meta['triangles'], meta['parts'])
    if not only:
        # Sidecars of models no longer in the table (skipped or renamed) are removed.
        written = {os.path.normpath(os.path.join(outdir, '..', '..', m['annotation'])) for m in metas}
        for lib in sorted(os.listdir(outdir)):
            for fn in sorted(os.listdir(os.path.join(outdir, lib))):
                path = os.path.normpath(os.path.join(outdir, lib, fn))
                if fn.endswith('.fame.json') and path not in written:
                    print('removing stale', path)
                    os.remove(path)
        with open(os.path.join(outdir, '..', 'sh3d_meta.json'), 'w') as f:
            json.dump({'models': metas, 'skipped': {'%s#%d' % k: v for k, v in sorted(SKIPPED.items())}}, f, indent=1)
            f.write('\n')


if __name__ == '__main__':
    main()
