#!/usr/bin/env python3
"""The Sweet Home 3D decision table: which catalog models become library shapes, and how
(category, name, parts with their groups, labels and semantic names, splits, drops,
symmetry). Read by gen_sh3d.py; see data/annotations/README.md.

Entry: (library, catalog id): (category, name, parts, extra)
  parts: [(part name, [group refs], label)] or [(part name, [group refs], label, semantic)];
    the semantic name defaults to semantic.sem(part name, category).
  extra: split=[(group, by)] or [(group, by, into)], by 'material' | 'components' | 'faces',
    into=[(piece, center box or None, extent box or None)] (boxes from box(): normalised
    file coordinates, x 0 = left, y 0 = front, z 0 = floor); drop=[groups];
    symmetry=[[part names]]; max_triangles=N; note='...'.
"""

def box(x=(-1, 2), y=(-1, 2), z=(-1, 2)):
    """A box in normalised file coordinates (unbounded axes by default)."""
    return [[x[0], y[0], z[0]], [x[1], y[1], z[1]]]


class Sel:
    """Group references by position (expanded by gen_sh3d.py into explicit names): every
    group (or split piece) not used by an earlier part whose normalised bounding-box centre
    is in `center`, whose normalised extent is in `extent` and whose name contains `name`
    (None: anything). A part whose references are all optional selectors that match nothing
    is left out."""
    def __init__(self, center=None, extent=None, name=None, optional=False):
        self.center, self.extent, self.name, self.optional = center, extent, name, optional


def comps(group, *targets):
    """Split `group` by connected component into the pieces `targets` (tgt(...), first match)."""
    return (group, 'components', list(targets))


def faces(group, *targets):
    """Split `group` triangle by triangle (by centroid) into the pieces `targets`."""
    return (group, 'faces', list(targets))


def tgt(name, center=None, extent=None):
    """A split target: the piece `name` takes components (or triangles) whose centre is in
    the box `center` and whose extent is in the box `extent` (None: anything)."""
    return (name, center, extent)

S, P, L, T, H, R, RO, RK, HG, N = ('support', 'placement', 'leaning', 'sitting', 'holding', 'storage',
                                   'rolling', 'rocking', 'hanging', None)
B0, SC, BY = 'BlendSwap-CC-0', 'Scopia', 'BlendSwap-CC-BY'
LICENCE = {B0: 'CC0-1.0', SC: 'CC-BY-3.0', BY: 'CC-BY-3.0'}

# (library, catalog id): (category, name, parts[(name, [groups], label)], extra)
# extra: split=[(group, by)], drop=[groups], symmetry=[[names]], note
TABLE = {
 (B0, 138): ('handcart', 'wheelbarrow', [('wheel', ['Wheel_', 'WheelHub_'], RO), ('barrow', ['Barrow'], R),
    ('handles', ['Handles'], H)], dict(drop=['BottomScrew'])),
 (B0, 26): ('chair', 'oak_chair', [('legs', ['Circle.011'], S), ('seat', ['Plane.002'], T), ('back', ['Cube.001'], L),
    ('stretcher_back', ['Circle.010'], N), ('stretcher_middle', ['Circle.009'], N), ('stretcher_left', ['Circle.008'], N),
    ('stretcher_right', ['Circle.003'], N)], dict(symmetry=[['stretcher_left', 'stretcher_right']],
    note='Plane.002 is seat board plus back panel; the back slats are Cube.001.')),
 (B0, 79): ('chair', 'silla_blanca', [('legs', ['Plane.001'], S), ('back_shell', ['Plane'], L), ('seat', ['Cube'], T)], {}),
 (B0, 93): ('chair', 'chair', [('leg_front_left', ['obj_47'], S), ('leg_front_right', ['obj_45'], S), ('leg_back_left', ['obj_43'], S),
    ('leg_back_right', ['obj_46'], S), ('seat', ['obj_44'], T)],
    dict(symmetry=[['leg_back_left', 'leg_back_right', 'leg_front_left', 'leg_front_right']], note='Seat and back are one group (obj_44).')),
 (B0, 101): ('chair', 'antique_chair', [('seat', ['Zitting'], T), ('back_legs', ['Achterpoten'], S), ('back', ['Leuning'], L),
    ('front_legs', ['Voorpoten'], S)], {}),
 (B0, 114): ('chair', 'chair2', [('frame', ['structure'], S), ('seat', ['chaise'], T)], dict(note='chaise is seat plus back.')),
 (B0, 143): ('chair', 'design_chair', [('cushion', ['zidle.design.polstare'], T), ('legs', ['zidle.desig.noh'], S),
    ('shell', ['zidle.desig.sedak'], L)], {}),
 (B0, 171): ('chair', 'thonet', [('seat_ring', ['BezierCircle.001'], N), ('frame', ['BezierCurve.001'], S), ('seat', ['Circle_Circle.003'], T)],
    dict(note='The bentwood frame includes the back; no separate leaning part.')),
 (B0, 108): ('chair', 'chair_with_cushion', [('top_rail', ['Chair5_'], L), ('front_apron', ['Chair5.003'], N), ('back_apron', ['Chair5.002'], N),
    ('back_cross_rail', ['Chair5.001'], N), ('back_leg_right', ['Chair4.003'], S), ('back_leg_left', ['Chair4_'], S),
    ('front_leg_left', ['Chair4.002'], S), ('front_leg_right', ['Chair4.001'], S), ('stretcher_left', ['Chair2.003'], N),
    ('stretcher_right', ['Chair2.002'], N), ('side_apron_right', ['Chair2.001'], N), ('side_apron_left', ['Chair2_'], N),
    ('seat_board', ['Chair1_'], T), ('trim', ['Chair3_'], N), ('back_slat_1', ['Chair6_'], L), ('back_slat_2', ['Chair7_'], L),
    ('cushion', ['Cushion'], T)], dict(symmetry=[['back_leg_left', 'back_leg_right'], ['front_leg_left', 'front_leg_right'],
    ['side_apron_left', 'side_apron_right'], ['stretcher_left', 'stretcher_right']])),
 (B0, 27): ('table', 'oak_table', [('feet', ['Cube_Cube.001'], S), ('pedestal', ['Circle.001'], S), ('top', ['Circle'], P)], {}),
 (B0, 48): ('table', 'table_with_tablecloth', [('top', ['Plateau'], P), ('column', ['Pied'], S), ('base', ['Socle'], S),
    ('tablecloth', ['1_4'], N)], {}),
 (B0, 134): ('table', 'long_table', [('top_front', ['Table_Untitled'], P), ('top_back', ['Table.016'], P),
    ('leg_right_front', ['Table.015'], S), ('leg_right_back', ['Table.012'], S), ('leg_left_back', ['Table.009'], S),
    ('leg_left_front', ['Table.006'], S), ('foot_rail_right', ['Table.014'], N), ('foot_rail_left', ['Table.008'], N),
    ('peg_right_front', ['Table.013'], N), ('peg_right_back', ['Table.011'], N), ('peg_left_back', ['Table.007'], N),
    ('peg_left_front', ['Table.005'], N), ('top_rail_right', ['Table.010'], N), ('top_rail_left', ['Table.004'], N),
    ('stretcher', ['Table.003'], N), ('brace_right', ['Table.002'], N), ('brace_left', ['Table.001'], N)],
    dict(symmetry=[['leg_left_back', 'leg_left_front', 'leg_right_back', 'leg_right_front'], ['top_back', 'top_front'],
    ['foot_rail_left', 'foot_rail_right'], ['top_rail_left', 'top_rail_right'], ['brace_left', 'brace_right']])),
 (B0, 75): ('desk', 'desk', [('desk_body', ['Desk_desk_main'], P), ('upper_frame', ['Contour'], N), ('rails', ['bus_Szyny'], N),
    ('handles', ['Handles'], H)],
    dict(note='Group Ramka_Ksztalt holds only 2-vertex faces (no triangles); the importer ignores groups without triangles.')),
 (B0, 152): ('desk', 'lb_desk', [('top', ['DeskTop'], P), ('top_frame', ['LegsTop'], N), ('legs_back', ['Legs2'], S),
    ('legs_front', ['Legs1'], S), ('feet', ['LegsCup', 'LegsBottom', 'Feet'], S), ('modesty_panel', ['BackDesk'], N),
    ('back_frame', ['Frame1', 'Frame2', 'Circle.001', 'Circle.002', 'Circle.003', 'Circle.004'], N),
    ('cable_port', ['CableHole', 'CableCover'], N)], {}),
 (B0, 39): ('shelf', 'shelves', [('top', ['Cube.009'], P), ('bottom', ['Cube.008'], P), ('shelf', ['Cube.012'], P),
    ('side_right', ['Cube.011'], S), ('side_left', ['Cube.010'], S), ('divider_lower', ['Cube.014'], S), ('divider_upper', ['Cube.013'], S),
    ('drawer', ['Cube.018'], R), ('box_left', ['Cube.017'], R), ('box_right', ['Cube.020'], R), ('knob_left', ['Cylinder.001'], H),
    ('knob_right', ['Cylinder'], H)], dict(symmetry=[['side_left', 'side_right']])),
 (B0, 61): ('shelf', 'vertical_shelves', [('drawer_upper', ['Cube.016'], R), ('drawer_lower', ['Cube.015'], R),
    ('side_right', ['Cube.003'], S), ('side_left', ['Cube.002'], S), ('top', ['Cube.001'], P), ('bottom', ['Cube'], P),
    ('shelf_4', ['Cube.007'], P), ('shelf_3', ['Cube.006'], P), ('shelf_2', ['Cube.005'], P), ('shelf_1', ['Cube.004'], P)],
    dict(symmetry=[['side_left', 'side_right']])),
 (B0, 6): ('bookcase', 'bookcase', [('glass', ['Plane'], N), ('door_frame', ['Cube.011'], N), ('carcass', ['Cube.006'], S),
    ('back_panel', ['Cube.014'], N), ('handle', ['BezierCurve_Mesh'], H), ('plinth', ['Cube.001'], S)],
    dict(note='Glass-door bookcase; the inner shelves are part of the carcass group, so no placement part.')),
 (B0, 103): ('bench', 'bench', [('frame', ['Structure'], S), ('seat', ['Bench'], T)], {}),
 (B0, 52): ('tv_bench', 'television_cabinet', [('screw_caps', ['zaslepki', 'Sphere.001', 'Sphere'], N), ('door_right', ['doors.002'], N),
    ('door_left', ['doors.001'], N), ('back_panel', ['back_vhsDVD'], N), ('post', ['flashy_supporter'], S),
    ('media_shelf_4', ['dvd_vhs_flats.004'], P), ('media_shelf_3', ['dvd_vhs_flats.003'], P), ('media_shelf_2', ['dvd_vhs_flats.002'], P),
    ('media_shelf_1', ['dvd_vhs_flats.001'], P), ('media_side', ['DVD_VHS_holder'], S), ('tv_shelf', ['tv_support_flat'], P),
    ('tv_shelf_walls', ['tv_support_Walls'], N), ('low_supports', ['L.P._supports'], N), ('low_body', ['low_part'], S),
    ('legs', ['noga'], S)], dict(symmetry=[['door_left', 'door_right']], note='Doors are unlabelled (as IKEA doors/covers).')),
 (B0, 74): ('cabinet', 'cupboard', [('body', ['Cupboard'], S), ('drawer_lower', ['Lower_Vertical'], R), ('drawer_upper', ['Upper_Vertical'], R)], {}),
 (B0, 87): ('crib', 'baby_rocking_bed', [('end_frame_back', ['Cube.002'], S), ('end_frame_front', ['Cube'], S),
    ('mattress', ['Cube.007'], P), ('bottom_board', ['Plane.001'], N), ('side_rail_left', ['Cube.006'], S), ('side_rail_right', ['Cube.003'], S),
    ('side_bars_left', ['Cube.005'], N), ('side_bars_right', ['Cube.004'], N)],
    dict(symmetry=[['end_frame_back', 'end_frame_front'], ['side_rail_left', 'side_rail_right'], ['side_bars_left', 'side_bars_right']],
    note='The rockers are part of the two end frames (not separate groups); mattress labelled placement (no lying label).')),
 (B0, 8): ('rocking_chair', 'rocking_horse', [('rocker_left', ['BezierCurve.001'], RK), ('rocker_right', ['BezierCurve'], RK),
    ('body', ['BezierCurve.002'], T), ('side_panel_left', ['BezierCurve.004'], S), ('side_panel_right', ['BezierCurve.005'], S),
    ('decor_left', ['BezierCurve.003'], N), ('decor_right', ['BezierCurve.006'], N), ('handle', ['Cylinder.002'], H),
    ('peg', ['Cylinder.003'], N), ('rocker_bar_front', ['Cylinder.001'], N), ('rocker_bar_back', ['Cylinder'], N)],
    dict(symmetry=[['rocker_left', 'rocker_right'], ['side_panel_left', 'side_panel_right']],
    note='A rocking toy horse, not a rocking chair: filed under rocking_chair (closest category; no toy category). Used as the hand-labelled unknown object.')),
 (B0, 42): ('stool', 'silla2', [('back_bar', ['BezierCurve.001'], N), ('foot_ring', ['BezierCurve'], N), ('seat', ['silla.001'], T),
    ('legs', ['3_Cylinder'], S), ('back', ['silla_Mesh'], L)], dict(note='Catalog category Stool; a high stool with a small back.')),
 (SC, 9): ('bench', 'little_bank', [('light', ['bancoluz.001_Cube_'], N), ('seat', ['maderas_banco'], T), ('base', ['bancoluz.001_Cube.001'], S)], {}),
 (SC, 12): ('bench', 'wood_bank', [('seat', ['wood_Cube'], T), ('base', ['base_banco'], S)], dict(note='Seat and back slats are one group.')),
 (SC, 29): ('chair', 'chair3', [('back_cushion', ['cadiregro2_silla'], L), ('frame', ['cadiregro2_metall'], S), ('seat', ['cadiregroe_silla'], T)], {}),
 (SC, 30): ('chair', 'chair4', [('cushion', ['coixi_cadira'], T), ('frame', ['fusta_taula'], S)], {}),
 (SC, 62): ('chair', 'tubular_chair', [('shell', ['chair_back'], T), ('frame', ['chair_sop'], S)], dict(note='The shell is seat plus back.')),
 (SC, 126): ('chair', 'baby_high_chair', [('seat', ['Cube.002'], T), ('frame', ['Cube.001'], S), ('tray', ['Cube'], P)], {}),
 (SC, 71): ('chair', 'bar_chair', [('seat', ['wood_stool.seat'], T), ('legs', ['wood_stool.legs'], S), ('back', ['stool_support'], L),
    ('foot_rest', ['stool_link'], N)],
    dict(split=[('wood_stool', 'faces', [('seat', [[-1, -1, 0.655], [2, 2, 2]], None), ('legs', None, None)])],
         note='The seat and its legs are one group, cut below the seat board.')),
 (SC, 84): ('desk', 'kids_wooden_desk', [('desk_body', ['table_Cube'], P), ('pull_out_board', ['suf_'], P), ('guide', ['guide_'], N),
    ('runner_wheels', ['little_wheel.001', 'little_wheel_'], N), ('drawer_upper', ['Cube.001'], R), ('drawer_lower', ['Cube.002'], R),
    ('handle_upper', ['Plane_Plane'], H), ('handle_lower', ['Plane.001'], H), ('wheel_support', ['wheel_support'], N)], {}),
 (SC, 82): ('desk', 'kids_desk_table', [('handles', ['handles_'], H), ('desk_body', ['table_Cube'], P)], {}),
 (SC, 83): ('shelf', 'kids_shelves', [('handle_right', ['handles2'], H), ('shelves', ['Shelves'], P), ('handle_left', ['handles.001'], H)],
    dict(symmetry=[['handle_left', 'handle_right']], note='Carcass and boards are one group.')),
 (SC, 85): ('stool', 'kitchen_stool', [('seat', ['leather_stool', 'base_stool'], T), ('foot_rest', ['foot_stool'], N), ('legs', ['stool_legs'], S)], {}),
 (SC, 187): ('stroller', 'stroller', [('wheels', ['Torus.001.beige-wheels'], RO), ('handle', ['Torus.001.black-rubber'], H),
    ('frame', ['Torus.001.Aluminum'], S), ('fittings', ['Torus.001.black-plastic'], N), ('seat', ['Torus.000'], T),
    ('hood', ['Circle'], N), ('basket', ['Plane'], R), ('bag', ['Cube'], R), ('strap', ['BezierCurve_Mesh'], N)],
    dict(split=[('Torus.001', 'material')], note='Frame, wheels and handle are one group, split by material.')),
 (SC, 182): ('scooter', 'kick_scooter', [('wheel_front', ['Torus.001'], RO), ('wheel_back', ['Torus.003'], RO), ('front_hub', ['Torus.000'], N),
    ('brake', ['Torus.002'], N), ('deck', ['Cube_Cube.002'], S), ('steering', ['Cylinder'], H), ('stem_clamp', ['Cylinder.001'], N),
    ('fork_joint', ['Cylinder.002'], N), ('stem_collar', ['Cylinder.003'], N)], dict(note='Unknown category (no functionality model); labelled by hand.')),
 (SC, 248): ('scooter', 'motor_scooter', [('mirror', ['sweethome3d_window_mirror'], N), ('decals', ['textured_Plane'], N), ('engine', ['engine_'], N),
    ('body_panels', ['scooter_Plane.firstcolor'], N), ('black_parts', ['scooter_Plane.blackplastics'], N),
    ('frame', ['scooter_Plane.secondcolor'], S), ('back_protection', ['scooter_Plane.backprotection'], N),
    ('seat', ['scooter_Plane.blackseat'], T), ('dark_trim', ['scooter_Plane.greydarkplastics'], N), ('tires', ['scooter_Plane.tires'], RO),
    ('grey_metal', ['scooter_Plane.greymattedmetal'], N), ('chrome', ['scooter_Plane.chrome'], N)],
    dict(split=[('scooter_Plane', 'material')], note='Motor scooter; body is one group split by material; handlebars are inside black_parts (unlabelled).')),
 (SC, 189): ('bicycle', 'tricycle', [('wheels', ['Torus.001.black-plastic'], RO), ('frame', ['Torus.001.green-plastic'], S),
    ('handlebar', ['Torus.001.yellow-plastic'], H), ('seat', ['Torus.001.orange-plastic'], T), ('axles', ['Torus.001.metal'], N),
    ('red_trim', ['Torus.001.red-plastic'], N), ('grey_trim', ['Torus.001.grey-plastic'], N)],
    dict(split=[('Torus.001', 'material')], note='Single group split by material; seat/handlebar assignment from material boxes, not verified visually.')),
 (SC, 246): ('bicycle', 'bicycle', [('wheels', ['bicycle_Circle.tires', 'textured_Torus'], RO), ('frame', ['bicycle_Circle.firstcolor'], S),
    ('chrome_parts', ['bicycle_Circle.chrome'], N), ('seat', ['bicycle_Circle.seat'], T), ('grips', ['bicycle_Circle.rubber'], H),
    ('pedals', ['bicycle_Circle.plastic'], N), ('mudguards', ['bicycle_Circle.mudguards'], N)],
    dict(split=[('bicycle_Circle', 'material')], note='Spoke textures (textured_Torus) merged into the wheels.')),
 (SC, 194): ('basket', 'clothes_basket', [('handles', ['Cube.002'], H), ('frame', ['Cube.001'], S), ('sack', ['Cube'], R)], {}),
 (SC, 183): ('basket', 'shopping_basket', [('rim', ['Torus.001.0'], N), ('basket', ['Torus.001.1', 'Torus.001.2'], R), ('handle', ['Torus.001.3'], H)],
    dict(split=[('Torus.001', 'components')], note='Components: 0 rim, 1-2 basket shells, 3 handle (by box).')),
 (SC, 335): ('drying_rack', 'clothes_rack', [('frame', ['sweethome3d_rail_1'], S), ('hanging_rail', ['sweethome3d_opening_on_rail_1'], HG)], {}),
 (SC, 176): ('drying_rack', 'clothes_horse', [('frame', ['Torus.000_Torus.002.white-metal'], S), ('rails', ['Torus.000_Torus.002.yellow-pastic'], HG)],
    dict(split=[('Torus.000_Torus.002', 'material')], note='Single group split by material; yellow plastic-coated bars taken as the hanging rails (not verified visually).')),
 (SC, 79): ('crib', 'crib', [('frame', ['base.001'], S), ('bedding', ['Plane.004'], P), ('mattress', ['mattress.001'], P),
    ('mattress_base', ['sumi.001'], S), ('under_drawer', ['box.001', 'Cube.006_Cube.010'], R), ('side_guide', ['guide.001'], N),
    ('spring_base', ['Curve_Mesh'], N)], {}),
 (SC, 28): ('box', 'box_room', [('box_high', ['highbox'], R), ('box_middle', ['box1_'], R), ('box_right', ['box2_'], R)], {}),
 (SC, 300): ('table', 'table_on_trestles', [('trestle_right', ['rightTrestle'], S), ('trestle_left', ['LeftTrestle'], S), ('top', ['table_Cube'], P)],
    dict(symmetry=[['trestle_left', 'trestle_right']])),
 (SC, 301): ('table', 'table_with_leaning_feet', [('legs', ['legs_'], S), ('top', ['table_Cube.001'], P)], {}),
 (SC, 41): ('vase', 'vase1', [('body', ['vase_Mesh'], R)], dict(note='One-part vase.')),
 (SC, 42): ('vase', 'vase2', [('body', ['vase3_Mesh'], R)], dict(note='One-part vase.')),
 (SC, 43): ('vase', 'vase3', [('body', ['vase2_Mesh'], R)], dict(note='One-part vase.')),
 (SC, 44): ('vase', 'jar', [('body', ['jar_Plane'], R)], dict(note='One-part vase.')),
 (SC, 14): ('vase', 'old_jar', [('body', ['jar_Plane'], R)], dict(note='Catalog: Old jar (Kitchen); one part.')),
 (SC, 15): ('vase', 'pottery', [('lid', ['pottery_tap'], N), ('body', ['pottery1'], R)], dict(note='Small lidded pot.')),
 (SC, 60): ('vase', 'vase_with_flowers', [('flowers', ['espigas_leaves.001_leaves', 'espigas_leaves.001_stems', 'espigas_leaves.001_trunk'], N),
    ('vase', ['jarronCristal'], R), ('stones', ['piedras_jarron'], N)], dict(note='Flowers kept as one unlabelled part.')),
 (BY, 24): ('chair', 'ella_chair', [('side_supports', ['SideSupports'], N), ('top_rail', ['ChairBack'], L), ('side_rails', ['SideRails'], N),
    ('back_legs', ['BackLegs'], S), ('center_support', ['CenterSupport'], N), ('back_support', ['BackSupport'], N), ('back_rail', ['BackRail'], N),
    ('front_rail', ['FrontRail'], N), ('seat', ['ella_Chair'], T), ('front_legs', ['FrontLegs'], S), ('back_slats', ['SeatBackSupports'], L)], {}),
 (BY, 116): ('chair', 'plaid_chair', [('frame', ['Cube'], S), ('upholstery', ['Cube.001'], T)], dict(note='Upholstery is seat plus back.')),
 (BY, 123): ('chair', 'kitchen_chair', [('frame', ['Plane_Plane'], S), ('seat', ['Cube.001'], T)], dict(note='The frame includes the back.')),
 (BY, 127): ('chair', 'green_chair', [('back', ['Cube.013'], L), ('legs', ['Cylinder.013'], S), ('seat', ['Plane.009'], T)], {}),
 (BY, 128): ('chair', 'armchair_wood', [('seat', ['chair_Cube.005'], T), ('arm_frame', ['chair.001'], N), ('legs', ['feet_'], S),
    ('back', ['chair.002'], L)], {}),
 (BY, 18): ('chair', 'child_chair', [('seat', ['Child_chair_plane'], T), ('legs', ['Child_chair_lag'], S),
    ('back', ['Child_chair_spin_Plane', 'Child_chair_spin_plane'], L)], {}),
 (BY, 58): ('table', 'table', [('cross_rails_side', ['Table-Front-Cross-sections-other'], N), ('cross_rails_front', ['Table-Front-Cross-sections_'], N),
    ('legs', ['Table-Legs'], S), ('top', ['Table-top'], P)], {}),
 (BY, 5): ('table', 'bedside_table', [('body', ['Plane_Plane'], S), ('drawer', ['Drawer'], R), ('knob', ['Circle.006'], H), ('foot_pads', ['Plane.002'], N)], {}),
 (BY, 7): ('desk', 'biurko3', [('top', ['Cube'], P), ('leg_panel_left', ['Cube.007'], S), ('pedestal_side_right', ['Cube.006'], S),
    ('pedestal_side_inner', ['Cube.008'], S), ('pedestal_back', ['Cube.009'], N), ('drawer_lower', ['Cube.005'], R), ('drawer_upper', ['Cube.004'], R),
    ('knobs', ['Sphere'], H), ('plinth', ['Plane'], N), ('pedestal_bottom', ['Cube.003'], N), ('front_frame', ['Cube.001'], N),
    ('modesty_panel', ['Cube.002'], N)], {}),
 (BY, 79): ('desk', 'office_table', [('back_panel', ['cabinetbase.001', 'cabinetbase_'], N), ('drawer_bottom', ['drawer.001'], R),
    ('drawer_middle', ['drawer.002'], R), ('drawer_top', ['drawer_lock'], R), ('base', ['base_'], S), ('pedestal_right', ['cabinet_2'], S),
    ('door_left', ['left_cabinet_flap'], N), ('pedestal_left', ['cabinet_1'], S), ('top', ['top_'], P)],
    dict(symmetry=[['pedestal_left', 'pedestal_right']])),
 (BY, 82): ('tv_bench', 'tv_stand', [('body', ['Tv_Unit'], P), ('door_left', ['Leftdoor'], N), ('door_right', ['Right_door'], N)],
    dict(symmetry=[['door_left', 'door_right']])),
 (BY, 88): ('bicycle', 'bike', [('frame', ['Cubo'], S), ('wheel_back', ['Torus.001'], RO), ('wheel_front', ['Torus'], RO)],
    dict(note='Frame group includes seat and handlebar.')),
 (BY, 130): ('cabinet', 'dresser_with_drawers', [('body', ['SONGESAND_dresser_Cube'], S), ('counter', ['SONGESAND_dresser_counter'], P)]
    + [(f'drawer_{pos}_{side}', [f'SONGESAND_dresser_{pos}_{side}_drawer', f'drawer_container{c}_'], R)
       for pos, side, c in [('bottom', 'left', ''), ('top', 'left', '.001'), ('middle', 'left', '.002'), ('bottom', 'right', '.003'),
                            ('middle', 'right', '.004'), ('top', 'right', '.005')]]
    + [(f'handle_{pos}_{side}', [f'drawer_handle{c}_'], H)
       for pos, side, c in [('bottom', 'left', ''), ('top', 'left', '.001'), ('middle', 'left', '.002'), ('bottom', 'right', '.003'),
                            ('middle', 'right', '.004'), ('top', 'right', '.005')]],
    dict(symmetry=[['drawer_bottom_left', 'drawer_bottom_right'], ['drawer_middle_left', 'drawer_middle_right'], ['drawer_top_left', 'drawer_top_right']])),
}
SKIPPED = {
 (B0, 148): 'Island extension: a bar overhang meant to be fixed to an island; it does not stand on its own (unstable)',
 (SC, 78): 'Contemporary living room: a room composition of several pieces (cabinets, TV shelf, low unit), not one object',
 (B0, 170): 'Tatami: a floor mat, not a bed (nothing to lie on above the floor); not furniture of any category here',
 (SC, 346): 'Tatami: a floor mat, not a bed; not furniture of any category here',
 (BY, 17): 'Chair with cushion (Jay-Artist): its front legs end 9 mm above the floor, so it does not stand (unstable)',
}

