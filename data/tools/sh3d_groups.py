#!/usr/bin/env python3
"""Print groups of Sweet Home 3D models with canonical-frame boxes (analysis aid).
usage: sh3d_groups.py SH3F_DIR LIB CATALOG_ID [CATALOG_ID ...] [--split GROUP]"""
import sys, os
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sh3d_obj import *

def main():
    root, lib = sys.argv[1], sys.argv[2]
    args = sys.argv[3:]
    split = None
    if '--split' in args:
        i = args.index('--split'); split = args[i + 1]; args = args[:i] + args[i + 2:]
    cat = read_catalog(os.path.join(root, lib))
    for a in args:
        e = cat[int(a)]
        size = [float(e['width']) / 100, float(e['depth']) / 100, float(e['height']) / 100]
        groups, verts = parse_obj(os.path.join(root, lib, model_path(e)))
        cv = canonical(verts, 'y', size)
        print('== %s#%s %s size=%s tris=%d groups=%d' % (lib, a, model_path(e), size, sum(g['tris'] for g in groups), len(groups)))
        for g in groups:
            lo, hi = bbox(cv, g['faces'])
            print('  %-50s t=%6d lo=%s hi=%s mats=%s' % (g['name'][:50], g['tris'], ' '.join('%.2f' % x for x in lo), ' '.join('%.2f' % x for x in hi), ','.join(sorted(m or '-' for m in g['mats']))[:60]))
            if split and (g['name'] == split or split == '*'):
                comps = components(g['faces'])
                rows = []
                for c in comps:
                    l, h = bbox(cv, c)
                    rows.append((round(l[0], 6), round(l[1], 6), round(l[2], 6), h, sum(len(f) - 2 for f in c)))
                rows.sort(key=lambda r: (r[0], r[1], r[2]))
                for k, r in enumerate(rows):
                    print('     .%d t=%5d lo=%.2f %.2f %.2f hi=%s' % (k, r[4], r[0], r[1], r[2], ' '.join('%.2f' % x for x in r[3])))
                bym = {}
                for f in g['faces']:
                    pass

if __name__ == '__main__':
    main()
