#!/usr/bin/env python3
"""Check every FAME-rs library annotation against its source.

The Rust importer (`fame library build`) checks the geometry side (every group, split target
and part file); this script checks what it cannot: the manifest against the source catalogs
(sizes, rotations, creators, licences), names, vocabularies, populations and attribution.

usage: python3 tools/check_annotations.py [--ikea DIR] [--sh3d DIR] [--fb DIR] [--data DIR]
  --ikea  ikea-furniture folder (default ../shared/data/ikea-furniture, relative to the
          current directory or else to the repository root, the parent of data/)
  --sh3d  folder holding the extracted .sh3f libraries, one sub-folder per library
          (BlendSwap-CC-0/, Scopia/, BlendSwap-CC-BY/ each with PluginFurnitureCatalog.properties),
          or the extracted .deb root (usr/share/sweethome3d/furniture/*.sh3f are then read as ZIPs)
          (default /tmp/sh3d_deb, where `dpkg-deb -x sweethome3d-furniture_1.8-1_all.deb /tmp/sh3d_deb` puts it)
  --fb    the extracted furniture-bench wheel (default target/sources/furniture-bench, relative
          to the repository root)
  --data  the data/ folder (default: the parent of this script's folder)
Exit status 0 when everything passes; prints counts per category and source.
"""
import argparse, collections, io, json, os, re, sys, zipfile
import xml.etree.ElementTree as ET
here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, here)
from semantic import KNOWN as SEMANTIC  # the built-in semantic names (fame_geom::Semantic::KNOWN)

LABELS = {'sitting', 'leaning', 'holding', 'placement', 'storage', 'rolling', 'rocking', 'hanging', 'support', None}
CATEGORIES = {'chair', 'table', 'desk', 'shelf', 'bookcase', 'bench', 'tv_bench', 'cabinet', 'bed', 'box', 'stroller',
              'basket', 'handcart', 'bicycle', 'scooter', 'drying_rack', 'vase', 'crib', 'rocking_chair', 'stool',
              'sofa', 'wheelchair', 'hanger'}
SNAKE = re.compile(r'^[a-z][a-z0-9]*(_[a-z0-9]+)*$')
LICENCES = {'ikea': {'MIT'}, 'BlendSwap-CC-0': {'CC0-1.0'}, 'Scopia': {'CC-BY-3.0'}, 'BlendSwap-CC-BY': {'CC-BY-3.0'},
            'furniture-bench': {'MIT'}}
SIDE_KEYS = {'format', 'name', 'categories', 'rotation', 'up', 'size', 'max_triangles', 'split', 'parts', 'drop', 'symmetry'}
errors = []

def err(msg):
    errors.append(msg)

class Lib:
    """files of one Sweet Home 3D library, from a folder or a .sh3f ZIP"""
    def __init__(self, sh3d, lib):
        d = os.path.join(sh3d, lib)
        z = os.path.join(sh3d, 'usr/share/sweethome3d/furniture', lib + '.sh3f')
        self.dir = d if os.path.isdir(d) else None
        self.zip = zipfile.ZipFile(z) if self.dir is None and os.path.exists(z) else None
        if self.dir is None and self.zip is None:
            raise FileNotFoundError('library %s not found under %s' % (lib, sh3d))
    def exists(self, p):
        return os.path.exists(os.path.join(self.dir, p)) if self.dir else p in self.zip.namelist()
    def text(self, p):
        if self.dir:
            return open(os.path.join(self.dir, p), encoding='latin-1').read()
        return self.zip.read(p).decode('latin-1')

def catalog(lib):
    props = {}
    for line in lib.text('PluginFurnitureCatalog.properties').splitlines():
        m = re.match(r'([A-Za-z]+)#(\d+)=(.*)', line)
        if m:
            props.setdefault(int(m.group(2)), {})[m.group(1)] = m.group(3)
    return props

def obj_groups(text):
    """tobj-style groups: o/g start a group, usemtl does not; same names merge; empty groups vanish.
    -> {name: {'tris', 'mats', 'faces'}}, verts"""
    verts, groups, cur, mat = [], {}, None, None
    for line in text.splitlines():
        if line.startswith('v '):
            t = line.split(); verts.append((float(t[1]), float(t[2]), float(t[3])))
        elif line.startswith('o ') or line.startswith('g ') or line.strip() in ('o', 'g'):
            cur = line[1:].strip() or 'unnamed_object'
        elif line.startswith('usemtl'):
            mat = line[6:].strip()
        elif line.startswith('f '):
            name = cur or 'unnamed_object'
            idx = []
            for tok in line.split()[1:]:
                i = int(tok.split('/')[0]); idx.append(i - 1 if i > 0 else len(verts) + i)
            g = groups.setdefault(name, {'tris': 0, 'mats': set(), 'faces': []})
            g['tris'] += len(idx) - 2; g['mats'].add(mat); g['faces'].append(idx)
    return groups, verts

def n_components(faces):
    parent = {}
    def find(x):
        while parent.setdefault(x, x) != x:
            parent[x] = parent[parent[x]]; x = parent[x]
        return x
    for f in faces:
        r = find(f[0])
        for i in f[1:]:
            ri = find(i)
            if ri != r: parent[ri] = r
    return len({find(f[0]) for f in faces})

def check_symmetry(where, sym, names):
    if not isinstance(sym, list):
        err('%s: symmetry is not a list' % where); return
    for s in sym:
        if not isinstance(s, list) or len(s) < 2:
            err('%s: symmetry set %r needs at least two names' % (where, s)); continue
        for n in s:
            if n not in names:
                err('%s: symmetry name %r is not a part' % (where, n))
        if len(set(s)) != len(s):
            err('%s: symmetry set %r repeats a name' % (where, s))

def check_ikea(data, ikea, entry):
    where = entry['annotation']
    ann = json.load(open(os.path.join(data, where)))
    keys = {'model', 'categories', 'bodies', 'symmetry', 'scale', 'max_triangles', 'notes'}
    if set(ann) - keys:
        err('%s: unknown keys %s' % (where, set(ann) - keys))
    if not isinstance(ann.get('scale', 1), (int, float)) or not 0 < ann.get('scale', 1) < 100:
        err('%s: scale %r' % (where, ann.get('scale')))
    xml = os.path.join(ikea, 'objects', entry['path'])
    if not os.path.exists(xml):
        err('%s: source %s missing' % (where, xml)); return
    root = ET.parse(xml).getroot()
    bodies = [b.get('name') for b in root.find('worldbody').findall('body')]
    for m in root.iter('mesh'):
        if not os.path.exists(os.path.join(ikea, 'objects', m.get('file'))):
            err('%s: mesh %s missing' % (where, m.get('file')))
    if ann.get('model') + '.xml' != entry['path']:
        err('%s: model %r does not match path %r' % (where, ann.get('model'), entry['path']))
    if set(ann['bodies']) != set(bodies):
        err('%s: bodies differ from source: missing %s, unknown %s' % (where, sorted(set(bodies) - set(ann['bodies'])),
                                                                       sorted(set(ann['bodies']) - set(bodies))))
    names = [v['name'] for v in ann['bodies'].values()]
    for v in ann['bodies'].values():
        if not SNAKE.match(v['name']): err('%s: name %r is not snake_case' % (where, v['name']))
        if v.get('label') not in LABELS: err('%s: label %r not in vocabulary' % (where, v.get('label')))
        if v.get('semantic') not in SEMANTIC: err('%s: semantic name %r not in vocabulary' % (where, v.get('semantic')))
        if set(v) - {'name', 'label', 'semantic'}: err('%s: unknown body keys %s' % (where, set(v)))
    if len(names) != len(set(names)): err('%s: part names not unique' % where)
    check_symmetry(where, ann.get('symmetry', []), set(names))
    if entry['category'] not in ann['categories']: err('%s: manifest category not in categories' % where)
    if entry['parts'] != len(bodies): err('%s: manifest parts %d != %d bodies' % (where, entry['parts'], len(bodies)))

def sc_refs(sc):
    """every group name a sidecar's parts and drop list refer to"""
    return {g for p in sc['parts'] for g in p['groups']} | set(sc.get('drop', []))

def check_fb(data, fb, entry):
    where = entry['annotation']
    ann = json.load(open(os.path.join(data, where)))
    keys = {'format', 'name', 'categories', 'rotation', 'up', 'scale', 'max_triangles', 'parts', 'symmetry'}
    if set(ann) - keys: err('%s: unknown keys %s' % (where, set(ann) - keys))
    if ann.get('format') != 'fame-assembly/1': err('%s: bad format' % where)
    if entry['category'] not in ann.get('categories', []): err('%s: manifest category not in categories' % where)
    names = []
    for p in ann.get('parts', []):
        names.append(p.get('name'))
        if not SNAKE.match(p.get('name', '')): err('%s: part name %r not snake_case' % (where, p.get('name')))
        if p.get('label') not in LABELS: err('%s: label %r not in vocabulary' % (where, p.get('label')))
        if p.get('semantic') not in SEMANTIC: err('%s: semantic name %r not in vocabulary' % (where, p.get('semantic')))
        if fb is not None and not os.path.exists(os.path.join(fb, p.get('file', ''))):
            err('%s: part file %s missing in %s' % (where, p.get('file'), fb))
    if len(names) != len(set(names)): err('%s: part names not unique' % where)
    check_symmetry(where, ann.get('symmetry', []), set(names))
    if entry['parts'] != len(names): err('%s: manifest parts %d != %d' % (where, entry['parts'], len(names)))

def check_sh3d(data, libs, entry):
    where = entry['annotation']
    sc = json.load(open(os.path.join(data, where)))
    if set(sc) - SIDE_KEYS: err('%s: unknown keys %s' % (where, set(sc) - SIDE_KEYS))
    for k in ('format', 'name', 'categories', 'parts'):
        if k not in sc: err('%s: missing %s' % (where, k))
    if sc.get('format') != 'fame-sidecar/1': err('%s: bad format' % where)
    if sc.get('up') not in (None, 'y', 'z'): err('%s: bad up' % where)
    lib = libs[entry['library']]
    if not lib.exists(entry['path']):
        err('%s: %s not in %s' % (where, entry['path'], entry['library'])); return
    cat = catalog(lib)
    e = [v for v in cat.values() if v.get('model', '').lstrip('/') == entry['path']]
    if len(e) != 1:
        err('%s: %d catalog entries for %s' % (where, len(e), entry['path'])); return
    e = e[0]
    rot = [float(x) for x in e['modelRotation'].split()] if 'modelRotation' in e else None
    if rot != sc.get('rotation'):
        err('%s: rotation %s != catalog modelRotation %s' % (where, sc.get('rotation'), rot))
    want = [float(e['width']) / 100, float(e['depth']) / 100, float(e['height']) / 100]
    if 'size' in sc and any(abs(a - b) > 1e-4 for a, b in zip(sc['size'], want)):
        err('%s: size %s != catalog %s' % (where, sc['size'], want))
    if e.get('creator', '') != entry['creator']: err('%s: creator %r != catalog %r' % (where, entry['creator'], e.get('creator')))
    if e.get('name', '') != entry['catalog_name']: err('%s: catalog_name mismatch' % where)
    groups, verts = obj_groups(lib.text(entry['path']))
    avail = set(groups)
    for s in sc.get('split', []):
        if set(s) - {'group', 'by', 'into'}: err('%s: unknown split keys' % where)
        g = s['group']
        # A piece of an earlier split may be split again; the importer checks the pieces.
        if g not in avail: err('%s: split group %r not in OBJ (after splits)' % (where, g)); continue
        avail.discard(g)
        if s.get('into'):
            avail |= {'%s.%s' % (g, t['name']) for t in s['into']}
        elif s['by'] == 'material' and g in groups:
            avail |= {'%s.%s' % (g, m or 'none') for m in groups[g]['mats']}
        elif s['by'] == 'components' and g in groups:
            avail |= {'%s.%d' % (g, k) for k in range(n_components(groups[g]['faces']))}
        elif s['by'] == 'components':
            avail |= {n for n in sc_refs(sc) if n.startswith(g + '.')}
        else:
            err('%s: split by %r' % (where, s['by']))
    used = []
    names = []
    for p in sc['parts']:
        if set(p) - {'name', 'groups', 'label', 'semantic'}: err('%s: unknown part keys %s' % (where, set(p)))
        if p.get('semantic') not in SEMANTIC: err('%s: semantic name %r not in vocabulary' % (where, p.get('semantic')))
        names.append(p['name'])
        if not SNAKE.match(p['name']): err('%s: part name %r not snake_case' % (where, p['name']))
        if p.get('label') not in LABELS: err('%s: label %r not in vocabulary' % (where, p.get('label')))
        for g in p['groups']:
            if g not in avail: err('%s: group %r not in OBJ (after splits)' % (where, g))
            used.append(g)
    for g in sc.get('drop', []):
        if g not in avail: err('%s: dropped group %r not in OBJ' % (where, g))
        used.append(g)
    if len(used) != len(set(used)): err('%s: a group is used twice: %s' % (where, [g for g in used if used.count(g) > 1]))
    left = {g for g in avail - set(used) if not (g in groups and groups[g]['tris'] == 0)}
    for g in left:
        if not SNAKE.match(g): err('%s: group %r is left unassigned and its name is not snake_case' % (where, g))
    if len(names) + len(left) > 40: err('%s: more than 40 parts' % where)
    if len(names) != len(set(names)): err('%s: part names not unique' % where)
    check_symmetry(where, sc.get('symmetry', []), set(names) | left)
    if entry['category'] not in sc['categories']: err('%s: manifest category not in categories' % where)
    if entry['parts'] != len(names) + len(left): err('%s: manifest parts mismatch' % where)
    if not sc.get('drop'):
        tris = sum(groups[g]['tris'] for g in groups)
        if tris != entry['triangles']: err('%s: manifest triangles %d != %d' % (where, entry['triangles'], tris))

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--ikea', default='../shared/data/ikea-furniture')
    ap.add_argument('--sh3d', default='/tmp/sh3d_deb')
    ap.add_argument('--fb', default='target/sources/furniture-bench')
    ap.add_argument('--data', default=os.path.dirname(here))
    a = ap.parse_args()
    data = a.data
    if not os.path.isabs(a.fb) and not os.path.isdir(a.fb):
        a.fb = os.path.join(os.path.dirname(os.path.abspath(data)), a.fb)
    fb = a.fb if os.path.isdir(a.fb) else None
    if fb is None:
        print('furniture-bench not found at %s: its part files are not checked' % a.fb)
    if not os.path.isabs(a.ikea) and not os.path.isdir(a.ikea):
        # relative to the repository root (the parent of data/)
        a.ikea = os.path.join(os.path.dirname(os.path.abspath(data)), a.ikea)
    man = json.load(open(os.path.join(data, 'annotations/manifest.json')))
    libs = {}
    names = set()
    counts = collections.Counter()
    for entry in man:
        keys = {'source', 'library', 'path', 'annotation', 'category', 'name', 'licence', 'creator', 'catalog_name', 'triangles', 'parts'}
        if set(entry) != keys: err('manifest entry %s: keys %s' % (entry.get('name'), set(entry) ^ keys))
        if entry['name'] in names: err('duplicate library name %s' % entry['name'])
        names.add(entry['name'])
        if not SNAKE.match(entry['name']) or not entry['name'].startswith(entry['category'] + '_'):
            err('library name %r must be <category>_<name>, snake_case' % entry['name'])
        if entry['category'] not in CATEGORIES: err('%s: category %r unknown' % (entry['name'], entry['category']))
        if not os.path.exists(os.path.join(data, entry['annotation'])):
            err('%s: annotation file missing' % entry['name']); continue
        if entry['library'] == 'KatorLegaz' or 'katorlegaz' in entry['path'].lower():
            err('%s: KatorLegaz must not be used' % entry['name'])
        if entry['source'] == 'ikea':
            if entry['licence'] not in LICENCES['ikea']: err('%s: licence' % entry['name'])
            check_ikea(data, a.ikea, entry)
        elif entry['source'] == 'furniture-bench':
            if entry['licence'] not in LICENCES['furniture-bench']: err('%s: licence' % entry['name'])
            check_fb(data, fb, entry)
        else:
            if entry['licence'] not in LICENCES.get(entry['library'], ()): err('%s: licence' % entry['name'])
            if entry['library'] not in libs:
                libs[entry['library']] = Lib(a.sh3d, entry['library'])
            check_sh3d(data, libs, entry)
        counts[(entry['category'], entry['source'])] += 1
    # populations
    popdir = os.path.join(data, 'populations')
    for fn in sorted(os.listdir(popdir)) if os.path.isdir(popdir) else []:
        pop = json.load(open(os.path.join(popdir, fn)))
        if set(pop) != {'name', 'description', 'shapes'}: err('population %s: keys' % fn)
        for s in pop['shapes']:
            if s not in names: err('population %s: unknown shape %s' % (fn, s))
    # attribution: every CC-BY model listed
    att = open(os.path.join(data, 'LICENSES/ATTRIBUTION.md')).read() if os.path.exists(os.path.join(data, 'LICENSES/ATTRIBUTION.md')) else ''
    for entry in man:
        if entry['licence'] == 'CC-BY-3.0' and entry['name'] not in att:
            err('ATTRIBUTION.md does not list %s' % entry['name'])
    cats = sorted({c for c, _ in counts})
    sources = ['ikea', 'sweethome3d', 'furniture-bench']
    print('%-14s %5s %12s %16s %6s' % ('category', *sources, 'total'))
    for c in cats:
        row = [counts[(c, src)] for src in sources]
        print('%-14s %5d %12d %16d %6d%s' % (c, *row, sum(row), '' if sum(row) >= 6 else '   (< 6)'))
    row = [sum(v for (c, src), v in counts.items() if src == s2) for s2 in sources]
    print('%-14s %5d %12d %16d %6d' % ('all', *row, sum(counts.values())))
    for e in errors:
        print('ERROR:', e)
    print('%d passed, %d failed' % (len(man) - len({e.split(':')[0] for e in errors}), len(errors)))
    sys.exit(1 if errors else 0)

if __name__ == '__main__':
    main()
