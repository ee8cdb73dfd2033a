#!/usr/bin/env python3
"""Writes the bad-input corpus next to this script (stdlib only).

Run from anywhere: python3 make.py. The corpus is committed; this script documents how each
file was made and regenerates them. GLB variants start from a small valid canonical GLB
(`base.glb`, the box stool written by fame-cli's tests) that this script builds by hand.
"""
import json, os, struct

here = os.path.dirname(os.path.abspath(__file__))

def write(name, data):
    mode = 'wb' if isinstance(data, bytes) else 'w'
    with open(os.path.join(here, name), mode) as f:
        f.write(data)

CUBE_V = [(x, y, z) for z in (0, 1) for y in (0, 1) for x in (0, 1)]
CUBE_F = [(1, 3, 4, 2), (5, 6, 8, 7), (1, 2, 6, 5), (3, 7, 8, 4), (1, 5, 7, 3), (2, 4, 8, 6)]

def cube_obj(name='box', offset=0, flip=False, shift=(0, 0, 0)):
    lines = [f'o {name}']
    for v in CUBE_V:
        lines.append('v %g %g %g' % tuple(a + b for a, b in zip(v, shift)))
    for f in CUBE_F:
        f = tuple(reversed(f)) if flip else f
        lines.append('f ' + ' '.join(str(i + offset) for i in f))
    return '\n'.join(lines) + '\n'

def sidecar(**kw):
    return json.dumps(dict({'format': 'fame-sidecar/1'}, **kw))

# OBJ
write('nan-vertex.obj', 'o a\nv nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n')
write('inf-vertex.obj', 'o a\nv inf 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n')
write('bad-face-index.obj', 'o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99\n')
write('no-faces.obj', 'o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\n')
write('binary-garbage.obj', bytes(range(256)) * 4)
write('zero-area.obj', cube_obj('box') + 'o flat\nv 0 0 2\nv 1 0 2\nv 2 0 2\nf 9 10 11\n')
write('inside-out.obj', cube_obj('box', flip=True))
write('non-manifold.obj', 'o fan\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 2 5\n')
write('not-upright.obj', cube_obj('box', shift=(5, 7, -3)))
write('duplicate-part-names.obj', cube_obj('a') + cube_obj('b', 8, shift=(0, 0, 1)))
write('duplicate-part-names.fame.json', sidecar(parts=[{'name': 'x', 'groups': ['a']}, {'name': 'x', 'groups': ['b']}]))
write('contact-missing-part.obj', cube_obj('a') + cube_obj('b', 8, shift=(0, 0, 1)))
write('contact-missing-part.fame.json', sidecar(contacts=[{'parts': ['a', 'ghost'], 'position': [0, 0, 1]}]))
write('near-miss-label.obj', cube_obj('seat'))
write('near-miss-label.fame.json', sidecar(parts=[{'name': 'seat', 'groups': ['seat'], 'label': 'sittng'}]))
write('unknown-sidecar-field.obj', cube_obj('seat'))
write('unknown-sidecar-field.fame.json', sidecar(colour='red'))
write('sidecar-not-json.obj', cube_obj('seat'))
write('sidecar-not-json.fame.json', '{"format": "fame-sidecar/1", "parts": [')
write('missing-group.obj', cube_obj('seat'))
write('missing-group.fame.json', sidecar(parts=[{'name': 'leg', 'groups': ['Leg.001']}]))
write('bad-up-axis.obj', cube_obj('seat'))
write('bad-up-axis.fame.json', sidecar(up='x'))
write('negative-size.obj', cube_obj('seat'))
write('negative-size.fame.json', sidecar(size=[1, -2, 1]))
write('truncated.obj', cube_obj('box')[:-9])
write('empty-part.obj', cube_obj('seat'))
write('empty-part.fame.json', sidecar(parts=[{'name': 'seat', 'groups': ['seat']}, {'name': 'back', 'groups': []}]))
write('empty-group.obj', 'o nothing\nv 5 5 5\n' + cube_obj('box', offset=1))
write('all-dropped.obj', cube_obj('seat'))
write('all-dropped.fame.json', sidecar(drop=['seat']))

# STL via MJCF
def stl_binary(triangles, claimed=None):
    n = len(triangles) if claimed is None else claimed
    out = b'\0' * 80 + struct.pack('<I', n)
    for t in triangles:
        out += struct.pack('<12fH', 0, 0, 0, *[c for v in t for c in v], 0)
    return out

TRI = [((0, 0, 0), (1, 0, 0), (0, 1, 0))]
os.makedirs(os.path.join(here, 'mjcf'), exist_ok=True)
write('mjcf/huge-claim.stl', stl_binary(TRI, claimed=10_000_000))
write('mjcf/truncated.stl', stl_binary(TRI * 4)[:150])
write('mjcf/nan.stl', stl_binary([((0, 0, 0), (float('nan'), 0, 0), (0, 1, 0))]))

def mjcf(mesh_file, quat='1 0 0 0'):
    return f'''<mujoco model="m"><asset><mesh file="{mesh_file}" name="p0" scale="1 1 1"/></asset>
<worldbody><body name="0_part0" pos="0 0 0" quat="{quat}"><geom type="mesh" mesh="p0"/></body></worldbody></mujoco>
'''
write('stl-ten-million-triangles.xml', mjcf('mjcf/huge-claim.stl'))
write('stl-truncated.xml', mjcf('mjcf/truncated.stl'))
write('mjcf-missing-mesh.xml', mjcf('mjcf/nowhere.stl'))
write('stl-nan-vertex.xml', mjcf('mjcf/nan.stl'))
write('mjcf-bad-quat.xml', mjcf('mjcf/truncated.stl', quat='one 0 0 0'))
write('mjcf-not-xml.xml', '<mujoco><worldbody><body name="a"></worldbody>')

# OFF + seg
write('off-bad-header.off', 'NOPE\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n')
write('off-short.off', 'OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n')
write('off-huge-claim.off', 'OFF\n999999999 999999999 0\n0 0 0\n')
write('off-seg-count.off', 'OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n')
write('off-seg-count.seg', '1\n2\n')
write('off-seg-text.off', 'OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n')
write('off-seg-text.seg', 'seat\n')
write('off-nan-vertex.off', 'OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n')
write('off-inf-vertex.off', 'OFF\n3 1 0\n0 0 0\n1e39 0 0\n0 1 0\n3 0 1 2\n')

# GLB variants of a hand-made canonical GLB (one triangle part with FAME extras).
def glb(doc, bin_chunk):
    js = json.dumps(doc).encode()
    js += b' ' * (-len(js) % 4)
    bin_chunk += b'\0' * (-len(bin_chunk) % 4)
    body = struct.pack('<II', len(js), 0x4E4F534A) + js + struct.pack('<II', len(bin_chunk), 0x004E4942) + bin_chunk
    return struct.pack('<III', 0x46546C67, 2, 12 + len(body)) + body

def fame_doc(label='sitting', contacts=None, positions=None, buffer_length=None, index_count=3):
    positions = positions or [0, 0, 0, 1, 0, 0, 0, 1, 0]
    pos = struct.pack('<9f', *positions)
    idx = struct.pack('<3I', 0, 1, 2)
    bin_chunk = pos + idx
    finite = [p for p in positions if p == p and abs(p) != float('inf')]
    doc = {
        'asset': {'version': '2.0'},
        'scene': 0,
        'scenes': [{'nodes': [0], 'extras': {'fame': {'format': 'fame-glb/1', 'name': 'tri', 'categories': ['chair'],
                    'contacts': contacts or [], 'symmetry': []}}}],
        'nodes': [{'name': 'fame_root', 'children': [1]},
                  {'name': 'seat', 'mesh': 0, 'extras': {'fame': {'id': 0, 'label': label, 'origin': None, 'samples': None}}}],
        'meshes': [{'primitives': [{'attributes': {'POSITION': 0}, 'indices': 1}]}],
        'accessors': [
            {'bufferView': 0, 'componentType': 5126, 'count': 3, 'type': 'VEC3', 'min': [0, 0, 0], 'max': [1, 1, 0]},
            {'bufferView': 1, 'componentType': 5125, 'count': index_count, 'type': 'SCALAR'}],
        'bufferViews': [{'buffer': 0, 'byteOffset': 0, 'byteLength': 36}, {'buffer': 0, 'byteOffset': 36, 'byteLength': 12}],
        'buffers': [{'byteLength': buffer_length or len(bin_chunk)}],
    }
    return doc, bin_chunk

doc, b = fame_doc()
write('glb-ok-single-triangle.glb', glb(doc, b))
write('glb-truncated.glb', glb(doc, b)[:100])
write('glb-empty.glb', b'')
write('glb-not-a-glb.glb', 'this is not a binary glTF file\n')
doc, b = fame_doc(buffer_length=2 * 1024 ** 3)
write('glb-2gb-buffer.glb', glb(doc, b))
doc, b = fame_doc(label='rollin')
write('glb-near-miss-label.glb', glb(doc, b))
doc, b = fame_doc(contacts=[{'position': [0, 0, 0], 'parts': [0, 99]}])
write('glb-contact-missing-part.glb', glb(doc, b))
doc, b = fame_doc(positions=[0, 0, 0, float('nan'), 0, 0, 0, 1, 0])
write('glb-nan-vertex.glb', glb(doc, b))
write('glb-bad-json.glb', struct.pack('<III', 0x46546C67, 2, 12 + 8 + 8) + struct.pack('<II', 8, 0x4E4F534A) + b'{"a": [ ')
doc, b = fame_doc(index_count=30_000_000)
doc['bufferViews'][1]['byteLength'] = 120_000_000
write('glb-ten-million-triangles.glb', glb(doc, b))
doc, b = fame_doc(index_count=0)
doc['bufferViews'][1]['byteLength'] = 0
write('glb-empty-part.glb', glb(doc, b))
doc, b = fame_doc()
doc['nodes'][0]['children'] = [1, 2]
doc['nodes'].append({'name': 'seat', 'mesh': 0, 'extras': {'fame': {'id': 1, 'label': 'sitting', 'origin': None, 'samples': None}}})
write('glb-duplicate-part-names.glb', glb(doc, b))
write('unknown-extension.xyz', 'o a\n')

# Knowledge bases (given to `fame evolve --model`).
def kb(unary, predictor=None, fmt='fame-kb/2'):
    scale = {'weights': [1 / 18] * 18, 'in_scores': [0.1, 0.2], 'out_scores': [0.0], 'calibration': [0.0, 0.0]}
    model = {'category': 'chair', 'patch_labels': ['sitting'], 'training_names': ['a', 'b'],
             'training': [{'unary': unary, 'binary': [None]}, {'unary': [None], 'binary': [None]}],
             'k': 5, 'normalisation': 'Paper', 'labelled': scale, 'predicted': None,
             'predictor': predictor if predictor is not None else {'patches': 1, 'net': None}}
    doc = {'models': [model]}
    if fmt is not None:
        doc = {'format': fmt, 'models': [model]}
    return json.dumps(doc)
write('kb-short-histogram.kb.json', kb([[0.1, 0.2, 0.3]]))
write('kb-missing-patch.kb.json', kb([]))
write('kb-truncated.kb.json', kb([None])[:150])
# A knowledge base of an older fame: no format field.
write('kb-old-format.kb.json', kb([None], fmt=None))
# A patch predictor whose network takes 3 inputs instead of 25.
net = {'mean': [0.0] * 3, 'inv_std': [1.0] * 3,
       'layers': [{'inputs': 3, 'outputs': 2, 'w': [0.0] * 6, 'b': [0.0] * 2}]}
write('kb-bad-predictor.kb.json', kb([None], {'patches': 1, 'net': net}))
