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

# data/LICENSES/ATTRIBUTION.md: every CC-BY shape with its creator and library.
HEADER = """# Attribution (CC-BY 3.0 models)

These shapes are adapted (re-oriented, rescaled, split into labelled parts, dense meshes decimated) from the Sweet Home 3D furniture
libraries shipped in the Debian package `sweethome3d-furniture` 1.8-1, under the Creative Commons Attribution 3.0 licence
(http://creativecommons.org/licenses/by/3.0/; texts: `CC-BY-3.0-Scopia.txt`, `CC-BY-3.0-BlendSwap-CC-BY.txt`).

Scopia library: attribution to Emmanuel PUYBARET / eTeks <info@eteks.com> and Scopia Visual Interfaces Systems, s.l. (http://www.scopia.es),
(C) 2014-2020, as required by its LICENSE.TXT. BlendSwap-CC-BY library: attribution to each model's creator (Blend Swap user) as listed below,
with the eTeks adaptation where the catalog says so.

Written by `data/tools/gen_manifest.py` from `../annotations/manifest.json`.

| library shape | catalog name | creator | library | path in the .sh3f |
| --- | --- | --- | --- | --- |
"""
SCOPIA = 'Scopia (Emmanuel PUYBARET / eTeks and Scopia Visual Interfaces Systems, s.l.)'
rows = []
for e in entries:
    if e['licence'] != 'CC-BY-3.0':
        continue
    creator = SCOPIA if e['library'] == 'Scopia' else e['creator']
    rows.append('| `%s` | %s | %s | %s | `%s` |' % (e['name'], e['catalog_name'], creator, e['library'], e['path']))
with open('LICENSES/ATTRIBUTION.md', 'w') as f:
    f.write(HEADER + '\n'.join(rows) + '\n')
print(len(rows), 'CC-BY shapes credited')
