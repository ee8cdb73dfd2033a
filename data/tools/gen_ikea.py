#!/usr/bin/env python3
"""Generate data/annotations/ikea/<model>.json from the hand-made decision table
below (body -> base name, label) plus geometry (ikea_dump.body_info).

Naming: a base name used by one body is kept; bodies sharing a base get a
position suffix: left/right (-x/+x), front/back (-y/+y), bottom..top numbers
(z) -- see suffixes(). Symmetry: bodies with the same label whose assembled
AABBs are mirror images across the shape's centre plane x=c or y=c (sizes within
5 %) are joined into sets (connected components of the mirror relation).

usage: gen_ikea.py [IKEA_DIR] [OUT_DIR]
"""
import json, os, sys
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from ikea_dump import body_info
from semantic import sem

S, P, L, T, H, R, N = 'support', 'placement', 'leaning', 'sitting', 'holding', 'storage', None
# model -> (category, {body: (base, label)}, notes); NAMES overrides the library name.
TABLE = {
 'bed_dalselv_0270': ('bed', {'0_part0': ('head_top_rail', N), '9_part9': ('foot_leg', S), '8_part8': ('foot_leg', S),
    '7_part7': ('head_post', S), '2_part2': ('head_post', S), '6_part6': ('head_rail', N), '5_part5': ('foot_rail', N),
    '4_part4': ('side_rail', S), '3_part3': ('side_rail', S), '1_part1': ('headboard', L)},
    'Bed frame without mattress or slats; headboard labelled leaning (the only functional surface), rails carry the (absent) mattress.'),
 'bench_bjoderna_0208': ('bench', {'0_part0': ('leg', S), '1_part1': ('leg', S), '3_part3': ('leg', S), '4_part4': ('leg', S),
    '5_part5': ('lower_shelf', P), '10_part10': ('seat', T)}, 'Seat body is made of six STL files.'),
 'bench_bjursta_0210': ('bench', {'0_part0': ('leg', S), '1_part1': ('leg', S), '2_part2': ('leg', S), '3_part3': ('leg', S),
    '4_part4': ('seat', T)}, 'Legs 0_part0 and 2_part2 overlap in the assembled pose (same position in the source).'),
 'bookcase_agerum_0006': ('bookcase', {'0_part0': ('leg', S), '1_part1': ('leg', S), '2_part2': ('leg', S), '3_part3': ('leg', S),
    '9_part9': ('top', P), '8_part8': ('side_panel', S), '7_part7': ('side_panel', S), '6_part6': ('shelf', P),
    '5_part5': ('back_panel', N), '4_part4': ('bottom', P)}, ''),
 'bookcase_besta_0165': ('bookcase', {'0_part0': ('side_panel', S), '1_part1': ('side_panel', S), '8_part8': ('top', P),
    '7_part7': ('bottom', P), '6_part6': ('back_panel', N), '5_part5': ('shelf', P), '4_part4': ('shelf', P),
    '3_part3': ('shelf', P), '2_part2': ('shelf', P)}, 'Narrow, tall unit.'),
 'bookcase_besta_0170': ('bookcase', {'0_part0': ('back_panel', N), '1_part1': ('back_panel', N), '8_part8': ('shelf', P),
    '7_part7': ('shelf', P), '6_part6': ('side_panel', S), '5_part5': ('side_panel', S), '4_part4': ('divider', S),
    '3_part3': ('bottom', P), '2_part2': ('top', P)}, 'Two-compartment low unit; the middle divider carries the boards.'),
 'bookcase_besta_0172': ('bookcase', {'0_part0': ('back_panel', N), '5_part5': ('bottom', P), '4_part4': ('shelf', P),
    '3_part3': ('side_panel', S), '1_part1': ('side_panel', S), '2_part2': ('top', P)}, ''),
 'bookcase_billy_0190': ('bookcase', {'0_part0': ('side_panel', S), '3_part3': ('side_panel', S), '7_part7': ('shelf', P),
    '6_part6': ('shelf', P), '4_part4': ('shelf', P), '1_part1': ('shelf', P), '5_part5': ('back_panel', N),
    '2_part2': ('plinth', N)}, 'Top and bottom boards are named shelf_N like the other horizontal boards (site name horpanel).'),
 'bookcase_billy_0191': ('bookcase', {'0_part0': ('back_panel', N), '10_part10': ('shelf', P), '9_part9': ('shelf', P),
    '8_part8': ('shelf', P), '7_part7': ('shelf', P), '6_part6': ('shelf', P), '5_part5': ('shelf', P), '4_part4': ('shelf', P),
    '3_part3': ('side_panel', S), '1_part1': ('side_panel', S), '2_part2': ('plinth', N)}, ''),
 'bookcase_expedit_0373': ('bookcase', {'0_part0': ('bottom', P), '9_part9': ('back_panel', N), '8_part8': ('top', P),
    '7_part7': ('shelf', P), '6_part6': ('shelf', P), '5_part5': ('shelf', P), '4_part4': ('shelf', P), '3_part3': ('shelf', P),
    '2_part2': ('side_panel', S), '1_part1': ('side_panel', S)}, ''),
 'bookcase_expedit_0374': ('bookcase', {'0_part0': ('divider', S), '6_part6': ('divider', S), '5_part5': ('shelf', P),
    '4_part4': ('side_panel', S), '3_part3': ('side_panel', S), '2_part2': ('top', P), '1_part1': ('bottom', P)},
    'Small 2x2 cube unit; the two dividers are vertical, front-to-back.'),
 'bookcase_expedit_0376': ('bookcase', {'0_part0': ('side_panel', S), '1_part1': ('side_panel', S), '10_part9': ('top', P),
    '9_part8': ('shelf', P), '8_part7': ('shelf', P), '7_part6': ('shelf', P), '6_part5': ('divider', S), '5_part4': ('divider', S),
    '4_part3': ('divider', S), '3_part2': ('divider', S), '2_part10': ('bottom', P)}, '2x4 cube unit.'),
 'bookcase_expedit_0385': ('bookcase', {'0_part0': ('top', P), '7_part7': ('side_panel', S), '6_part6': ('side_panel', S),
    '5_part5': ('bottom', P), '4_part4': ('shelf', P), '3_part3': ('shelf', P), '2_part2': ('shelf', P), '1_part1': ('shelf', P)}, ''),
 'bookcase_flaerke_0403': ('bookcase', {'0_part0': ('back_panel', N), '3_part3': ('back_panel', N), '1_part1': ('back_panel', N),
    '10_part10': ('shelf', P), '9_part9': ('shelf', P), '8_part8': ('shelf', P), '6_part6': ('shelf', P), '2_part2': ('shelf', P),
    '7_part7': ('top', P), '5_part5': ('side_panel', S), '4_part4': ('side_panel', S)}, 'The back is three narrow strips.'),
 'bookcase_grevback_0484': ('bookcase', {'0_part0': ('shelf', P), '10_part10': ('shelf', P), '7_part3': ('shelf', P),
    '6_part6': ('shelf', P), '1_part1': ('shelf', P), '13_part13': ('back_post', S), '2_part2': ('back_post', S),
    '12_part12': ('side_panel', S), '11_part11': ('side_panel', S), '9_part9': ('back_panel', N), '8_part8': ('back_panel', N),
    '5_part5': ('top', P), '4_part4': ('front_post', S), '3_part3': ('front_post', S)}, ''),
 'bookcase_hensvik_0565': ('bookcase', {'0_part0': ('top_back_strip', N), '9_part9': ('plinth', N), '8_part8': ('top', P),
    '7_part7': ('front_post', S), '6_part6': ('front_post', S), '5_part5': ('back_panel', N), '4_part4': ('bottom', P),
    '3_part3': ('shelf', P), '2_part2': ('side_panel', S), '1_part1': ('side_panel', S)}, ''),
 'box_ivar_0666': ('box', {'0_part0': ('end_wall', R), '3_part3': ('end_wall', R), '2_part2': ('side_wall', R),
    '1_part1': ('side_wall', R), '4_part4': ('bottom', R)}, 'Open box: every panel bounds the container, so all are storage.'),
 'box_lekman_0858': ('box', {'0_part0': ('side_wall', R), '3_part3': ('side_wall', R), '5_part5': ('end_wall', R),
    '2_part2': ('end_wall', R), '4_part4': ('bottom', R), '1_part1': ('lid', N)}, 'Lid unlabelled.'),
 'cabinet_akurum_0011': ('cabinet', {'0_part0': ('side_panel', S), '1_part1': ('side_panel', S), '4_part4': ('back_panel', N),
    '3_part3': ('bottom', P), '2_part2': ('top_rail', N)}, 'Carcass without doors; open top with a rail.'),
 'cabinet_akurum_0014': ('cabinet', {'0_part0': ('plinth_front', S), '2_part2': ('plinth_side', S), '1_part1': ('plinth_side', S),
    '7_part7': ('top', P), '6_part6': ('bottom', P), '5_part5': ('back_panel', N), '4_part4': ('side_panel', S),
    '3_part3': ('side_panel', S)}, 'Carcass without doors.'),
 'cabinet_akurum_0019': ('cabinet', {'0_part0': ('top', P), '1_part1': ('bottom', P), '4_part4': ('back_panel', N),
    '3_part3': ('side_panel', S), '2_part2': ('side_panel', S)}, 'Wall cabinet carcass.'),
 'cabinet_akurum_0021': ('cabinet', {'0_part0': ('front_panel', N), '6_part6': ('side_panel', S), '5_part5': ('side_panel', S),
    '4_part4': ('back_panel', S), '3_part3': ('back_panel', S), '2_part2': ('top', P), '1_part1': ('bottom', P)},
    'Corner cabinet; its back panels are structural (they carry top and bottom), the front panel is a fixed cover.'),
 'cabinet_bjorken_0203': ('cabinet', {'0_part0': ('cover_panel', N), '1_part1': ('cover_panel', N), '8_part8': ('back_panel', N),
    '7_part7': ('side_panel', S), '5_part5': ('side_panel', S), '4_part4': ('shelf', P), '3_part3': ('bottom', P),
    '2_part2': ('top', P)}, 'Two cover panels (site topcover) sit on the right wall; unlabelled.'),
 'cabinet_lillagen_0933': ('cabinet', {'0_part0': ('side_panel', S), '1_part1': ('side_panel', S), '4_part4': ('back_panel', N),
    '3_part3': ('top', P), '2_part2': ('bottom', P)}, 'Carcass without door.'),
 'chair_agam_0005': ('chair', {'0_part0': ('center_stretcher', N), '9_part9': ('back', L), '8_part8': ('seat', T),
    '7_part7': ('leg', S), '6_part6': ('leg', S), '5_part5': ('leg', S), '4_part4': ('leg', S), '3_part3': ('front_stretcher', N),
    '2_part2': ('side_stretcher', N), '1_part1': ('side_stretcher', N)}, 'High child chair.'),
 'chair_agne_0007': ('stool', {'0_part0': ('leg_frame', S), '1_part1': ('leg_frame', S), '2_part2': ('seat', T)},
    'Backless: a stool by the taxonomy (the source names it a chair); two crossed leg frames.'),
 'chair_agne_0010': ('stool', {'0_part0': ('seat', T), '3_part3': ('leg_frame', S), '2_part2': ('leg_frame', S),
    '1_part1': ('foot_ring', N)}, 'Backless: a stool by the taxonomy (the source names it a chair); crossed leg frames and a foot ring.'),
 'chair_balser_0115': ('chair', {'0_part0': ('front_stretcher', N), '7_part7': ('back_leg', S), '3_part3': ('back_leg', S),
    '6_part6': ('seat', T), '5_part5': ('front_leg', S), '4_part4': ('front_leg', S), '2_part2': ('back', L),
    '1_part1': ('under_seat_board', N)}, ''),
 'chair_bernhard_0146': ('chair', {'0_part0': ('leg_frame', S), '1_part1': ('leg_frame', S), '2_part2': ('seat', T)},
    'Seat and back are one shell (body 2_part2), labelled sitting.'),
 'chair_bertil_0148': ('chair', {'0_part0': ('back', L), '1_part1': ('seat_rail', N), '2_part2': ('seat_rail', N),
    '3_part3': ('front_legs', S), '4_part4': ('seat', T)}, 'Body 0_part0 is back legs plus back rest in one part; labelled leaning.'),
 'chair_ingolf_0650': ('chair', {'0_part0': ('front_legs', S), '4_part4': ('back', L), '3_part3': ('seat', T),
    '2_part2': ('seat_rail', N), '1_part1': ('seat_rail', N)}, 'Body 4_part4 is back legs plus back rest in one part; labelled leaning.'),
 'chair_ivar_0668': ('chair', {'0_part0': ('side_frame', S), '1_part1': ('side_frame', S), '4_part4': ('seat', T),
    '3_part3': ('back_slat', L), '2_part2': ('back_slat', L)}, ''),
 'desk_fredrik_0430': ('desk', {'0_part0': ('leg', S), '3_part3': ('leg', S), '5_part5': ('top', P), '4_part4': ('modesty_rail', N),
    '2_part2': ('foot', S), '1_part1': ('foot', S)}, ''),
 'desk_hannes_0529': ('desk', {'0_part0': ('slider', N), '3_part3': ('slider', N), '8_part8': ('top', P), '7_part7': ('drawer', R),
    '6_part6': ('side_panel', S), '4_part4': ('side_panel', S), '5_part5': ('back_panel', N), '2_part2': ('peg', N),
    '1_part1': ('peg', N)}, 'Bodies 1_part1 and 2_part2 are degenerate (about 2 mm, no conn sites); the importer may drop them. The drawer is a pull-out board.'),
 'desk_mikael_1064': ('desk', {'1_part1': ('side_panel', S), '0_part0': ('side_panel', S), '3_part3': ('top', P),
    '2_part2': ('drawer', R)}, 'The drawer is only its front panel.'),
 'shelf_liden_0922': ('shelf', {'1_part1': ('column', S), '2_part2': ('column', S), '9_part9': ('shelf', P), '10_part10': ('shelf', P),
    '11_part11': ('shelf', P), '3_part3': ('bracket', S), '6_part6': ('bracket', S), '4_part4': ('bracket', S),
    '7_part7': ('bracket', S), '8_part8': ('bracket', S), '5_part5': ('bracket', S)}, 'Wall shelf: two columns with brackets.'),
 'shelf_lillagen_0927': ('shelf', {'0_part0': ('shelf', P), '3_part3': ('shelf', P), '2_part2': ('shelf', P), '1_part1': ('shelf', P),
    '5_part5': ('side_panel', S), '4_part4': ('side_panel', S)}, 'Corner shelf: two side panels at right angles.'),
 'table_benno_0141': ('table', {'0_part0': ('leg', S), '1_part1': ('leg', S), '2_part2': ('leg', S), '3_part3': ('leg', S),
    '7_part7': ('top', P), '6_part6': ('side_panel', S), '5_part5': ('side_panel', S), '4_part4': ('lower_shelf', P)}, ''),
 'table_billsta_round_0189': ('table', {'0_part0': ('top', P), '3_part3': ('connector', N), '2_part2': ('base', S),
    '1_part1': ('column', S)}, 'Round pedestal table.'),
 'table_bjorkudden_0206': ('table', {'0_part0': ('leg', S), '2_part2': ('leg', S), '5_part5': ('leg', S), '6_part6': ('leg', S),
    '7_part7': ('top', P), '4_part4': ('side_rail', N), '1_part1': ('side_rail', N), '3_part3': ('mid_rail', N)}, ''),
 'table_bjorkudden_0207': ('table', {'0_part0': ('leg', S), '1_part1': ('leg', S), '2_part2': ('leg', S), '3_part3': ('leg', S),
    '4_part4': ('top', P)}, ''),
 'table_dalom_0267': ('table', {'0_part0': ('foot', S), '2_part2': ('foot', S), '1_part1': ('foot', S), '4_part4': ('top', P),
    '3_part3': ('column', S)}, 'Pedestal table with three feet.'),
 'table_dockstra_0279': ('table', {'0_part0': ('base', S), '3_part3': ('top_support', N), '2_part2': ('top', P),
    '1_part1': ('column', S)}, 'Pedestal table.'),
 'table_expedit_0387': ('table', {'0_part0': ('side_panel', S), '1_part1': ('side_panel', S), '4_part4': ('top', P),
    '3_part3': ('back_panel', N), '2_part2': ('shelf', P)}, 'Side table.'),
 'table_hemnes_0539': ('cabinet', {'0_part0': ('shelf', P), '4_part4': ('shelf', P), '1_part1': ('shelf', P), '7_part7': ('front_panel', N),
    '5_part5': ('back_panel', N), '6_part6': ('top', P), '3_part3': ('side_panel', S), '2_part2': ('side_panel', S)}, 'Bedside table closed by a front panel over its whole front: a cabinet by the taxonomy.'),
 'table_hemnes_0541': ('table', {'0_part0': ('lower_shelf', P), '9_part9': ('drawer_front', R), '8_part8': ('drawer_side', R),
    '6_part6': ('drawer_side', R), '10_part10': ('drawer_bottom', R), '7_part7': ('back_rail', N), '5_part5': ('top', P),
    '4_part4': ('leg', S), '3_part3': ('leg', S), '2_part2': ('leg', S), '1_part1': ('leg', S)}, 'Bedside table with one drawer (four storage parts).'),
 'table_jokkmokk_0694': ('table', {'0_part0': ('leg', S), '1_part1': ('leg', S), '2_part2': ('leg', S), '3_part3': ('leg', S),
    '4_part4': ('top', P)}, ''),
 'table_klubbo_0740': ('table', {'0_part0': ('leg_panel_left', S), '1_part1': ('leg_panel_back', S), '2_part2': ('leg_panel_right', S),
    '3_part3': ('leg_panel_front', S), '4_part4': ('top', P)}, 'Coffee table with four panel legs.'),
 'table_lack_0825': ('table', {'0_part0': ('leg', S), '1_part1': ('leg', S), '2_part2': ('leg', S), '3_part3': ('leg', S),
    '4_part4': ('top', P)}, 'The only model with a rotated body.'),
 'table_liden_0919': ('table', {'0_part0': ('cross_bar', N), '1_part1': ('cross_bar', N), '7_part7': ('top', P), '6_part6': ('top', P),
    '5_part5': ('leg', S), '4_part4': ('leg', S), '3_part3': ('leg', S), '2_part2': ('leg', S)}, 'Top made of two halves.'),
 'table_liden_0920': ('table', {'0_part0': ('apron', N), '1_part1': ('apron', N), '5_part5': ('top', P), '4_part4': ('top', P),
    '3_part3': ('leg_frame', S), '2_part2': ('leg_frame', S)}, 'Top made of two halves.'),
 'table_liden_0921': ('table', {'0_part0': ('top_strip', P), '11_part9': ('lower_shelf', P), '10_part8': ('foot_rail', S),
    '9_part7': ('foot_rail', S), '8_part6': ('end_wall', S), '7_part5': ('end_wall', S), '6_part4': ('small_divider', N),
    '5_part3': ('small_divider', N), '4_part2': ('top', P), '3_part11': ('foot', S), '2_part10': ('foot', S),
    '1_part1': ('middle_wall', S)}, 'Low coffee table with a lower shelf.'),
 'table_torsby_1549': ('table', {'0_part0': ('frame', N), '3_part3': ('top', P), '2_part2': ('leg_frame', S),
    '1_part1': ('leg_frame', S)}, ''),
 'tvunit_0406': ('tv_bench', {'0_part0': ('bottom', P), '1_part1': ('shelf', P), '2_part2': ('side_panel', S),
    '3_part3': ('side_panel', S), '4_part4': ('top', P)}, ''),
 'tvunit_lack_0829': ('tv_bench', {'0_part0': ('side_bar', S), '6_part6': ('side_bar', S), '7_part7': ('shelf', P),
    '5_part5': ('top', P), '4_part4': ('leg', S), '3_part3': ('leg', S), '2_part2': ('leg', S), '1_part1': ('leg', S)}, ''),
 'tvunit_lack_0830': ('tv_bench', {'0_part0': ('bottom', P), '9_part9': ('top', P), '8_part8': ('divider', S),
    '7_part7': ('side_panel', S), '6_part6': ('side_panel', S), '5_part5': ('leg', S), '4_part4': ('leg', S),
    '3_part3': ('leg', S), '2_part2': ('leg', S), '1_part1': ('leg', S)}, ''),
 'shelf_ivar_0678': ('shelf', {'0_part0': ('column', S), '1_part1': ('box', R), '2_part2': ('box', R), '3_part3': ('box', R),
    '4_part4': ('box', R), '5_part5': ('box', R)},
    'A wall column carrying five open boxes; 257,240 source triangles (each box about 45k), decimated at import.'),
 'table_klubbo_0743': ('table', {'1_part1': ('leg_panel', S), '2_part2': ('leg_panel', S), '3_part3': ('leg_panel', S),
    '4_part4': ('leg_panel', S), '5_part5': ('top', P)},
    'Coffee table with four panel legs (as table_klubbo_0740); 69,002 source triangles, decimated at import.'),
}
# Library names that differ from the model name (the category changed by the taxonomy).
NAMES = {'chair_agne_0007': 'stool_agne_0007', 'chair_agne_0010': 'stool_agne_0010', 'table_hemnes_0539': 'cabinet_hemnes_0539'}
# Semantic names that differ from the base's default (model, base) -> semantic.
SEMANTIC = {('shelf_ivar_0678', 'box'): 'container'}
# Assemblies with more source triangles than this are decimated to DECIMATE_TO at import.
DECIMATE_OVER = 40000
DECIMATE_TO = 20000
SKIPPED = {}

def centre(b):
    return [(b['lo'][i] + b['hi'][i]) / 2 for i in range(3)]

def size(b):
    return [b['hi'][i] - b['lo'][i] for i in range(3)]

def suffixes(bodies, names):
    """names: list of body names sharing one base -> {body: suffix}"""
    cs = {n: centre(bodies[n]) for n in names}
    def spread(i):
        v = [cs[n][i] for n in names]
        return max(v) - min(v)
    sx, sy, sz = spread(0), spread(1), spread(2)
    tol = 0.02
    distinct = lambda i: len({round(cs[n][i] / tol) for n in names})
    if len(names) == 2 and sx > tol and sx >= sy and sx >= sz:
        a, b = sorted(names, key=lambda n: cs[n][0]); return {a: 'left', b: 'right'}
    if len(names) == 2 and sy > tol and sy >= sz:
        a, b = sorted(names, key=lambda n: cs[n][1]); return {a: 'front', b: 'back'}
    if len(names) == 4 and sx > tol and sy > tol and sz < tol:
        out = {}
        mx = sum(cs[n][0] for n in names) / 4; my = sum(cs[n][1] for n in names) / 4
        for n in names:
            out[n] = ('front' if cs[n][1] < my else 'back') + '_' + ('left' if cs[n][0] < mx else 'right')
        if len(set(out.values())) == 4:
            return out
    # fallback: number by z (bottom to top), then x, then y
    order = sorted(names, key=lambda n: (round(cs[n][2], 3), round(cs[n][0], 3), round(cs[n][1], 3)))
    return {n: str(k + 1) for k, n in enumerate(order)}

def mirror(a, b, c, ext, axis):
    sa, sb = size(a), size(b)
    for i in range(3):
        if abs(sa[i] - sb[i]) > max(0.05 * max(sa[i], sb[i]), 0.004):
            return False
    ca, cb = centre(a), centre(b)
    tol = max(0.02 * max(ext), 0.004)
    for i in range(3):
        if i == axis:
            if abs((ca[i] - c[i]) + (cb[i] - c[i])) > tol or abs(ca[i] - cb[i]) < tol:
                return False
        elif abs(ca[i] - cb[i]) > tol:
            return False
    return True

# Real size. The assemblies are in simulation units (roughly half to two thirds of the real
# product, not uniformly), so each is scaled uniformly so that a reference feature gets a
# standard height: seat tops at 0.45 m (a seat that includes the back: a chair 0.85 m
# high); table tops at 0.74 m, or 0.45 m when the top is lower than 0.6 times the longest
# side (coffee and side tables); desk tops at 0.74 m; TV benches 0.5 m high; beds 2.0 m
# long. Storage without such a feature (bookcase, shelf, cabinet, box) takes the median
# factor of the others.
SEAT, CHAIR, TOP, LOW_TOP, TV, BED = 0.45, 0.85, 0.74, 0.45, 0.5, 2.0


# Models whose reference is their highest placement surface at this height (a bedside
# cabinet, standard bedside height).
TOP_AT = {'table_hemnes_0539': 0.70}


def reference_scale(cat, table, bodies, model=None):
    """The factor from a model's reference feature, or None when it has none."""
    zlo = min(b['lo'][2] for b in bodies.values())
    if model in TOP_AT:
        top = max(bodies[bn]['hi'][2] for bn, (base, lab) in table.items() if lab == 'placement') - zlo
        return TOP_AT[model] / top
    zhi = max(b['hi'][2] for b in bodies.values())
    extent = [max(b['hi'][i] for b in bodies.values()) - min(b['lo'][i] for b in bodies.values()) for i in range(2)]
    if cat in ('chair', 'stool', 'bench'):
        seat = max(bodies[bn]['hi'][2] for bn, (base, lab) in table.items() if lab == 'sitting') - zlo
        if cat == 'chair' and seat > 0.7 * (zhi - zlo):
            return CHAIR / (zhi - zlo)
        return SEAT / seat
    if cat in ('table', 'desk'):
        top = max(bodies[bn]['hi'][2] for bn, (base, lab) in table.items() if lab == 'placement') - zlo
        low = cat == 'table' and top < 0.6 * max(extent)
        return (LOW_TOP if low else TOP) / top
    if cat == 'tv_bench':
        return TV / (zhi - zlo)
    if cat == 'bed':
        return BED / max(extent)
    return None


def scales(ikea):
    """model -> uniform scale factor (rounded to 4 decimals)."""
    found = {}
    for model, (cat, table, _) in sorted(TABLE.items()):
        found[model] = reference_scale(cat, table, body_info(ikea, model), model)
    known = sorted(f for f in found.values() if f is not None)
    median = known[len(known) // 2] if len(known) % 2 else (known[len(known) // 2 - 1] + known[len(known) // 2]) / 2
    return {m: round(f if f is not None else median, 4) for m, f in found.items()}


def annotate(ikea, model, scale):
    cat, table, notes = TABLE[model]
    bodies = body_info(ikea, model)
    assert set(bodies) == set(table), (model, set(bodies) ^ set(table))
    bases = {}
    for bn, (base, lab) in table.items():
        bases.setdefault(base, []).append(bn)
    names = {}
    for base, bns in bases.items():
        if len(bns) == 1:
            names[bns[0]] = base
        else:
            for bn, suf in suffixes(bodies, bns).items():
                names[bn] = base + '_' + suf
    assert len(set(names.values())) == len(names), model
    lo = [min(b['lo'][i] for b in bodies.values()) for i in range(3)]
    hi = [max(b['hi'][i] for b in bodies.values()) for i in range(3)]
    c = [(lo[i] + hi[i]) / 2 for i in range(3)]
    ext = [hi[i] - lo[i] for i in range(3)]
    # mirror graph
    keys = [k for k in bodies]
    adj = {k: set() for k in keys}
    for i, a in enumerate(keys):
        for b in keys[i + 1:]:
            if table[a][1] != table[b][1]:
                continue
            if any(mirror(bodies[a], bodies[b], c, ext, ax) for ax in (0, 1)):
                adj[a].add(b); adj[b].add(a)
    seen = set(); sym = []
    for k in keys:
        if k in seen or not adj[k]:
            continue
        comp = []; stack = [k]
        while stack:
            x = stack.pop()
            if x in seen: continue
            seen.add(x); comp.append(x); stack.extend(adj[x])
        sym.append(sorted(names[x] for x in comp))
    sym.sort()
    def body(bn):
        base, label = table[bn]
        return {'name': names[bn], 'label': label, 'semantic': sem(base, cat, SEMANTIC.get((model, base)))}
    out = {'model': model, 'categories': [cat],
           'bodies': {bn: body(bn) for bn in sorted(bodies, key=lambda s: int(s.split('_')[0]))},
           'symmetry': sym, 'scale': scale}
    tris = sum(b['tris'] for b in bodies.values())
    if tris > DECIMATE_OVER:
        out['max_triangles'] = DECIMATE_TO
    out['notes'] = notes
    return out, tris

def main():
    ikea = sys.argv[1] if len(sys.argv) > 1 else '../shared/data/ikea-furniture'
    outdir = sys.argv[2] if len(sys.argv) > 2 else 'data/annotations/ikea'
    os.makedirs(outdir, exist_ok=True)
    stats = {}
    factors = scales(ikea)
    for model in sorted(TABLE):
        ann, tris = annotate(ikea, model, factors[model])
        with open(os.path.join(outdir, model + '.json'), 'w') as f:
            json.dump(ann, f, indent=1); f.write('\n')
        stats[model] = {'category': ann['categories'][0], 'triangles': tris, 'parts': len(ann['bodies'])}
        if model in NAMES:
            stats[model]['name'] = NAMES[model]
        if 'max_triangles' in ann:
            stats[model]['max_triangles'] = ann['max_triangles']
        print(model, ann['categories'][0], tris, len(ann['bodies']), ann['symmetry'])
    with open(os.path.join(outdir, '..', 'ikea_stats.json'), 'w') as f:
        json.dump({'models': stats, 'skipped': SKIPPED}, f, indent=1, sort_keys=True); f.write('\n')

if __name__ == '__main__':
    main()
