#!/usr/bin/env python3
"""Sweet Home 3D decision table, second wave (see sh3d_table.py for the entry format).

Most of these models group faces by material, or are one mesh: they are split into the
parts a person would name by connected components (comps) and, where one component holds
several parts, by triangle centroids (faces). Boxes are in normalised file coordinates:
x 0 = left, 1 = right; y 0 = front, 1 = back; z 0 = floor, 1 = top.
"""
from sh3d_table import B0, SC, BY, S, P, L, T as SIT, H, R, RO, RK, HG, N, box, comps, faces, tgt as T, Sel

WAVE2 = {}

def add(lib, cid, category, name, parts, **extra):
    assert (lib, cid) not in WAVE2, (lib, cid)
    WAVE2[(lib, cid)] = (category, name, parts, extra)

# ---------------------------------------------------------------- chairs
add(SC, 90, 'chair', 'plastic_chair', [
    ('seat', ['unnamed_object.shell.seat'], SIT), ('back', ['unnamed_object.shell.back'], L),
    ('frame', ['unnamed_object.frame'], S, 'leg')],
    split=[comps('unnamed_object', T('shell', box(z=(0.6, 2))), T('frame')),
           faces('unnamed_object.shell', T('back', box(z=(0.57, 2))), T('seat'))],
    note='One mesh: the sled frame and the plastic shell are components; the shell is cut above the seat.')
add(SC, 92, 'chair', 'white_kitchen_chair', [
    ('seat', ['chair.005_Cube.009.body.seat'], SIT),
    ('back', ['chair.005_Cube.009.back_panel', 'chair.005_Cube.009.body.upper'], L),
    ('legs', ['chair.005_Cube.009.body.legs'], S)],
    split=[comps('chair.005_Cube.009', T('back_panel', box(y=(0.8, 2), z=(0.7, 2))), T('body')),
           faces('chair.005_Cube.009.body', T('legs', box(z=(-1, 0.47))), T('upper', box(z=(0.545, 2))), T('seat'))],
    note='One mesh: legs and back posts are cut from the seat by height; the posts go with the back.')
add(B0, 31, 'chair', 'plastic_chair_exl', [
    ('seat', ['Plane.shell.seat'], SIT), ('back', ['Plane.shell.back'], L), ('legs', ['Plane.legs'], S),
    ('feet', ['Plane.pads'], None)],
    split=[comps('Plane', T('shell', box(z=(0.6, 2))), T('pads', None, box(z=(-1, 0.05))), T('legs')),
           faces('Plane.shell', T('back', box(z=(0.585, 2))), T('seat'))],
    note='One group: shell, six leg tubes (two pairs coincide) and four foot pads.')
add(BY, 45, 'chair', 'leaf_chair', [
    ('seat', ['chair_leaf_Plane.shell.seat'], SIT), ('back', ['chair_leaf_Plane.shell.back'], L),
    ('base', ['chair_leaf_Plane.base'], S)],
    split=[comps('chair_leaf_Plane', T('base', box(z=(-1, 0.3))), T('shell')),
           faces('chair_leaf_Plane.shell', T('back', box(z=(0.5, 2))), T('seat'))],
    note='A shell chair on a pedestal; shell and cushion (two layers) are cut at half height.')
add(BY, 11, 'chair', 'cafe_mota_chair', [
    ('seat', ['cafe_set_mota_Circle.018.seat'], SIT), ('back', ['cafe_set_mota_Circle.018.back'], L),
    ('legs', ['cafe_set_mota_Circle.018.legs'], S)],
    split=[comps('cafe_set_mota_Circle.018', T('seat', box(z=(0.5, 0.6))), T('back', box(z=(0.65, 2))), T('legs'))])
add(BY, 13, 'chair', 'cafe_tonon_chair', [
    ('seat', ['cafe_set_tonon_Cylinder.002.shell.seat'], SIT), ('back', ['cafe_set_tonon_Cylinder.002.shell.back'], L),
    ('legs', ['cafe_set_tonon_Cylinder.002.legs'], S)],
    split=[comps('cafe_set_tonon_Cylinder.002', T('shell', box(z=(0.6, 2))), T('legs')),
           faces('cafe_set_tonon_Cylinder.002.shell', T('back', box(y=(0.615, 2), z=(0.615, 2))), T('seat'))])
add(SC, 11, 'chair', 'teck_chair', [
    ('seat', ['theca_chair_Cube.001.seat'], SIT), ('back', ['theca_chair_Cube.001.back'], L),
    ('arms', ['theca_chair_Cube.001.arms'], H, 'arm'), ('back_legs', ['theca_chair_Cube.001.back_legs'], S),
    ('front_legs', ['theca_chair_Cube.001.front_legs'], S), ('stretchers', ['theca_chair_Cube.001.stretchers'], None)],
    split=[comps('theca_chair_Cube.001', T('arms', box(y=(-1, 0.8), z=(0.53, 0.62))), T('back', box(y=(0.75, 2), z=(0.6, 2))),
                 T('back_legs', box(y=(0.75, 2), z=(0.45, 0.55))), T('seat', box(z=(0.35, 0.45)), box(z=(-1, 0.05))),
                 T('front_legs', box(z=(0.2, 0.35))), T('stretchers'))],
    note='Slatted teak armchair; seat slats and seat rails form the seat.')
add(SC, 23, 'chair', 'armchair3', [
    ('seat', ['sofa_zul_Cube.040_sof_sofa_zul_Cube.040_.body.seat'], SIT),
    ('back', ['sofa_zul_Cube.040_sof_sofa_zul_Cube.040_.body.back'], L),
    ('arms', ['sofa_zul_Cube.040_sof_sofa_zul_Cube.040_.arms'], H, 'arm'),
    ('legs', ['sofa_zul_potas_Tu_'], S), ('feet', ['sofa_zul_potas_Tube'], None, 'foot')],
    split=[comps('sofa_zul_Cube.040_sof', T('arms', box(x=(-1, 0.2))), T('arms', box(x=(0.8, 2))), T('body')),
           faces('sofa_zul_Cube.040_sof_sofa_zul_Cube.040_.body', T('back', box(y=(0.7, 2), z=(0.45, 2))), T('seat'))])
add(SC, 24, 'chair', 'wingback_armchair', [
    ('seat', ['sillon_orejas.001_Cub.seat'], SIT), ('back', ['sillon_orejas.001_Cub.back'], L),
    ('arms', ['sillon_orejas.001_Cub.arms'], H, 'arm'), ('sides', ['sillon_orejas.001_Cub.sides'], S, 'side'),
    ('legs', ['sillonrejas_pot.0_'], S), ('feet', ['sillonrejas_pot.001_T'], None, 'foot')],
    split=[comps('sillon_orejas.001_Cub', T('back', box(y=(0.65, 2))), T('arms', box(z=(0.45, 0.6))),
                 T('sides', box(x=(-1, 0.2))), T('sides', box(x=(0.8, 2))), T('seat'))])
add(SC, 25, 'chair', 'lounge_armchair', [
    ('seat', ['sofa_Cube.seat'], SIT), ('back', ['sofa_Cube.back'], L), ('arms', ['sofa_Cube.arms'], H, 'arm'),
    ('headrest', ['sofa_Cube.headrest'], L, 'cushion'), ('base', ['patas_sofa_Cube.001'], S)],
    split=[comps('sofa_Cube', T('headrest', box(z=(0.8, 2))), T('back', box(y=(0.65, 2))), T('arms', box(x=(-1, 0.2))),
                 T('arms', box(x=(0.8, 2))), T('seat'))],
    note='Swivel lounge chair with a head rest on a star base.')
add(SC, 31, 'chair', 'wooden_chair', [
    ('seat', ['cus_chair.004_Cube.011', 'chair.004_Cube.012.seat_frame'], SIT),
    ('back', ['chair.004_Cube.012.back'], L), ('side_frames', ['chair.004_Cube.012.sides'], S, 'leg')],
    split=[comps('chair.004_Cube.012', T('back', box(z=(0.85, 2))), T('seat_frame', box(z=(0.4, 0.6), x=(0.2, 0.8))),
                 T('sides'))],
    note='Each side (front leg, back leg and back post) is one piece.')
add(B0, 1, 'chair', 'office_armchair', [
    ('seat', ['sit_Plane.seat'], SIT), ('back', ['sit_Plane.back'], L), ('arms', ['Handle_Up_Plane.001'], H, 'arm'),
    ('side_frames', ['Legs_Cube.sides'], S, 'leg'), ('stretchers', ['Legs_Cube.stretchers'], None),
    ('feet', ['Cylinder.001_Cylinder.002'], None, 'foot')],
    split=[comps('Legs_Cube', T('sides', None, box(y=(0.5, 2))), T('stretchers')),
           faces('sit_Plane', T('back', box(y=(0.6, 2), z=(0.4775, 2))), T('seat'))])
add(B0, 37, 'chair', 'relax_chair', [
    ('seat', ['lehatko.polstrovani_Mesh.seat', 'pricky_Circle.seat'], SIT),
    ('back', ['lehatko.polstrovani_Mesh.back', 'pricky_Circle.back'], L),
    ('headrest', ['lehatko.podhlavnik_Cylinder'], L, 'cushion'),
    ('frame', ['ram.lehatko002_BezierCurve.001', 'ram.lehatko001_BezierCurve'], S), ('base', ['ram.nohy_ram'], S)],
    split=[faces('lehatko.polstrovani_Mesh', T('back', box(y=(0.619, 2))), T('seat')),
           comps('pricky_Circle', T('back', box(y=(0.619, 2))), T('seat'))],
    note='Chaise longue (reclining chair for one): the pad and its rungs are cut into seat and back.')
add(B0, 65, 'chair', 'deck_chair', [
    ('sling', ['Chair.002_Group1.002.sling'], SIT, 'seat'), ('frame', ['Chair.002_Group1.002.frame'], S)],
    split=[comps('Chair.002_Group1.002', T('sling', None, box(x=(0.6, 0.8), y=(0.5, 2))), T('frame'))],
    note='The canvas sling is seat and back in one piece (two coinciding copies); labelled sitting.')
add(B0, 86, 'chair', 'club_armchair', [
    ('seat', ['chair_Plane.007.cushion'], SIT, 'cushion'), ('back', ['chair_Plane.007.body.back'], L),
    ('arms', ['chair_Plane.007.body.arms'], H, 'arm'), ('base', ['chair_Plane.007.body.base', 'chair_Plane.007.front'], S)],
    split=[comps('chair_Plane.007', T('cushion', box(z=(0.4, 0.46))), T('body', None, box(x=(0.9, 2))), T('front')),
           faces('chair_Plane.007.body', T('back', box(y=(0.65, 2), z=(0.45, 2))), T('arms', box(x=(-1, 0.2), z=(0.3, 2))),
                 T('arms', box(x=(0.8, 2), z=(0.3, 2))), T('base'))],
    note='One mesh: back, arms and base are cut from one body by position.')
add(B0, 99, 'chair', 'modern_armchair_steel', [
    ('seat', ['BezierCurve.003_Mesh.002.seat'], SIT), ('back', ['BezierCurve.003_Mesh.002.back'], L),
    ('arms', ['BezierCurve.002_Mesh.001'], H, 'arm'), ('frame', ['BezierCurve_Mesh'], S)],
    split=[faces('BezierCurve.003_Mesh.002', T('back', box(y=(0.6, 2), z=(0.555, 2))), T('seat'))])
add(B0, 118, 'stool', 'folding_stool', [
    ('seat', ['TISSU_Torus.001'], SIT), ('legs', ['CHAISE_Torus'], S)],
    note='Catalog "Folding chair", but backless: a folding stool by the taxonomy.')
add(B0, 125, 'chair', 'osaka_chair', [
    ('seat', ['Osaka_Plane.008.shell.seat'], SIT), ('back', ['Osaka_Plane.008.shell.back'], L),
    ('legs', ['Osaka_Plane.008.legs'], S), ('rails', ['Osaka_Plane.008.rails'], None, 'apron')],
    split=[comps('Osaka_Plane.008', T('shell', box(z=(0.65, 2))), T('legs', box(z=(-1, 0.4))), T('rails')),
           faces('Osaka_Plane.008.shell', T('back', box(y=(0.55, 2), z=(0.645, 2))), T('seat'))])
add(B0, 139, 'chair', 'winchester_armchair', [
    ('seat', ['Cube_Cube.001'], SIT, 'cushion'), ('back', ['Circle.shell.back'], L), ('arms', ['Circle.shell.arms'], H, 'arm'),
    ('body', ['Circle.002_Circle.003', 'Plane.001_Plane'], S),
    ('feet', ['Circle.006_Circle.007', 'Circle.005_Circle.006', 'Circle.004_Circle.005', 'Circle.003_Circle.004'], S, 'leg'),
    ('buttons', ['Sphere', 'Circle.buttons'], None, 'decoration')],
    split=[comps('Circle', T('shell', None, box(x=(0.5, 2))), T('buttons')),
           faces('Circle.shell', T('arms', box(x=(-1, 0.1715))), T('arms', box(x=(0.83, 2))), T('back'))],
    note='Chesterfield armchair: back and arms are one buttoned shell, cut at the arms.')
add(BY, 16, 'chair', 'sun_lounger', [
    ('seat', ['Chair_Circle.seat'], SIT), ('back', ['Chair_Circle.back'], L), ('legs', ['Chair_Circle.legs'], S),
    ('frame', ['Chair_Circle.frame'], S), ('stretchers', ['Chair_Circle.stretchers'], None)],
    split=[comps('Chair_Circle', T('legs', box(x=(-1, 0.1))), T('legs', box(x=(0.9, 2))),
                 T('back', box(y=(0.85, 2)), box(x=(0.5, 2))), T('stretchers', box(z=(-1, 0.16)), box(x=(0.5, 2))),
                 T('seat', None, box(x=(0.5, 2))), T('frame'))],
    note='A slatted sun lounger (a reclining chair for one).')
add(BY, 51, 'chair', 'pool_lounger', [
    ('seat', ['lounge_Mesh.seat'], SIT), ('back', ['lounge_Mesh.back'], L), ('base', ['lounge_Mesh.base'], S, 'leg'),
    ('rails', ['lounge_Mesh.rails'], S, 'frame')],
    split=[comps('lounge_Mesh', T('base', box(z=(-1, 0.25))), T('back', box(y=(0.6, 2), z=(0.45, 2))),
                 T('rails', None, box(y=(0.5, 2))), T('seat'))])
add(BY, 87, 'chair', 'tub_armchair', [
    ('seat', ['Armchair.body.seat'], SIT), ('back', ['Armchair.body.back'], L), ('arms', ['Armchair.body.arms'], H, 'arm'),
    ('feet', ['Armchair.feet'], S, 'leg')],
    split=[comps('Armchair', T('body', None, box(x=(0.5, 2))), T('feet')),
           faces('Armchair.body', T('back', box(y=(0.7, 2), z=(0.455, 2))), T('arms', box(x=(-1, 0.1805), z=(0.305, 2))),
                 T('arms', box(x=(0.8195, 2), z=(0.305, 2))), T('seat'))],
    note='One upholstered body: back and arms are cut from the seat by position.')
add(BY, 95, 'chair', 'fotel_armchair', [
    ('seat', ['Cube.cushion'], SIT, 'cushion'), ('back', ['Cube.shell.back'], L), ('arms', ['Cube.shell.arms'], H, 'arm'),
    ('legs', ['Cylinder'], S)],
    split=[comps('Cube', T('cushion', box(z=(-1, 0.52))), T('shell')),
           faces('Cube.shell', T('back', box(x=(0.15, 0.8515), y=(0.62, 2))), T('arms'))])
add(BY, 111, 'chair', 'class_seat', [
    ('seat', ['Cube.seat'], SIT), ('back', ['Cube.back'], L), ('tablet', ['Cube.tablet'], P, 'tray'),
    ('frame', ['Cube.frame'], S)],
    split=[comps('Cube', T('tablet', box(x=(-1, 0.45), z=(0.75, 0.9))), T('back', box(y=(0.85, 2))),
                 T('seat', None, box(z=(-1, 0.3))), T('frame'))],
    note='A school chair with a writing tablet (placement).')
add(BY, 112, 'chair', 'folding_chair', [
    ('seat', ['Sitting_Cube.001'], SIT), ('back', ['Folding_Chair_Cube.002'], L),
    ('front_frame', ['Cylinder'], S, 'frame'), ('back_frame', ['Cylinder.001'], S, 'frame'),
    ('stretchers', ['Structure_Cylinder.002', 'Cylinder.004', 'Cylinder.003'], None),
    ('feet', ['Feet_Cylinder.015', 'Cylinder.015_Cylinder.016', 'Cylinder.013_Cylinder.014', 'Cylinder.010_Cylinder.013'], None, 'foot'),
    ('hinges', ['Mechanism_Plane.002', 'Cylinder.017', 'Cylinder.016_Cylinder.010', 'Plane.005_Plane.006', 'Mechanism_2_Plane.004',
                'Plane.003', 'Cylinder.012', 'Cylinder.011', 'Pins_Cylinder.006', 'Cylinder.008', 'Cylinder.007', 'Cylinder.005'],
     None, 'decoration')])
add(BY, 120, 'chair', 'lounge_chair_ottoman', [
    ('seat', ['ChairCushion.seat', 'Chair_ID415.seat'], SIT), ('back', ['ChairCushion.back', 'Chair_ID415.back'], L),
    ('arms', ['ChairCushion.arms'], H, 'arm'), ('base', ['ChairFoot_ID415.002'], S),
    ('braces', ['Chair_ID415.braces'], None, 'frame'), ('buttons', ['ChairCushion.buttons'], None, 'decoration')],
    split=[comps('ChairCushion', T('buttons', None, box(x=(-1, 0.05), y=(-1, 0.05))), T('arms', box(x=(-1, 0.2))),
                 T('arms', box(x=(0.8, 2))), T('seat', box(z=(-1, 0.42))), T('back')),
           comps('Chair_ID415', T('braces', None, box(x=(-1, 0.05))), T('seat', box(z=(-1, 0.42))), T('back'))],
    note='Lounge chair on a swivel star base: seat, back and head shells with cushions.')
add(SC, 47, 'chair', 'office_chair', [
    ('seat', ['sillaOfi_respaldo_sillaOfi_respaldo_tela.seat'], SIT),
    ('back', ['sillaOfi_respaldo_sillaOfi_respaldo_tela.back', 'sillaOfi_respaldo.001_sillaOfi_respaldo..back'], L),
    ('arms', ['sillaOfi_respaldo.001_sillaOfi_respaldo..arms', 'sillaOfi_soporte..001_'], H, 'arm'),
    ('frame', ['sillaOfi_respaldo.001_sillaOfi_respaldo..frame', 'sillaOfi_soporte._'], None),
    ('column', ['sillaOfi_soporte.001__'], S), ('base', ['sillaOfi_ruedas.0_sillaOfi_ruedas.0_plas.base'], S),
    ('castors', ['sillaOfi_ruedas.0_sillaOfi_ruedas.0_plas.castors', 'sillaOfi_ruedas.001_C'], RO, 'wheel')],
    split=[comps('sillaOfi_respaldo_sillaOfi_respaldo_tela', T('seat', box(z=(-1, 0.55))), T('back')),
           comps('sillaOfi_respaldo.001_', T('arms', box(x=(-1, 0.2))), T('arms', box(x=(0.85, 2))),
                 T('back', box(z=(0.55, 2))), T('frame')),
           comps('sillaOfi_ruedas.0_', T('base', None, box(x=(0.1, 2))), T('base', None, box(y=(0.1, 2))), T('castors'))],
    note='Office chair on five castors.')
add(SC, 69, 'chair', 'egg_armchair', [
    ('seat', ['butaque.002_Cube.218.seat'], SIT, 'cushion'),
    ('back', ['butaque.002_Cube.218.cushion', 'butaque.002_Cube.218.shell.back'], L),
    ('arms', ['butaque.002_Cube.218.shell.arms'], H, 'arm'), ('legs', ['butaque_potes.002_Tube.012'], S)],
    split=[comps('butaque.002_Cube.218', T('shell', None, box(x=(0.9, 2))), T('cushion', box(z=(0.55, 2))), T('seat')),
           faces('butaque.002_Cube.218.shell', T('back', box(y=(0.62, 2))), T('arms'))])
add(SC, 81, 'chair', 'kids_desk_chair', [
    ('seat', ['wheel_chair_Cylinder.shell.seat'], SIT), ('back', ['wheel_chair_Cylinder.shell.back'], L),
    ('mechanism', ['wheel_chair_Cylinder.mechanism'], None, 'frame'), ('base', ['wheel_chair_Cylinder.base'], S),
    ('castors', ['wheel_chair_Cylinder.castors'], RO, 'wheel')],
    split=[comps('wheel_chair_Cylinder', T('shell', box(z=(0.55, 2))), T('castors', None, box(x=(-1, 0.05), y=(-1, 0.05))),
                 T('mechanism', box(z=(0.35, 0.55))), T('base')),
           faces('wheel_chair_Cylinder.shell', T('back', box(z=(0.6, 2))), T('seat'))],
    note='Swivel desk chair on five castors; 35,878 source triangles.')
add(SC, 89, 'chair', 'tub_chair', [
    ('seat', ['seat_Plane.seat'], SIT), ('back', ['seat_Plane.back'], L), ('base', ['legs_Cylinder'], S, 'leg')],
    split=[faces('seat_Plane', T('back', box(y=(0.55, 2), z=(0.665, 2))), T('seat'))])
add(SC, 99, 'chair', 'beach_lounger', [
    ('seat', ['fabric_Cube_1_1_1_1.seat', 'fabric_Cube_9_9_9_9.seat'], SIT),
    ('back', ['fabric_Cube_1_1_1_1.back', 'fabric_Cube_9_9_9_9.back', '2_2_2_2', '3_3_3_3.back'], L),
    ('legs', ['3_3_3_3.legs', '6_6_6_6.feet', '14_11_11_11.feet'], S), ('frame', ['3_3_3_3.frame', '5_5_5_5'], S),
    ('wheels', ['7_7_7_7', '15_12_12_12', '6_6_6_6.wheels', '14_11_11_11.wheels'], RO),
    ('fittings', ['4_4_4_4', '12_10_10_10', '8_8_8_8', '16_13_13_13'], None, 'decoration')],
    split=[comps('fabric_Cube_1_1_1_1', T('back', box(y=(0.6, 2))), T('seat')),
           comps('fabric_Cube_9_9_9_9', T('back', box(y=(0.6, 2))), T('seat')),
           comps('3_3_3_3', T('back', box(z=(0.5, 2))), T('legs', box(z=(-1, 0.3), x=(0.2, 0.8))), T('frame')),
           comps('6_6_6_6', T('wheels', box(y=(0.8, 2))), T('feet')),
           comps('14_11_11_11', T('wheels', box(y=(0.8, 2))), T('feet'))],
    note='A sun lounger with two wheels to move it; the source holds two coinciding copies of most groups.')
add(SC, 359, 'chair', 'children_chair', [
    ('seat', ['chair_Cube.001.seat'], SIT), ('back', ['chair_Cube.001.back'], L),
    ('back_legs', ['chair_Cube.001.back_legs'], S), ('front_legs', ['chair_Cube.001.front_legs'], S),
    ('aprons', ['chair_Cube.001.aprons'], None, 'apron')],
    split=[comps('chair_Cube.001', T('seat', None, box(z=(-1, 0.02))), T('back', box(y=(0.9, 2), z=(0.6, 2))),
                 T('back_legs', box(y=(0.9, 2)), box(z=(0.8, 2))), T('front_legs', None, box(z=(0.4, 2))), T('aprons'))])
add(SC, 384, 'chair', 'rattan_armchair', [
    ('seat', ['baseCushion_Cube.002'], SIT, 'cushion'), ('back', ['backCushion_Cube.003'], L, 'cushion'),
    ('arms', ['armchair_Cube.001.arms'], H, 'arm'), ('body', ['armchair_Cube.001.body'], S, 'frame')],
    split=[comps('armchair_Cube.001', T('arms', box(x=(-1, 0.15))), T('arms', box(x=(0.85, 2))), T('body'))])
add(SC, 387, 'chair', 'ryokan_chair', [
    ('seat', ['cushion_Cube.002'], SIT, 'cushion'), ('back', ['chair_Cube.back'], L), ('base', ['chair_Cube.base'], S)],
    split=[faces('chair_Cube', T('back', box(z=(0.305, 2))), T('base'))],
    note='A Japanese floor chair (zaisu): the seat is the cushion on the floor frame.')

# ---------------------------------------------------------------- sofas
add(B0, 21, 'sofa', 'corner_sofa_leather', [
    ('seat', ['cushion_Cube.003', 'cushion_side_Cube.005'], SIT, 'cushion'),
    ('back', ['upper_cushion_Cube.010', 'upper_cushion.001_Cube.001'], L, 'cushion'),
    ('frame', ['Plane.001'], S), ('base', ['base_side_Cube.004', 'base_Cube.002'], S),
    ('side_table', ['Plane.004', 'Plane.003', 'Plane.002'], R, 'shelf'),
    ('feet', ['sofa_foot.002_Cube.007', 'sofa_foot_Cube', 'sofa_foot.003_Cube.008', 'sofa_foot.001_Cube.006', 'sofa_foot.004_Cube.009'], S, 'foot')],
    note='L-shaped sofa with a small shelf in a niche of one arm (storage: the arm top closes it); 57,968 source triangles.')
add(B0, 67, 'sofa', 'corner_sofa', [
    ('seat', ['Cube.012.seat'], SIT, 'cushion'), ('back', ['Cube.012.back'], L), ('arms', ['Cube.012.arms'], H, 'arm'),
    ('base', ['Cube.012.base'], S),
    ('feet', ['Cylinder.002_', 'Cylinder.009_', 'Cylinder.010_', 'Cylinder.007_', 'Cylinder.006_', 'Cylinder.001',
              'Cylinder.004_', 'Cylinder.008_', 'Cylinder_Cylinder.001', 'Cylinder.003_', 'Cylinder.005_'], S, 'foot')],
    split=[comps('Cube.012', T('arms', None, box(z=(0.85, 2))), T('back', None, box(z=(0.5, 2))),
                 T('base', box(z=(-1, 0.28))), T('seat', box(z=(-1, 0.4))), T('back'))])
add(B0, 95, 'sofa', 'couch_chrome', [
    ('seat', ['Couch_Seat_Cube.003'], SIT, 'cushion'), ('back', ['Couch_Back_Cube.001'], L),
    ('arms', ['Couch_Arms_Cube.002'], H, 'arm'), ('base', ['Couch_Base_Cube.004'], S),
    ('frame', ['Couch_Bars_Circle', 'Couch_Metal_Support_Plane'], S),
    ('pillows', ['Pillow_Cube.007', 'Pillow.002_Cube.009'], None, 'cushion')])
add(B0, 112, 'sofa', 'corner_couch', [
    ('seat', ['couch_Plane.002.seat'], SIT, 'cushion'), ('back', ['couch_Plane.002.back'], L, 'cushion'),
    ('arms', ['couch_Plane.002.arms'], H, 'arm'), ('base', ['couch_Plane.002.base'], S)],
    split=[comps('couch_Plane.002', T('arms', box(x=(-1, 0.08))), T('arms', box(x=(0.92, 2))),
                 T('back', box(z=(0.6, 2))), T('seat', box(z=(0.35, 0.5))), T('base'))])
add(B0, 132, 'sofa', 'sofa_two_seats', [
    ('seat', ['Sofa.seat.front'], SIT, 'cushion'), ('seat_rear', ['Sofa.seat.rear'], None, 'cushion'),
    ('back', ['Sofa.back'], L, 'cushion'), ('arms', ['Sofa.arms'], H, 'arm'),
    ('frame', ['Sofa.frame'], S), ('legs', ['Sofa.legs'], S)],
    split=[comps('Sofa', T('frame', None, box(x=(0.9, 2))), T('arms', box(x=(-1, 0.1))), T('arms', box(x=(0.9, 2))),
                 T('back', box(z=(0.6, 2))), T('seat', box(z=(0.25, 0.6))), T('legs')),
           faces('Sofa.seat', T('front', box(y=(-1, 0.5))), T('rear'))],
    note='Deep seat cushions: their rear half lies under the back cushions, so only the front half is the seat a sitter uses '
         '(cut by faces at half depth).')
add(B0, 140, 'sofa', 'winchester_sofa', [
    ('seat', ['Cube_Cube.001'], SIT, 'cushion'), ('back', ['Circle.shell.back'], L), ('arms', ['Circle.shell.arms'], H, 'arm'),
    ('body', ['Circle.002_Circle.003', 'Plane.001_Plane'], S),
    ('feet', ['Circle.006_Circle.007', 'Circle.005_Circle.006', 'Circle.004_Circle.005', 'Circle.003_Circle.004'], S, 'leg'),
    ('buttons', ['Circle.buttons'], None, 'decoration')],
    split=[comps('Circle', T('shell', None, box(x=(0.5, 2))), T('buttons')),
           faces('Circle.shell', T('arms', box(x=(-1, 0.0845))), T('arms', box(x=(0.9155, 2))), T('back'))],
    note='Chesterfield sofa: back and arms are one buttoned shell, cut at the arms.')
add(BY, 23, 'sofa', 'corner_sofa_cushions', [
    ('body', ['1_1'], SIT, 'seat'), ('back', ['2_3', '4_5', '5_6', '6_7', '7_8'], L, 'cushion'),
    ('pillows', ['podush_1_2', '3_4'], None, 'cushion')],
    note='Body (seat and frame) is one group, labelled sitting; the back cushions lean.')
add(BY, 80, 'sofa', 'frame_sofa', [
    ('seat', ['CushionBottom_Cube.004'], SIT, 'cushion'), ('back', ['CushionBack_Cube.009'], L, 'cushion'),
    ('side_cushion_left', ['CushionSide.001_Cube.008'], H, 'arm'), ('side_cushion_right', ['CushionSide_Cube.006'], H, 'arm'),
    ('frame', ['Sofa_Cylinder.001'], S)],
    symmetry=[['side_cushion_left', 'side_cushion_right']])
add(BY, 119, 'sofa', 'sofa_3dmodeling', [
    ('seat', ['Cube.002_Cube.007'], SIT, 'cushion'), ('back', ['Cube.004_Cube.005', 'Cube_Cube.001'], L),
    ('body', ['Plane'], S, 'frame'), ('feet', ['Cube.001_Cube.006'], S, 'foot')])
add(BY, 129, 'sofa', 'couch_matbot', [
    ('seat', ['sofa-cojin_Plane.001'], SIT, 'cushion'), ('back', ['espaldar_sofa_Plane.003'], L, 'cushion'),
    ('arms', ['sofa-brazos_Plane.002'], H, 'arm'), ('base', ['sofa-base_Cube.007'], S, 'frame')])
add(SC, 32, 'sofa', 'clear_sofa', [
    ('seat', ['big_cushion1_Cube.003', 'big_cushion2_Cube.001'], SIT, 'cushion'),
    ('pillows', ['cushion_clear3_Cube.007', 'cushion_clear2_Cube.006', 'cushion_dark2_Cube.005', 'cushion_clear1_Cube.004',
                 'cushion_dark_Cube.028'], L, 'cushion'),
    ('body', ['sofa_Cube'], S, 'frame'), ('legs', ['legs_Cube.008'], S)],
    note='The back cushions are the only leaning parts; the body holds back and arms.')
add(SC, 37, 'sofa', 'simple_sofa', [
    ('seat', ['coj_grandes_Cube.003.seat'], SIT, 'cushion'), ('back', ['coj_grandes_Cube.003.back'], L, 'cushion'), ('pillows', ['cojin1_Cube.004', 'cojin2_Cube.005'], None, 'cushion'),
    ('base', ['base_sofa_Cube.002'], S, 'frame'),
    ('legs', ['pata_Cube.006', 'pata.001_Cube.007', 'pata.002_Cube.009', 'pata.003_Cube.010'], S)],
    split=[faces('coj_grandes_Cube.003', T('back', box(y=(0.65, 2), z=(0.505, 2))), T('seat'))])
for cid, name, legs, pillows, cushions in [
        (74, 'beige_sofa_2seats', ['leg1.001', 'leg2.001', 'leg3.001', 'leg4.001'],
         ['cushion_dark.001', 'cushion_clear2.001'],
         (['base_cushion1.001', 'base_cushion3.001'], ['bigcushion1.001', 'bigcushion3.001'], 'back.001_Plane.004', 'base.001_Cube.012')),
        (75, 'beige_sofa_3seats', ['leg1_', 'leg2_', 'leg3_', 'leg4_'],
         ['cushion_clear3_', 'cushion_dark_', 'cushion_dark2_', 'cushion_clear2_'],
         (['base_cushion1_', 'base_cushion2_', 'base_cushion3_'], ['bigcushion1_', 'bigcushion2_', 'bigcushion3_'], 'back_Plane.001', 'base_Cube.002'))]:
    seat, back, frame, base = cushions
    add(SC, cid, 'sofa', name, [
        ('seat', seat, SIT, 'cushion'), ('back', back, L, 'cushion'), ('arms', [frame + '.arms'], H, 'arm'),
        ('frame', [frame + '.back'], S), ('base', [base], S), ('pillows', pillows, None, 'cushion'), ('legs', legs, S)],
        split=[faces(frame, T('arms', box(x=(-1, 0.085))), T('arms', box(x=(0.915, 2))), T('back'))])
add(SC, 76, 'sofa', 'burlap_sofa', [
    ('seat', ['base_big_cushion2_', 'base_big_cushion_'], SIT, 'cushion'), ('back', ['bigcushion2_', 'bigcushion2.002_'], L, 'cushion'),
    ('arms', ['back_Plane.005.arms'], H, 'arm'), ('frame', ['back_Plane.005.back'], S), ('base', ['base_Cube.021'], S),
    ('pillows', ['cushion_dark_Cube.018', 'cushion_clear_Cube.019'], None, 'cushion'),
    ('legs', ['leg4_Cylinder.014', 'leg1_Cylinder.013', 'leg2_Cylinder.012', 'leg3_Cylinder.011'], S)],
    split=[faces('back_Plane.005', T('arms', box(x=(-1, 0.105))), T('arms', box(x=(0.895, 2))), T('back'))])
add(SC, 86, 'sofa', 'leather_sofa', [
    ('seat', ['left_cushion_Cube.002', 'right_cushion_Cube.001'], SIT, 'cushion'), ('back', ['back_cushion_Cube.003'], L, 'cushion'),
    ('arms', ['sofa_bse_Cube.arms'], H, 'arm'), ('base', ['sofa_bse_Cube.base'], S),
    ('tacks', ['tack2.049_', 'tack2.046_', 'tack2.048_', 'tack2.047_', 'tack2.050_'], None, 'decoration'),
    ('legs', ['cubeleg4_', 'cubeleg2_', 'cubeleg1_', 'cubeleg3_'], S)],
    split=[faces('sofa_bse_Cube', T('arms', box(x=(-1, 0.1062), z=(0.305, 2))), T('arms', box(x=(0.8931, 2), z=(0.305, 2))), T('base'))])
add(SC, 125, 'sofa', 'white_beige_sofa', [
    ('seat', ['cushion_base2_', 'cushion_base3_'], SIT, 'cushion'), ('back', ['cushion_base5_', 'cushion_base6_'], L, 'cushion'),
    ('arm_left', ['cushion_base_Cube'], H, 'arm'), ('arm_right', ['cushion_base4_'], H, 'arm'),
    ('pillows', ['cushion.001_Cube.006', 'cushion_Cube.007'], None, 'cushion'), ('cover', ['cover_Cylinder.001'], None, 'panel'),
    ('frame', ['structure_Cylinder'], S)],
    symmetry=[['arm_left', 'arm_right']])
add(SC, 288, 'sofa', 'convertible_sofa_closed', [
    ('body', ['sofa_Cube.002.seat'], SIT, 'seat'), ('back', ['sofa_Cube.002.back'], L),
    ('base', ['lowsofa_Cube.004', 'legs_Cube.003'], S)],
    split=[faces('sofa_Cube.002', T('back', box(y=(0.55, 2), z=(0.505, 2))), T('seat'))],
    note='A sofa bed, closed (the opened one is filed under bed).')
add(SC, 385, 'sofa', 'rattan_sofa', [
    ('seat', ['baseCushion_Cube.002', 'baseCushion2_Cube.005'], SIT, 'cushion'),
    ('back', ['backCushion_Cube.003', 'backCushion2_Cube.006'], L, 'cushion'),
    ('arms', ['sofa_Cube.001.arms'], H, 'arm'), ('body', ['sofa_Cube.001.body'], S, 'frame')],
    split=[comps('sofa_Cube.001', T('arms', box(x=(-1, 0.1))), T('arms', box(x=(0.9, 2))), T('body'))])
add(SC, 6, 'chair', 'garden_lounge_chair', [
    ('seat', ['cojin_cuad_EXT.002_Cube.102'], SIT, 'cushion'), ('back', ['cojin_espal_ext.002_Cube.103'], L, 'cushion'),
    ('pillows', ['cojin_blanco_EXT.002_Cube.105', 'cojin_negro_EXT.002_Cube.104'], None, 'cushion'),
    ('frame', ['mesita_ext1.002_Cube.101'], S)],
    note='An outdoor lounge chair (catalog "Chair", 1 m wide, one deep seat).')

# ---------------------------------------------------------------- beds
# Head at +y (the pillows' end). Mattress: placement (no lying label, as the cribs);
# headboard: leaning; footboard and frame: support; bedding (a duvet, coverlet or sheet over the
# mattress): placement, part of the lying surface as a cushion is of a seat; pillows: unlabelled.
def ends(group, head=0.9, foot=0.1):
    """Cut a bed's frame into headboard (+y end), footboard (-y end) and the rest."""
    return faces(group, T('headboard', box(y=(head, 2))), T('footboard', box(y=(-1, foot))), T('frame'))

add(B0, 2, 'bed', 'iron_frame_bed', [
    ('mattress', ['Cube.007_Cube.004', 'Cube.008_Cube.006'], P), ('headboard', ['Circle.headboard'], L),
    ('footboard', ['Circle.footboard'], S), ('frame', ['Circle.frame'], S),
    ('bedspread', ['Plane.003_Plane.004', 'Plane.004_Plane.005'], P, 'bedding'),
    ('pillows', ['Cube.009_Cube.010', 'Cube.010_Cube.011'], None, 'cushion')],
    split=[ends('Circle', 0.905, 0.095)])
add(B0, 3, 'bed', 'spindle_bed', [
    ('mattress', ['Cube.005_Cube.008', 'Cube.006_Cube.009'], P),
    ('headboard', ['Cube.002_Cube.003.headboard', 'Cube.003_Cube.005.headboard', 'Cube.001_Cube.002.headboard'], L),
    ('footboard', ['Cube.002_Cube.003.footboard', 'Cube.003_Cube.005.footboard', 'Cube.001_Cube.002.footboard'], S),
    ('frame', ['=Cube', 'Cube.004_Cube.007'], S),
    ('bedspread', ['Plane', 'Plane.001'], P, 'bedding'), ('pillows', ['Cube.011_Cube.012', 'Cube.012_Cube.013'], None, 'cushion')],
    split=[faces(g, T('headboard', box(y=(0.5, 2))), T('footboard')) for g in ('Cube.002_Cube.003', 'Cube.003_Cube.005', 'Cube.001_Cube.002')])
add(B0, 5, 'bed', 'double_bed_coverlet', [
    ('mattress', ['matress_Cube.001'], P), ('headboard', ['bed_head_Plane.001'], L), ('frame', ['bed_frame_Cube'], S),
    ('coverlet', ['blanket_Plane.003'], P, 'bedding'), ('pillows', ['pillow_Cube.003', 'pillow.001_Cube.002'], None, 'cushion')])
add(B0, 88, 'bed', 'upholstered_bed', [
    ('mattress', ['Cube.002_Cube.003_Mattress'], P),
    ('headboard', ['Cube_Cube_Frame', 'Plane_Plane_Bed', 'Sphere_Sphere.001_Bed'], L),
    ('frame', ['Cube.001_Cube.002_Frame', 'Plane.003_Plane.003_Bed'], S),
    ('blanket', ['Plane.002_Plane.002_Blanquet'], P, 'bedding'),
    ('pillows', ['Cube.004_Cube.006_Pillow', 'Cube.003_Cube.005_Pillow'], None, 'cushion')])
add(BY, 10, 'bed', 'bunk_bed', [
    ('mattress_lower', ['Cube.055_Cube.000'], P, 'mattress'), ('mattress_upper', ['Cube.056_Cube.059'], P, 'mattress'),
    ('bedding', ['Plane.002', 'Plane.000', 'Plane.004_Plane.005', 'Plane.001'], P, 'bedding'),
    ('pillows', ['Cube.057_Cube.037', 'Cube.058_Cube.060'], None, 'cushion'),
    ('posts', [Sel(extent=box(z=(0.8, 2)))], S, 'leg'),
    ('ladder', [Sel(center=box(x=(0.94, 2), y=(0.08, 0.35)))], S, 'frame'),
    ('guard_rails', [Sel(center=box(z=(0.84, 2)), extent=box(y=(0.5, 2)))], None, 'rail'),
    ('headboards', [Sel(center=box(y=(0.9, 2)))], L, 'headboard'), ('footboards', [Sel(center=box(y=(-1, 0.1)))], S, 'footboard'),
    ('side_rails', [Sel(extent=box(y=(0.8, 2), x=(-1, 0.1)))], S, 'frame'), ('slats', [Sel()], S, 'base')],
    note='123 groups merged into parts by position: posts, ladder, guard rails, head and foot ends, side rails, slats.')
add(BY, 31, 'bed', 'junior_bed', [
    ('mattress', ['Cube.007_Cube.004'], P), ('headboard', ['Cube_Cube.001.headboard'], L),
    ('footboard', ['Cube_Cube.001.footboard'], S), ('slats', ['Cube.001_Cube.000'], S, 'base'),
    ('bedding', ['Plane.003_Plane.004', 'Plane.004_Plane.005'], P, 'bedding'), ('pillow', ['Cube.010_Cube.011'], None, 'cushion')],
    split=[faces('Cube_Cube.001', T('headboard', box(y=(0.5, 2))), T('footboard'))])
add(BY, 77, 'bed', 'cloud_bed', [
    ('mattress', ['Cube.007_Cube.004'], P), ('headboard', ['letto.003_letto.000.headboard'], L),
    ('frame', ['letto.003_letto.000.footboard', 'bed_Mesh.001'], S),
    ('bedding', ['Plane.003_Plane.004', 'Plane.004_Plane.005'], P, 'bedding'),
    ('pillows', ['Cube.010_Cube.000', 'Cube.010_Cube.011'], None, 'cushion')],
    split=[faces('letto.003_letto.000', T('headboard', box(y=(0.5, 2))), T('footboard'))], note='Upholstered bed; 61,972 source triangles.')
add(SC, 3, 'bed', 'wooden_bed', [
    ('mattress', ['Colcha_Plane.002'], P), ('headboard', ['bed_Plane.headboard'], L), ('footboard', ['bed_Plane.footboard'], S),
    ('frame', ['bed_Plane.frame'], S)],
    split=[ends('bed_Plane', 0.93, 0.07)], note='The bedspread covers the mattress and is taken as the mattress.')
add(SC, 4, 'bed', 'iron_bed', [
    ('mattress', ['mattress_Cube', 'Colcha_Plane.003'], P), ('headboard', ['bed_Cylinder.001.headboard'], L),
    ('footboard', ['bed_Cylinder.001.footboard'], S), ('frame', ['bed_Cylinder.001.frame'], S)],
    split=[ends('bed_Cylinder.001', 0.955, 0.045)])
add(SC, 77, 'bed', 'children_bed', [
    ('mattress', ['Cube.001'], P), ('pillow', ['Cube.002_Cube.003'], None, 'cushion'),
    ('headboard', ['Cube.headboard'], L), ('footboard', ['Cube.footboard'], S), ('posts', ['Cube.posts'], S, 'leg'),
    ('frame', ['Cube.frame'], S)],
    split=[comps('Cube', T('headboard', box(y=(0.9, 2)), box(x=(0.5, 2))), T('footboard', box(y=(-1, 0.1)), box(x=(0.5, 2))),
                 T('posts', None, box(z=(0.7, 2))), T('frame'))])
add(SC, 200, 'bed', 'hospital_bed', [
    ('mattress', ['Cube'], P), ('pillow', ['Cube.003', 'Cube.005'], None, 'cushion'),
    ('platform', ['Cube.002', 'Cube.001', 'Cylinder'], S, 'base'), ('base', ['Cube.004.base'], S),
    ('wheels', ['Cube.004.wheels'], RO, 'wheel'), ('headboard', ['Circle.006_Circle.007'], L), ('footboard', ['Circle'], S),
    ('end_rails', ['Circle.005_Circle.006', 'Circle.003_Circle.005'], H, 'handle'),
    ('side_rails', ['Circle.004', 'Circle.002', 'Circle.001'], H, 'rail')],
    split=[comps('Cube.004', T('wheels', None, box(x=(-1, 0.07), z=(-1, 0.2))), T('base'))],
    note='Hospital bed on four castors; the side guards and end bars are held (holding).')
add(SC, 211, 'bed', 'air_mattress', [
    ('mattress', ['Cube.001.body'], P), ('head_cushion', ['Cube.001.head'], None, 'cushion')],
    split=[comps('Cube.001', T('head', box(y=(0.85, 2))), T('body'))])
add(SC, 289, 'bed', 'convertible_sofa_opened', [
    ('mattress', ['Cube.001'], P), ('platform', ['Cube.platform'], S, 'base'), ('frame', ['Cube.frame'], S),
    ('legs', ['Cube.legs'], S), ('sheet', ['Colcha_Plane.001'], P, 'bedding')],
    split=[comps('Cube', T('platform', None, box(x=(0.5, 2))), T('frame', None, box(z=(0.3, 2))), T('legs'))],
    note='The sofa bed opened (the closed one is filed under sofa).')
add(SC, 344, 'bed', 'captains_bed', [
    ('mattress', ['mattress_Cube.001'], P), ('headboard', ['Cylinder.headboard'], L), ('footboard', ['Cylinder.footboard'], S),
    ('frame', ['Cylinder.frame'], S)],
    split=[ends('Cylinder', 0.955, 0.045)], note="Captain's bed: the drawers below are part of the frame mesh.")
add(SC, 345, 'bed', 'mezzanine_bed', [
    ('mattress', ['mattress_Cube.044'], P), ('pillow', ['pillow_Cube.004'], None, 'cushion'),
    ('base', ['base_Cube.011'], S), ('frame', ['Cube.009_Cube.012'], S), ('posts', ['Cube.001_Cube.002'], S, 'leg'),
    ('guard_rails', ['handrailBed_Cube.001'], None, 'rail'),
    ('desk_top', ['Cube.015_Cube.018'], P, 'top'),
    ('stairs', ['stairs_Cube.027', 'stair_Cube.034'], S, 'frame'),
    ('stair_drawers', ['drawerstairs3', 'drawerstairs2', 'drawerstair_', 'drawerstairs1', 'drawerstairs4'], R, 'drawer'),
    ('drawer_box', ['box_Cube.003'], R, 'container'), ('drawers', ['drawers_Cube'], R, 'drawer')],
    note='A loft bed over a desk, with drawer stairs.')
add(SC, 367, 'bed', 'day_bed', [
    ('mattress', ['mattress.001_Cube.004'], P), ('base', ['Cube.001_Cube.003'], S), ('rails', ['Cylinder.001'], L, 'rail'),
    ('legs', ['=Cylinder'], S)],
    note='A metal day bed: the back and end rails (leaning) and four end frames.')
add(SC, 371, 'bed', 'futon', [
    ('mattress', ['futon_Cube.002'], P), ('base', ['base_Cube.001'], S),
    ('covers', ['texturedCover_Plane.001', 'cover_Plane.002'], P, 'bedding')])

# ---------------------------------------------------------------- tables and desks
def top_cut(group, z):
    """Cut a one-piece table into the top (triangles above z) and the rest."""
    return faces(group, T('top', box(z=(z, 2))), T('base'))

add(B0, 33, 'table', 'pool_table', [
    ('bed', ['tableBed.001_Plane.003', 'tableBed_Plane.002', 'tableCushion_Plane.001', 'tableInlay.001_Circle.003',
             'tableInlay_Circle.001'], P, 'top'),
    ('rails', ['tableRail_Plane', 'tablePocketO_Cube.002', 'tablePocketI_Circle.000'], None, 'apron'),
    ('body', ['tableSide_Circle', 'tableSideCorner_Circle.004', 'tableDecor_Circle.002'], S, 'body'),
    ('legs', ['tableLeg_Cube.001', 'tableFoot_Cube.003', 'tableFootPad_Cube.004'], S),
    ('balls', [Sel(center=box(z=(0.9, 2)), extent=box(x=(-1, 0.5), y=(-1, 0.5)))], None, 'decoration')],
    note='A game table: its bed is the placement surface.')
add(B0, 49, 'desk', 'technical_table', [
    ('top', ['Bordd1.001_Plane.top'], P), ('drawing_board', ['Bordd1.001_Plane.board'], P, 'shelf'),
    ('frame', ['Bordd1.001_Plane.frame'], S), ('feet', ['Bordd1.001_Plane.feet'], S, 'foot')],
    split=[comps('Bordd1.001_Plane', T('board', box(x=(0.85, 2), z=(0.8, 2))), T('top', box(z=(0.95, 2))),
                 T('feet', box(z=(-1, 0.05))), T('frame'))],
    note='A drafting table: a work top used from one side (a desk by the taxonomy).')
add(B0, 50, 'desk', 'technical_table_tilted', [
    ('top', ['Print_board_Plane.003.body.top'], P), ('frame', ['Print_board_Plane.003.body.base', 'Print_board_Plane.003.bar'], S),
    ('feet', ['Print_board_Plane.003.feet'], S, 'foot')],
    split=[comps('Print_board_Plane.003', T('feet', box(z=(-1, 0.05))), T('bar', box(z=(0.4, 0.6)), box(y=(-1, 0.2), z=(-1, 0.3))), T('body')),
           top_cut('Print_board_Plane.003.body', 0.8)],
    note='A drafting table with a tilting top (a desk by the taxonomy).')
add(B0, 4, 'cabinet', 'bedside_cabinet', [
    ('body', ['bedside_table.001_Cube.005.body'], S), ('handles', ['bedside_table.001_Cube.005.handles'], H)],
    split=[comps('bedside_table.001_Cube.005', T('body', None, box(x=(0.5, 2))), T('handles'))],
    note='Catalog "Bedside table", but closed by two drawers over its front: a cabinet by the taxonomy. The drawers are modelled in the body.')
add(BY, 12, 'table', 'cafe_round_table', [
    ('top', ['cafe_set_mota_Circle.018.top'], P), ('column', ['cafe_set_mota_Circle.018.column'], S),
    ('base', ['cafe_set_mota_Circle.018.base'], S)],
    split=[comps('cafe_set_mota_Circle.018', T('top', box(z=(0.9, 2))), T('base', box(z=(-1, 0.05))), T('column'))])
add(BY, 14, 'table', 'cafe_table', [
    ('top', ['cafe_set_tonon_Cylinder.002.top'], P), ('base', ['cafe_set_tonon_Cylinder.002.base'], S)],
    split=[comps('cafe_set_tonon_Cylinder.002', T('top', box(z=(0.9, 2))), T('base'))])
add(BY, 22, 'table', 'glass_coffee_table', [
    ('top', ['table.top'], P), ('shelf', ['table.shelf'], P), ('frame', ['table.frame'], S)],
    split=[comps('table', T('top', box(z=(0.95, 2))), T('shelf', box(z=(0.4, 0.6)), box(z=(-1, 0.1))), T('frame'))])
add(BY, 57, 'table', 'table_tennis', [
    ('top', ['Circle_Circle.001.top'], P), ('net', ['Circle_Circle.001.net'], None, 'panel'),
    ('legs', ['Circle_Circle.001.legs'], S)],
    split=[comps('Circle_Circle.001', T('top', None, box(x=(0.9, 2))), T('net', box(x=(0.45, 0.55), z=(0.6, 2))), T('legs'))],
    note='A game table: the top is the placement surface.')
add(BY, 54, 'desk', 'simple_desk', [
    ('top', ['Desk.top'], P), ('sides', ['Desk.sides'], S, 'side'), ('modesty_panel', ['Desk.panel'], None)],
    split=[faces('Desk', T('top', box(z=(0.93, 2))), T('sides', box(x=(-1, 0.05))), T('sides', box(x=(0.95, 2))), T('panel'))],
    note='Panel desk with a modesty panel.')
add(SC, 10, 'table', 'garden_table', [('top', ['mesita_ext2_Cube.012.top'], P), ('base', ['mesita_ext2_Cube.012.base'], S, 'leg')],
    split=[top_cut('mesita_ext2_Cube.012', 0.855)])
for cid, name, group in [(26, 'black_table', 'fusta_taula_wood'), (39, 'wooden_table', 'fusta_taula_tipical')]:
    add(SC, cid, 'table', name, [('top', [group + '.top'], P), ('legs', [group + '.legs'], S)],
        split=[comps(group, T('top', box(z=(0.85, 2))), T('legs'))])
add(SC, 33, 'table', 'saloon_coffee_table', [
    ('top', ['glass2_Cube', 'table2_Cube.001.top'], P), ('shelf', ['table2_Cube.001.shelf'], P),
    ('drawer', ['table2_Cube.001.drawer'], R), ('frame', ['table2_Cube.001.frame'], S)],
    split=[comps('table2_Cube.001', T('top', box(z=(0.9, 2))), T('drawer', box(z=(0.62, 0.9), x=(0.3, 0.7))),
                 T('shelf', box(z=(0.55, 0.62)), box(x=(0.9, 2))), T('frame'))])
add(SC, 34, 'table', 'half_round_coffee_table', [
    ('top', ['Circle.000', 'Glass_Circle.001'], P), ('legs', ['Tube.001_Tube.005'], S)])
add(SC, 38, 'table', 'bistro_table', [
    ('top', ['taula_rodo_mesa_r_', 'taula_rodo_lateral_me_'], P), ('apron', ['taula_rodo_mesa_recta_'], None),
    ('legs', ['taula_rodo_metall_taula_rodo_metall_meta.legs'], S), ('rings', ['taula_rodo_metall_taula_rodo_metall_meta.rings'], None, 'stretcher')],
    split=[comps('taula_rodo_metall_', T('rings', None, box(z=(-1, 0.1))), T('legs'))])
add(SC, 61, 'table', 'office_table', [
    ('top', ['woodred_woodred.jpg_.top'], P), ('legs', ['woodred_woodred.jpg_.legs'], S), ('frame', ['alumain_'], None, 'apron')],
    split=[comps('woodred_woodred.jpg_', T('top', box(z=(0.9, 2))), T('legs'))])
add(SC, 64, 'table', 'metal_glass_table', [
    ('top', ['toptable_Cube.001'], P), ('legs', ['potes_table_Cylinder'], S), ('caps', ['potes_table.001_'], None, 'foot')])
add(SC, 66, 'table', 'glass_office_table', [
    ('top', ['Cristal_mesaPija_'], P), ('leg_frames', ['Patas_mesaPija_Cube.025.sides'], S, 'leg'),
    ('crossbar', ['Patas_mesaPija_Cube.025.bar'], None, 'stretcher')],
    split=[comps('Patas_mesaPija_', T('bar', box(x=(0.3, 0.7))), T('sides'))])
add(SC, 67, 'table', 'glass_desk_table', [('top', ['mesa_oficina_'], P), ('base', ['soporte_mesa_'], S, 'leg')],
    note='Catalog "Glass table" (file desk_table): a glass top on four legs, usable from all sides, so a table.')
add(SC, 72, 'table', 'bar_table', [
    ('top', ['table_Cube.top'], P), ('legs', ['table_Cube.legs'], S), ('feet', ['table_Cube.feet'], None, 'foot'),
    ('stretchers', ['table_Cube.stretchers'], None)],
    split=[comps('table_Cube', T('top', box(z=(0.9, 2))), T('feet', box(z=(-1, 0.03))), T('legs', None, box(z=(0.8, 2))),
                 T('stretchers'))])
add(SC, 88, 'table', 'storage_coffee_table', [
    ('top', ['Living_r_table_mod_', 'glass_plane4_', 'glass_plane_Plane.005'], P),
    ('boxes', ['box_table4_', 'box_table3_', 'box_table2_', 'box_table1_'], R, 'drawer'),
    ('legs', ['Living_r_table_Cube.legs'], S), ('aprons', ['Living_r_table_Cube.aprons'], None, 'apron')],
    split=[comps('Living_r_table_Cube', T('aprons', box(z=(0.65, 2))), T('legs'))],
    note='Coffee table with four storage trays under glass.')
add(SC, 91, 'table', 'wood_iron_coffee_table', [
    ('top', ['glass_Cube', 'woodenframe_'], P), ('legs', ['ironbase_Cylinder.002.legs'], S),
    ('frame', ['ironbase_Cylinder.002.frame'], None, 'apron')],
    split=[comps('ironbase_', T('legs', None, box(z=(0.8, 2))), T('frame'))])
for cid, name, prefix, note in [
        (93, 'alder_office_desk', 'alder_table', 'Office desk with a cut corner for the user.'),
        (94, 'pear_office_desk', 'pear_table', 'Office table sold as office furniture, 160 x 80 cm: a desk by the taxonomy.'),
        (95, 'pear_corner_desk', 'pear_table', 'Office desk with a curved cut-out for the user.'),
        (96, 'teak_corner_desk', 'teak_table', 'Office desk with a curved cut-out for the user.')]:
    add(SC, cid, 'desk', name, [('top', [Sel(center=box(z=(0.9, 2)))], P),
                                ('legs', [Sel()], S)], note=note)
add(SC, 97, 'table', 'white_kitchen_table', [('top', ['1_1'], P), ('frame', ['2_2.apron'], None, 'apron'), ('legs', ['2_2.legs'], S)],
    split=[faces('2_2', T('apron', box(z=(0.85, 2))), T('legs'))])
add(SC, 177, 'table', 'coffee_table_metal', [('top', ['Cube.003_Cube.056'], P), ('leg_frames', ['Cube.004_Cube.057'], S, 'leg')])
add(SC, 338, 'table', 'round_table', [('top', ['table_Cylinder'], P), ('legs', ['legs_Cube.001'], S)])
add(SC, 360, 'table', 'children_table', [
    ('top', ['table_Cube.002.top'], P), ('aprons', ['table_Cube.002.aprons'], None, 'apron'), ('legs', ['table_Cube.002.legs'], S)],
    split=[comps('table_Cube.002', T('top', None, box(x=(0.8, 2), y=(0.8, 2))), T('aprons', box(z=(0.8, 0.99))), T('legs'))])
add(SC, 386, 'table', 'rattan_table', [('top', ['table_Cube.001.top'], P), ('body', ['table_Cube.001.base'], S)],
    split=[top_cut('table_Cube.001', 0.995)], note='A low box table: its top face is the placement surface.')
add(SC, 290, 'desk', 'dressing_table', [
    ('top', ['top_Cube.001.top'], P), ('shelf', ['top_Cube.001.shelf'], P),
    ('riser', ['top_Cube.001.riser'], None, 'panel'), ('mirror', ['top_Cube.001.mirror', 'sweethome3d_window_mirror'], None, 'decoration'),
    ('drawers', ['top_Cube.001.drawers'], R, 'drawer'), ('legs', ['legs_Cube.004'], S),
    ('handles', ['handle_Cube.007', 'righthandle_', 'lefthandle_'], H)],
    split=[comps('top_Cube.001', T('top', box(z=(0.5, 0.58)), box(x=(0.9, 2), z=(-1, 0.03))),
                 T('shelf', box(z=(0.6, 0.64)), box(z=(-1, 0.03))), T('drawers', box(z=(-1, 0.5))),
                 T('mirror', box(y=(0.95, 2))), T('riser'))],
    note='A dressing table: sat at from one side, with drawers: a desk by the taxonomy.')
add(SC, 193, 'cabinet', 'changing_table', [
    ('mat', ['Cube.002_Cube.011'], P, 'top'), ('body', ['Cube.001.body'], S), ('handles', ['Cube.001.handles'], H)],
    split=[comps('Cube.001', T('handles', None, box(x=(-1, 0.05), z=(-1, 0.05))), T('body'))],
    note='A changing table on a chest of drawers: a cabinet by the taxonomy; the changing mat is the placement.')

# ---------------------------------------------------------------- cabinets, bookcases, shelves
# Carcass: support; top and counter: placement; doors: unlabelled (no label fits a hinged door);
# drawers: storage; handles: holding; plinth: support.
VLAD = {'cabinetBody': ('body', S, 'body'), 'middleCabinetBody': ('body', S, 'body'), 'upperCabinetBody': ('body', S, 'body'),
        'cabinetShelves': ('shelves', P, 'shelf'), 'counter': ('top', P, 'top'), 'counterBorder': ('top', P, 'top'),
        'cabinetBaseboard': ('plinth', S, 'base'), 'cabinetHandle': ('handles', H, 'handle'),
        'upperCabinetHandle': ('handles', H, 'handle')}
for cid, name, fronts, extra_groups, note in [
        (144, 'kitchen_drawers_cabinet', 'drawer', [], 'Kitchen base unit with three drawers.'),
        (145, 'kitchen_glass_door_cabinet', 'door', [], 'Kitchen wall unit with a glass door.'),
        (146, 'kitchen_oven_tower', 'door', [('oven', [Sel(name='electric_oven')], None, 'decoration')],
         'Tall kitchen unit with a built-in oven (the oven is unlabelled).'),
        (153, 'kitchen_lower_cabinet', 'door', [], 'Kitchen base unit with a drawer and a door.'),
        (154, 'kitchen_corner_cabinet', 'door', [], 'Kitchen corner base unit.'),
        (166, 'kitchen_hood_cabinet', 'door', [], 'Kitchen wall unit over a range hood (the hood is unlabelled).'),
        (172, 'kitchen_upper_cabinet', 'door', [], 'Kitchen wall unit.'),
        (173, 'kitchen_upper_corner_cabinet', 'door', [], 'Kitchen corner wall unit with a glass door and open shelves.')]:
    # The materials of each unit's one group, in the source's order of first use.
    MATS = {144: ['cabinetBody', 'cabinetDoor', 'counter', 'cabinetHandle', 'cabinetDoorBorder', 'cabinetBaseboard', 'counterBorder'],
            145: ['cabinetBody', 'cabinetPane', 'cabinetHandle', 'cabinetDoor', 'cabinetDoorBorder'],
            146: ['cabinetBody', 'cabinetHandle', 'cabinetDoor', 'cabinetDoorBorder', 'middleCabinetBody', 'upperCabinetBody',
                  'upperCabinetHandle', 'upperCabinetDoor', 'upperCabinetDoorBorder'],
            153: ['cabinetBody', 'cabinetDoor', 'counter', 'cabinetHandle', 'cabinetDoorBorder', 'cabinetBaseboard', 'counterBorder'],
            154: ['cabinetBody', 'cabinetDoor', 'counter', 'cabinetHandle', 'cabinetDoorBorder', 'cabinetBaseboard', 'counterBorder'],
            166: ['cabinetBody', 'cabinetDoor', 'cabinetHandle', 'hoodPlastic', 'hoodLight', 'hoodMetal', 'hood', 'cabinetDoorBorder'],
            172: ['cabinetBody', 'cabinetHandle', 'cabinetDoor', 'cabinetDoorBorder'],
            173: ['cabinetBody', 'cabinetPane', 'cabinetHandle', 'cabinetDoor', 'cabinetDoorBorder', 'cabinetShelves']}[cid]
    GROUP = {144: 'GC_25H', 145: 'Cube.007_Cube.008', 146: 'Cube.011_Cube.018', 153: 'GC_100L.004', 154: 'Cube.001',
             166: 'Cube.009', 172: 'Cube.006_Cube.007', 173: 'Cube.014_Cube.013'}[cid]
    parts, order = {}, []
    for m in MATS:
        if m in VLAD:
            pname, lab, sem_ = VLAD[m]
        elif m.startswith('hood'):
            pname, lab, sem_ = 'hood', None, 'decoration'
        elif fronts == 'drawer':
            pname, lab, sem_ = 'drawers', R, 'drawer'
        else:
            pname, lab, sem_ = 'doors', None, 'door'
        if pname not in parts:
            parts[pname] = [[], lab, sem_]; order.append(pname)
        parts[pname][0].append('%s.%s' % (GROUP, m))
    add(B0, cid, 'cabinet', name, [(p, parts[p][0], parts[p][1], parts[p][2]) for p in order] + extra_groups,
        split=[(GROUP, 'material')], note=note + ' One group, split by material.')
add(B0, 68, 'cabinet', 'sliding_door_wardrobe', [
    ('body', ['Box_Plane'], S), ('door_left', ['Door.001_Plane.006'], None, 'door'), ('door_right', ['Door.000_Plane.003'], None, 'door'),
    ('rail', ['Fasteners_Plane.001'], None, 'rail')])
add(B0, 122, 'cabinet', 'modern_vanity', [
    ('body', ['Cabinet_Cube.001'], S), ('basin', ['Sink_Sink_Top'], P, 'top'), ('handles', ['Handles_Cylinder.001'], H),
    ('tap', ['Faucet_Cube', 'Drain_Cylinder.004'], None, 'decoration')])
add(B0, 165, 'cabinet', 'sink_cabinet', [
    ('body', ['GC_100L.003_Cube.002'], S), ('sink', ['Cube.002_Cube.003'], R, 'container'),
    ('tap', ['Cylinder.001', 'sweethome3d_opening_on_hinge_1_Cylinder', 'sweethome3d_opening_on_hinge_2_Cylinder',
             'sweethome3d_hinge_1_Plane', 'sweethome3d_hinge_2_Plane'], None, 'decoration')],
    note='Kitchen sink unit: the basin is a container.')
add(BY, 33, 'cabinet', 'kitchen_drawers_unit', [
    ('body', [Sel(name='Base-unit-Box')], S), ('top', [Sel(name='Worktop'), Sel(name='Plane.014')], P),
    ('drawers', [Sel(name='Door-and-Drawers')], R, 'drawer'), ('handles', [Sel(name='Handle'), Sel(name='Sphere')], H)])
add(BY, 34, 'cabinet', 'kitchen_island', [
    ('body', [Sel(name='Island-Panel')], S), ('top', [Sel(name='Worktop')], P), ('plinth', [Sel(name='trim')], S, 'base'),
    ('fronts', [Sel(name='Cube.050')], None, 'door'), ('handles', [Sel(name='Handle')], H)],
    note='A kitchen island: a base unit with a work top, used from all sides.')
for cid, name in [(36, 'kitchen_base_unit'), (38, 'kitchen_small_base_unit')]:
    add(BY, cid, 'cabinet', name, [
        ('body', [Sel(name='Base-unit-Box')], S), ('top', [Sel(name='Worktop'), Sel(name='Plane.0')], P),
        ('doors', [Sel(name='Door-and-Drawers')], None, 'door'), ('handles', [Sel(name='Handle')], H)])
for cid, name in [(39, 'kitchen_small_wall_unit'), (41, 'kitchen_wall_unit'), (70, 'kitchen_glass_wall_unit')]:
    add(BY, cid, 'cabinet', name, [
        ('body', [Sel(name='Top-Right-box'), Sel(name='Top-Left-box'), Sel(name='Cube.006_')], S),
        ('shelves', [Sel(name='Cube.00', extent=box(x=(0.5, 2), z=(-1, 0.05)), optional=True)], P, 'shelf'),
        ('trims', [Sel(name='trim')], None, 'panel'), ('doors', [Sel(name='Doors')], None, 'door'),
        ('handles', [Sel(name='Handle')], H)])
add(BY, 63, 'cabinet', 'wardrobe_drawers', [
    ('body', ['Wardrobe'], S), ('door_left', ['Anta'], None, 'door'), ('door_right', ['Anta.001'], None, 'door'),
    ('drawers', ['Drawer', 'Drawer.001'], R), ('handles', [Sel(name='Circle')], H)],
    symmetry=[['door_left', 'door_right']])
add(BY, 135, 'cabinet', 'wardrobe_mirror', [
    ('body', ['Cube_Cube.001', 'Plane'], S), ('shelves', [Sel(name='Plane.00', extent=box(z=(-1, 0.02)))], P, 'shelf'),
    ('divider', ['Plane.006_Plane.011'], S, 'side'), ('drawer', ['Cube.001_Cube.002'], R),
    ('rail', ['Cylinder_Cylinder.001'], HG), ('doors', [Sel(name='Cylinder.00'), Sel(name='Plane.00')], None, 'door'),
    ('mirror', ['sweethome3d_window_mirror'], None, 'decoration')],
    note='Wardrobe with a clothes rail (hanging), shelves and a drawer.')
add(BY, 53, 'cabinet', 'safe', [
    ('body', ['Box_Cube'], R, 'body'), ('door', ['Door_Cube.001'], None), ('handles', [Sel(name='Handle')], H),
    ('lock', ['Lock_Cylinder.008'], H, 'handle'),
    ('fittings', [Sel(name='Hinge'), Sel(name='Bar'), Sel(name='Rivet'), Sel(name='Plaque')], None, 'decoration')],
    note='A safe: a small cabinet closed by a door; its body is the container.')
add(BY, 75, 'cabinet', 'chest_of_drawers', [('body', ['=Cube'], R, 'body'), ('handles', [Sel(name='Circle')], H)],
    note='Catalog "Chest": a chest of drawers (six drawers modelled in one body, labelled storage).')
add(SC, 5, 'cabinet', 'wardrobe_five_doors', [('body', ['wardrobe_Cube.025'], S), ('handles', [Sel(name='tira_armario')], H)],
    note='The doors are modelled in the body.')
add(SC, 46, 'cabinet', 'office_filing_cabinet', [
    ('body', ['oficina_armario_Cube.161.body'], S), ('fronts', ['oficina_armario_Cube.161.fronts'], R, 'drawer'),
    ('feet', ['oficina_armario_Cube.161.feet'], S, 'foot')],
    split=[comps('oficina_armario_Cube.161', T('feet', box(z=(-1, 0.05))), T('body', None, box(x=(0.9, 2), z=(0.9, 2))),
                 T('fronts'))],
    note='Catalog "Box" (office): a storage wall of drawer and door fronts, a cabinet by the taxonomy.')
add(SC, 73, 'cabinet', 'bathroom_vanity', [
    ('body', ['base_Cube.002', 'trav_1_Cube.016', 'trim_Cube.003'], S), ('top', ['marble_Cube.001'], P),
    ('basin', ['sink_Cube'], R, 'container'), ('shelves', [Sel(name='shelf'), Sel(name='Shelf')], P, 'shelf'),
    ('doors', ['left_door_cabinet_Cube.021', 'right_door_cabinet_Cube.020'], None, 'door'),
    ('drawers', [Sel(name='drawer_Cube')], R, 'drawer'), ('handles', [Sel(name='handle')], H),
    ('legs', ['legs_Cylinder.006'], S, 'foot'),
    ('tap', ['faucet.001_Circle', 'cover.001_Sphere.001'], None, 'decoration')],
    drop=['mirror_frame_Cube.024', 'g sweethome3d_window_mirror_Cube.025'],
    note='The wall mirror above the vanity is left out (it does not touch the vanity).')
add(SC, 80, 'cabinet', 'double_vanity', [
    ('body', ['vanitybase_Cube.001', 'woodtape_Cube.002'], S), ('top', ['marble_Circle_marble'], P),
    ('basins', [Sel(name='sink')], R, 'container'), ('doors', [Sel(name='door')], None, 'door'),
    ('drawers', [Sel(name='drawer', extent=box(x=(0.1, 2)))], R, 'drawer'),
    ('handles', [Sel(name='handle'), Sel(name='handtobel')], H),
    ('mirror', [Sel(name='mirror')], None, 'decoration'),
    ('taps_and_lights', [Sel()], None, 'decoration')])
add(SC, 45, 'cabinet', 'office_cabinet', [
    ('body', ['oficina_armario_Cube.000'], S), ('glass_door', ['glass_Cube'], None, 'door'),
    ('contents', ['archivadores_Cube.001', 'libros_oficina_Cube.015'], None, 'decoration'),
    ('handles', ['Handles_oficina_armario_Cube.014'], H)],
    note='Catalog "Bookcase" (office), but closed by doors over most of its front: a cabinet by the taxonomy.')
add(SC, 27, 'bookcase', 'dining_room_display', [
    ('top', ['top_Cube.007'], P), ('shelves', ['shelves_Cube.008'], P, 'shelf'),
    ('left_unit', ['left_doors_Cube.005'], S, 'body'), ('right_unit', ['right_doors_Cube.002'], S, 'body'),
    ('low_unit', ['principal_Cube'], R, 'body'), ('glass_doors', [Sel(name='glas')], None, 'door'),
    ('handles', [Sel(name='handle')], H)],
    symmetry=[['left_unit', 'right_unit']],
    note='Catalog "Bookcase": glass-door shelving units around an open niche and shelves.')
add(BY, 121, 'bookcase', 'bookcase_doors', [
    ('sides', ['closet_Plane.000.carcass.sides'], S, 'side'), ('boards', ['closet_Plane.000.carcass.boards'], P, 'shelf'),
    ('doors', ['closet_Plane.000.doors'], None, 'door')],
    split=[comps('closet_Plane.000', T('carcass', None, box(x=(0.9, 2))), T('doors')),
           faces('closet_Plane.000.carcass', T('sides', box(x=(-1, 0.0255))), T('sides', box(x=(0.9745, 2))), T('boards'))],
    note='Open bookcase with three low doors; the boards (and the back) are one mesh, labelled placement.')
add(B0, 174, 'shelf', 'open_corner_shelves', [('shelves', ['Cube.012_Cube.010.boards'], P, 'shelf'),
                                               ('side', ['Cube.012_Cube.010.side'], S)],
    split=[faces('Cube.012_Cube.010', T('side', box(x=(0.9, 2))), T('boards'))],
    note='Open end shelves of a kitchen wall: boards on one side panel.')

# ---------------------------------------------------------------- stools and benches
add(B0, 45, 'chair', 'bar_stool_with_back', [
    ('seat', ['Stoll1.001_Cylinder.seat'], SIT), ('back', ['Stoll1.001_Cylinder.back'], L),
    ('foot_ring', ['Stoll1.001_Cylinder.ring'], None, 'footrest'), ('frame', ['Stoll1.001_Cylinder.frame'], S, 'leg')],
    split=[comps('Stoll1.001_Cylinder', T('back', box(z=(0.8, 2))), T('seat', box(z=(0.7, 0.8)), box(z=(-1, 0.05))),
                 T('ring', box(z=(0.15, 0.25)), box(z=(-1, 0.05))), T('frame'))],
    note='Catalog "Stool", but it has a back rest: a (bar) chair by the taxonomy.')
add(B0, 168, 'stool', 'bar_stool', [
    ('seat', ['Cube.028_Cube.029.seat'], SIT), ('legs', ['Cube.028_Cube.029.legs'], S),
    ('rungs', ['Cube.028_Cube.029.rungs'], None, 'stretcher')],
    split=[comps('Cube.028_Cube.029', T('seat', box(z=(0.9, 2))), T('legs', None, box(z=(0.5, 2))), T('rungs'))])
add(BY, 28, 'stool', 'green_stool', [
    ('seat', ['Circle.001.seat'], SIT), ('legs', ['Circle.001.legs'], S), ('feet', ['Circle.001.feet'], None, 'foot')],
    split=[comps('Circle.001', T('seat', box(z=(0.85, 2))), T('feet', box(z=(-1, 0.05))), T('legs'))])
add(SC, 145, 'stool', 'pouf', [('seat', ['Sphere.seat'], SIT), ('base', ['Sphere.base'], S)],
    split=[faces('Sphere', T('seat', box(z=(0.505, 2))), T('base'))],
    note='A bean-bag pouf: a seat for one without a back (a stool by the taxonomy); cut at half height into seat and base.')
add(B0, 159, 'bench', 'piano_bench', [
    ('seat', ['Piano_Bench_Piano_Bench_Mesh.seat'], SIT), ('buttons', ['Piano_Bench_Piano_Bench_Mesh.buttons'], None, 'decoration'),
    ('frame', ['Piano_Bench_Piano_Bench_Mesh.frame'], S, 'leg')],
    split=[comps('Piano_Bench_Piano_Bench_Mesh', T('seat', box(z=(0.8, 2)), box(x=(0.5, 2))),
                 T('buttons', box(z=(0.9, 2)), box(x=(-1, 0.05))), T('frame'))],
    note='One group of 19k triangles: the cushioned seat, its buttons and the frame are components.')
add(BY, 86, 'bench', 'abdominal_bench', [
    ('pads', ['Cube.031_Cube.047', 'Cube.032_Cube.048'], SIT, 'seat'),
    ('foot_rollers', ['Cylinder.121_Cylinder.141', 'Cylinder.122_Cylinder.142'], None, 'footrest'),
    ('handles', ['Cylinder.120_Cylinder.140', 'Cylinder.119_Cylinder.139'], H), ('base', ['Cube.025_Cube.041'], S),
    ('frame', [Sel()], S)],
    note='A training bench (a long backless seat): the pads are the seat.')

# ---------------------------------------------------------------- boxes, baskets, vases
add(B0, 71, 'box', 'ammo_box', [('box', ['amobox_Cube.001.body'], R, 'body'), ('lid', ['amobox_Cube.001.lid'], None)],
    split=[faces('amobox_Cube.001', T('lid', box(z=(0.805, 2))), T('body'))])
add(B0, 72, 'box', 'barrel', [('body', ['Cylinder.staves'], R), ('hoops', ['Cylinder.hoops'], None, 'decoration')],
    split=[comps('Cylinder', T('staves', None, box(z=(0.9, 2))), T('hoops'))],
    note='A barrel: a closed container (a box by the taxonomy).')
add(B0, 73, 'box', 'crate', [('walls', ['Cube.001_Cube.012.walls'], R, 'side'), ('bottom', ['Cube.001_Cube.012.bottom'], R, 'base'),
                             ('runners', ['Cube.001_Cube.012.runners'], S, 'foot')],
    split=[comps('Cube.001_Cube.012', T('runners', box(z=(-1, 0.03))), T('bottom', box(z=(-1, 0.1))), T('walls'))])
add(B0, 105, 'box', 'plastic_box', [('box', ['Box_Mesh.body'], R, 'body'), ('handles', ['Box_Mesh.handles'], H)],
    split=[comps('Box_Mesh', T('body', None, box(x=(0.9, 2))), T('handles', box(z=(0.505, 0.8))), T('body'))])
add(BY, 73, 'box', 'bread_box', [('box', ['panera_Cylinder.002'], R, 'body'),
                                 ('bread', ['Sphere.002', 'Sphere.004', 'Sphere.003'], None, 'decoration')])
add(SC, 174, 'box', 'cardboard_box', [('box', ['Cube_Cube.001'], R, 'body'), ('tape', ['Plane.001', '=Plane'], None, 'decoration')])
add(SC, 180, 'box', 'open_cardboard_box', [('box', ['Cube_Cube.001.body'], R, 'body'), ('flaps', ['Cube_Cube.001.flaps'], None, 'lid'),
                                           ('tape', ['Plane.001'], None, 'decoration')],
    split=[faces('Cube_Cube.001', T('flaps', box(z=(0.72, 2))), T('body'))])
add(B0, 98, 'cabinet', 'locker', [
    ('body', ['Cube.mainLockerBody'], R, 'body'), ('lock', ['Cube.LockHousing'], H, 'handle'), ('trim', ['Cube.Material'], None, 'decoration')],
    split=[('Cube', 'material')], note='A small locker: a cabinet closed by a door (modelled in the body).')
add(B0, 115, 'basket', 'waste_basket', [('bin', ['Cylinder.004.body'], R, 'container'), ('rim', ['Cylinder.004.rim'], H, 'handle')],
    split=[faces('Cylinder.004', T('rim', box(z=(0.805, 2))), T('body'))],
    note='A waste-paper basket: an open container; its slotted rim is gripped to carry it.')
add(B0, 17, 'vase', 'flower_box', [
    ('box', ['Cube.309_Cube.303.Blumenkasten', 'Cube.309_Cube.303.Window_Frame_Dark'], R, 'container'),
    ('soil', ['Cube.309_Cube.303.Erde'], None, 'decoration'),
    ('flowers', ['Cube.309_Cube.303.Blume_Weiss', 'Cube.309_Cube.303.Blume_Staub', 'Cube.309_Cube.303.Blume_Dotter',
                 'Cube.309_Cube.303.Blume_Blatt'], None, 'decoration')],
    split=[('Cube.309_Cube.303', 'material')], note='A window flower box (a planter: a vase by the taxonomy); 60,886 source triangles.')
add(B0, 160, 'vase', 'plant_box', [
    ('box', ['Cube.001', 'Cube.002'], R, 'container'), ('feet', ['Cube.003', '=Cube'], S, 'leg'),
    ('soil', ['Cube.004'], None, 'decoration'), ('plant', ['Sapling_objArch310.000'], None, 'decoration')],
    note='A planter on two legs (a vase by the taxonomy).')
add(BY, 83, 'vase', 'utensils_pot', [('pot', ['bol.001_Circle.018_Material.007'], R, 'container'),
                                     ('utensils', ['Cube.002_Cube.032_Material.023', 'Cube_Cube.031_Material.023'], None, 'decoration')])

# ---------------------------------------------------------------- racks and hangers
add(B0, 59, 'drying_rack', 'towel_rail', [('rail', ['towel_bar_Cube.016'], HG), ('towel', ['towel_beneath_window_Plane.013'], None, 'decoration')],
    note='A wall towel rail (a drying rack by the taxonomy).')
add(SC, 51, 'drying_rack', 'towel_rack', [('rack', ['A_estanteria_metal_Cylinder.003'], HG, 'rail'),
                                          ('towel', ['A_toalla_blanc_Mesh'], None, 'decoration')],
    note='A wall towel rack: it stands only against a wall.')
add(SC, 190, 'hanger', 'wall_hanger', [('hooks', ['Cube_Cube.001.hangers'], HG, 'hook'), ('base', ['Cube_Cube.001.white-base'], S)],
    split=[('Cube_Cube.001', 'material')], note='A wall strip with four hooks.')
add(BY, 67, 'hanger', 'wire_coat_hanger', [('hook', ['coathanger.hook'], HG), ('bar', ['coathanger.body'], HG, 'rail')],
    split=[faces('coathanger', T('hook', box(z=(0.705, 2))), T('body'))], note='A wire coat hanger: the hook and the shoulders both hang.')

# ---------------------------------------------------------------- rolling and rocking
add(BY, 66, 'wheelchair', 'wheelchair', [
    ('seat', ['22_22'], SIT), ('back', ['21_21'], L), ('push_handles', ['37_37', '38_38'], H, 'handle'),
    ('wheels', ['%d_%d' % (k, k) for k in range(1, 21)], RO, 'wheel'),
    ('castors', ['%d_%d' % (k, k) for k in range(29, 35)], RO, 'wheel'),
    ('frame', ['%d_%d' % (k, k) for k in [23, 24, 25, 26, 27, 28, 35, 36, 39, 40, 41, 42, 43, 44]], S)],
    note='44 groups merged into seat, back, push handles, two wheels with their spokes, castors and frame.')
add(B0, 123, 'rocking_chair', 'spring_rider', [
    ('body', ['Motorbike.red', 'Motorbike.blue'], SIT, 'seat'), ('handles', ['Motorbike.yellow'], H, 'handle'),
    ('spring', ['Motorbike.grey2', 'Motorbike.grey3'], RK, 'rocker'), ('base', ['Motorbike.darkGrey'], S)],
    split=[('Motorbike', 'material')],
    note='Catalog "Motorbike": a playground spring rider shaped as a motorbike; the spring rocks it (filed under rocking_chair, as the rocking horse).')
add(SC, 373, 'bed', 'hammock', [
    ('net', ['Plane.001_Plane.002'], P, 'mattress'), ('spreaders', ['=Plane', 'Plane.002_Plane.004'], None, 'frame'),
    ('ropes', [Sel(name='chain'), Sel(name='hooks')], HG, 'rail'), ('stand', ['wood_Circle'], S, 'frame')],
    note='A hammock on its stand: a surface to lie on (a bed by the taxonomy); the ropes and hooks hang it.')
add(BY, 118, 'desk', 'workbench', [
    ('top', ['Top_Cube', 'Top.001_Cube.018'], P), ('shelf', ['Top.002_Cube.017'], P), ('pegboard', ['Pegboard_Cube.016'], HG, 'panel'),
    ('frame', [Sel()], S)],
    note='A workbench with a pegboard: a work top used from one side (a desk by the taxonomy); tools hang on the pegboard.')
