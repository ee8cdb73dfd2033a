#!/usr/bin/env python3
"""Semantic part names (fame_geom::Semantic) from the annotators' part names, stdlib only.

A part name is '<base>' or '<base>_<position>' (leg_front_left, shelf_3, door_right); the
base decides the semantic name through BASE below, with a few per-category overrides
(a box's `bottom` is its base, a bookcase's `bottom` is a shelf board). Every part must
map to a name: sem() raises on an unknown base, so no part is left without one by accident.
"""
import re

# The built-in vocabulary (fame_geom::Semantic::KNOWN, in order).
KNOWN = ['seat', 'back', 'leg', 'arm', 'top', 'shelf', 'side', 'door', 'drawer', 'wheel', 'handle',
         'frame', 'base', 'stretcher', 'apron', 'panel', 'rail', 'cushion', 'mattress', 'headboard',
         'footboard', 'body', 'lid', 'rocker', 'container', 'hook', 'column', 'foot', 'tray',
         'footrest', 'pedal', 'decoration', 'bedding']

POSITIONS = {'left', 'right', 'front', 'back', 'top', 'bottom', 'middle', 'upper', 'lower', 'inner',
             'outer', 'centre', 'center', 'high', 'low', 'rear', 'side'}

# base name -> semantic name
BASE = {
    # seating
    'seat': 'seat', 'seat_board': 'seat', 'seat_frame': 'seat', 'seat_cushion': 'cushion', 'seat_shell': 'seat',
    'cushion': 'cushion', 'pillow': 'cushion', 'back_cushion': 'cushion', 'upholstery': 'seat', 'shell': 'seat',
    'back': 'back', 'back_rest': 'back', 'backrest': 'back', 'back_slat': 'back', 'back_slats': 'back', 'back_shell': 'back',
    'top_rail': 'back', 'back_bar': 'back', 'back_support': 'back', 'back_frame': 'frame', 'back_post': 'column',
    'arm': 'arm', 'armrest': 'arm', 'arm_rest': 'arm', 'arm_frame': 'arm', 'arms': 'arm',
    'leg': 'leg', 'legs': 'leg', 'leg_frame': 'leg', 'front_leg': 'leg', 'back_leg': 'leg', 'front_legs': 'leg',
    'back_legs': 'leg', 'foot_leg': 'leg', 'trestle': 'leg', 'leg_panel': 'leg', 'side_frame': 'frame',
    'feet': 'foot', 'foot': 'foot', 'foot_pads': 'foot', 'foot_pad': 'foot', 'castor': 'wheel', 'castors': 'wheel',
    'stretcher': 'stretcher', 'center_stretcher': 'stretcher', 'front_stretcher': 'stretcher', 'side_stretcher': 'stretcher',
    'cross_bar': 'stretcher', 'cross_rails': 'stretcher', 'foot_ring': 'footrest', 'foot_rest': 'footrest', 'footrest': 'footrest',
    'foot_rail': 'stretcher', 'rocker_bar': 'stretcher', 'brace': 'stretcher', 'center_support': 'stretcher',
    'side_supports': 'stretcher', 'seat_rail': 'apron', 'side_rails': 'apron', 'apron': 'apron', 'front_apron': 'apron',
    'back_apron': 'apron', 'side_apron': 'apron', 'back_cross_rail': 'back', 'front_rail': 'apron', 'back_rail': 'apron',
    'mid_rail': 'apron', 'modesty_rail': 'panel', 'under_seat_board': 'panel', 'seat_ring': 'apron', 'trim': 'decoration',
    'rocker': 'rocker', 'swivel': 'base', 'gas_lift': 'column', 'headrest': 'cushion',
    # tables, desks
    'top': 'top', 'top_strip': 'top', 'counter': 'top', 'desk_body': 'body', 'pull_out_board': 'shelf', 'lower_shelf': 'shelf',
    'tabletop': 'top', 'glass_top': 'top', 'column': 'column', 'pedestal': 'column', 'post': 'column', 'base': 'base',
    'top_support': 'apron', 'top_frame': 'apron', 'upper_frame': 'apron', 'frame': 'frame', 'modesty_panel': 'panel',
    'cable_port': 'decoration', 'tablecloth': 'decoration', 'peg': 'decoration', 'connector': 'decoration',
    'slider': 'rail', 'rails': 'rail', 'guide': 'rail', 'runner_wheels': 'wheel', 'wheel_support': 'frame',
    'pedestal_side': 'side', 'pedestal_back': 'panel', 'pedestal_bottom': 'shelf', 'front_frame': 'frame',
    'cross_rails_side': 'stretcher', 'cross_rails_front': 'stretcher', 'top_front': 'top', 'top_back': 'top',
    # storage
    'shelf': 'shelf', 'shelves': 'shelf', 'bottom': 'shelf', 'media_shelf': 'shelf', 'tv_shelf': 'shelf', 'board': 'shelf',
    'side_panel': 'side', 'side': 'side', 'divider': 'side', 'small_divider': 'side', 'middle_wall': 'side', 'media_side': 'side',
    'end_wall': 'side', 'side_wall': 'side', 'side_bar': 'side', 'wall': 'side', 'partition': 'side',
    'back_panel': 'panel', 'panel': 'panel', 'front_panel': 'panel', 'cover_panel': 'panel', 'top_back_strip': 'panel',
    'tv_shelf_walls': 'panel', 'plinth': 'base', 'plinth_front': 'base', 'plinth_side': 'base', 'low_supports': 'base',
    'low_body': 'body', 'carcass': 'body', 'body': 'body', 'door': 'door', 'doors': 'door', 'door_frame': 'door', 'glass': 'door',
    'drawer': 'drawer', 'drawers': 'drawer', 'drawer_front': 'drawer', 'drawer_side': 'drawer', 'drawer_bottom': 'drawer',
    'under_drawer': 'drawer', 'box': 'drawer', 'bracket': 'column', 'front_post': 'column',
    'knob': 'handle', 'knobs': 'handle', 'handle': 'handle', 'handles': 'handle', 'grip': 'handle', 'grips': 'handle',
    'lid': 'lid', 'screw_caps': 'decoration', 'legs_back': 'leg', 'legs_front': 'leg', 'mirror': 'decoration',
    'counter_top': 'top', 'sink': 'container', 'basin': 'container', 'worktop': 'top',
    # beds
    'headboard': 'headboard', 'footboard': 'footboard', 'mattress': 'mattress', 'mattress_base': 'base', 'bedding': 'bedding',
    'blanket': 'bedding', 'duvet': 'bedding', 'slats': 'base', 'spring_base': 'base', 'bed_frame': 'frame',
    'head_top_rail': 'headboard', 'head_post': 'column', 'head_rail': 'headboard', 'side_rail': 'rail', 'side_bars': 'rail',
    'end_frame': 'frame', 'bottom_board': 'base', 'side_guide': 'rail', 'ladder': 'frame', 'guard_rail': 'rail',
    # containers
    'basket': 'container', 'barrow': 'container', 'bag': 'container', 'sack': 'container', 'bin': 'container', 'rim': 'container',
    'vase': 'body', 'pot': 'container', 'flowers': 'decoration', 'stones': 'decoration', 'plant': 'decoration',
    # vehicles
    'wheel': 'wheel', 'wheels': 'wheel', 'tires': 'wheel', 'tire': 'wheel', 'hub': 'wheel', 'front_hub': 'wheel',
    'steering': 'handle', 'handlebar': 'handle', 'handlebars': 'handle', 'deck': 'base', 'fork': 'frame',
    'pedals': 'pedal', 'pedal': 'pedal', 'axles': 'frame', 'axle': 'frame', 'mudguards': 'decoration', 'chrome_parts': 'decoration',
    'hood': 'decoration', 'strap': 'decoration', 'fittings': 'decoration', 'brake': 'decoration', 'stem_clamp': 'decoration',
    'fork_joint': 'decoration', 'stem_collar': 'decoration', 'decals': 'decoration', 'engine': 'body', 'body_panels': 'body',
    'black_parts': 'decoration', 'back_protection': 'decoration', 'dark_trim': 'decoration', 'grey_metal': 'decoration',
    'chrome': 'decoration', 'red_trim': 'decoration', 'grey_trim': 'decoration', 'push_bar': 'handle', 'footplate': 'footrest',
    # racks, hangers
    'hanging_rail': 'rail', 'rail': 'rail', 'hook': 'hook', 'hooks': 'hook', 'hanger': 'rail', 'bar': 'rail',
    # misc
    'decor': 'decoration', 'decoration': 'decoration', 'light': 'decoration', 'books': 'decoration', 'accessories': 'decoration',
    'tray': 'tray', 'side_panel_horse': 'side',
}

# (category, base) overrides
CATEGORY = {
    ('box', 'bottom'): 'base', ('basket', 'bottom'): 'base', ('basket', 'frame'): 'frame',
    ('rocking_chair', 'body'): 'seat', ('rocking_chair', 'side_panel'): 'side', ('rocking_chair', 'decor'): 'decoration',
    ('crib', 'frame'): 'frame', ('stroller', 'seat'): 'seat', ('bed', 'side_rail'): 'frame',
    ('bed', 'foot_rail'): 'footboard', ('bed', 'head_post'): 'leg', ('vase', 'body'): 'body', ('vase', 'lid'): 'lid',
}


def base_of(name):
    """The base of a part name: the name without trailing position words and numbers."""
    words = name.split('_')
    while len(words) > 1 and (words[-1] in POSITIONS or re.fullmatch(r'\d+', words[-1])):
        words.pop()
    return '_'.join(words)


def sem(name, category, explicit=None):
    """The semantic name of a part called `name` in a shape of `category`."""
    if explicit is not None:
        assert explicit in KNOWN, 'semantic name %r of part %r is not built in' % (explicit, name)
        return explicit
    base = base_of(name)
    candidates = [name, base] + ([base[:-1]] if base.endswith('s') else [])
    for candidate in candidates:
        if (category, candidate) in CATEGORY:
            return CATEGORY[(category, candidate)]
        if candidate in BASE:
            return BASE[candidate]
    raise KeyError('no semantic name for part %r (base %r) of a %s' % (name, base_of(name), category))
