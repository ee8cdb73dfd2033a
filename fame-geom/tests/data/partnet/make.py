#!/usr/bin/env python3
"""Writes the synthetic PartNet fixture `1234/` beside this script, in PartNet's layout:
`result.json` (the part hierarchy), `meta.json` and one OBJ per leaf in `objs/`. A box
chair, Y-up like PartNet, its front facing +Z. No PartNet data is used."""
import json, os

HERE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "1234")

def box(lo, hi):
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    v = [(x0,y0,z0),(x1,y0,z0),(x1,y1,z0),(x0,y1,z0),(x0,y0,z1),(x1,y0,z1),(x1,y1,z1),(x0,y1,z1)]
    f = [(1,3,2),(1,4,3),(5,6,7),(5,7,8),(1,2,6),(1,6,5),(2,3,7),(2,7,6),(3,4,8),(3,8,7),(4,1,5),(4,5,8)]
    return "".join("v %g %g %g\n" % p for p in v) + "".join("f %d %d %d\n" % t for t in f)

leaves = {
    "new-0": box((-0.25, 0.47, -0.25), (0.25, 0.95, -0.21)),   # back surface
    "new-1": box((-0.25, 0.95, -0.25), (0.25, 0.99, -0.21)),   # back frame (top rail)
    "new-2": box((-0.25, 0.42, -0.25), (0.25, 0.47, 0.25)),    # seat surface
    "new-3": box((-0.25, 0.0, -0.25), (-0.21, 0.42, -0.21)),   # legs
    "new-4": box((0.21, 0.0, -0.25), (0.25, 0.42, -0.21)),
    "new-5": box((-0.25, 0.0, 0.21), (-0.21, 0.42, 0.25)),
    "new-6": box((0.21, 0.0, 0.21), (0.25, 0.42, 0.25)),
    "new-7": box((-0.21, 0.14, 0.22), (0.21, 0.17, 0.24)),     # front stretcher
    "new-8": box((-0.29, 0.47, -0.21), (-0.25, 0.65, 0.2)),    # arms
    "new-9": box((0.25, 0.47, -0.21), (0.29, 0.65, 0.2)),
}
def leaf(i, name, obj):
    return {"id": i, "name": name, "text": name.replace("_", " ").title(), "objs": [obj]}
tree = [{"id": 0, "name": "chair", "text": "Chair", "children": [
    {"id": 1, "name": "chair_back", "text": "Chair Back", "children": [
        leaf(2, "back_surface", "new-0"), leaf(3, "back_frame", "new-1")]},
    {"id": 4, "name": "chair_seat", "text": "Chair Seat", "children": [
        leaf(5, "seat_surface", "new-2")]},
    {"id": 6, "name": "chair_base", "text": "Chair Base", "children": [
        {"id": 7, "name": "regular_leg_base", "text": "Regular Leg Base", "children": [
            leaf(8, "leg", "new-3"), leaf(9, "leg", "new-4"), leaf(10, "leg", "new-5"),
            leaf(11, "leg", "new-6"), leaf(12, "bar_stretcher", "new-7")]}]},
    {"id": 13, "name": "chair_arm", "text": "Chair Arm", "children": [
        leaf(14, "arm_sofa_style", "new-8"), leaf(15, "arm_sofa_style", "new-9")]},
]}]
os.makedirs(os.path.join(HERE, "objs"), exist_ok=True)
for name, text in leaves.items():
    with open(os.path.join(HERE, "objs", name + ".obj"), "w") as f:
        f.write(text)
with open(os.path.join(HERE, "result.json"), "w") as f:
    json.dump(tree, f, indent=1)
with open(os.path.join(HERE, "meta.json"), "w") as f:
    json.dump({"model_cat": "Chair", "anno_id": "1234", "model_id": "synthetic"}, f, indent=1)
