#!/usr/bin/env python3
"""Build data/annotations/manifest.json from annotations/ikea_stats.json,
annotations/sh3d_meta.json and annotations/furniture_bench_meta.json (written by gen_ikea.py,
gen_sh3d.py and gen_furniture_bench.py). Run from data/."""
import json
ik = json.load(open('annotations/ikea_stats.json'))
sh = json.load(open('annotations/sh3d_meta.json'))
entries = []
for model, st in sorted(ik['models'].items()):
    entries.append({'source': 'ikea', 'library': 'ikea-furniture', 'path': model + '.xml',
                    'annotation': 'annotations/ikea/%s.json' % model, 'category': st['category'],
                    'name': st.get('name') or (model.lower() if model.startswith(st['category'] + '_') else '%s_%s' % (st['category'], model.lower())),
                    'licence': 'MIT', 'creator': 'CLVR lab @ USC (clvrai/furniture)', 'catalog_name': model,
                    'triangles': st['triangles'], 'parts': st['parts']})
fb = json.load(open('annotations/furniture_bench_meta.json'))
for m in sh['models'] + fb['models']:
    entries.append({k: m[k] for k in ('source', 'library', 'path', 'annotation', 'category', 'name', 'licence',
                                      'creator', 'catalog_name', 'triangles', 'parts')})
names = [e['name'] for e in entries]
assert len(names) == len(set(names)), 'duplicate library names'
json.dump(entries, open('annotations/manifest.json', 'w'), indent=1)
open('annotations/manifest.json', 'a').write('\n')
print(len(entries), 'entries')
