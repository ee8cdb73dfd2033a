//! Functionality labels of parts and categories of shapes: open vocabularies.
//!
//! Both are lowercase strings (`[a-z0-9_]`, starting with a letter). The common ones, which
//! follow the paper and the authors' code, are associated constants. Anything else a user
//! writes is accepted as a custom label, except a near-miss of a known one (`sittng`), which
//! is refused with a suggestion, since it is almost always a typo.

use std::borrow::Cow;
use std::fmt;

/// Checks the spelling rules shared by labels and categories, returning the normalised form.
fn normalise(raw: &str, what: &str) -> Result<String, String> {
    let text = raw.trim().to_ascii_lowercase().replace(['-', ' '], "_");
    if text.is_empty() {
        return Err(format!("empty {what}"));
    }
    if !text.starts_with(|c: char| c.is_ascii_lowercase()) {
        return Err(format!("{what} {raw:?} must start with a letter"));
    }
    if let Some(bad) = text
        .chars()
        .find(|c| !(c.is_ascii_lowercase() || c.is_ascii_digit() || *c == '_'))
    {
        return Err(format!(
            "{what} {raw:?} has the character {bad:?}; use letters, digits and '_'"
        ));
    }
    if text.len() > 64 {
        return Err(format!("{what} {raw:?} is longer than 64 characters"));
    }
    Ok(text)
}

/// Levenshtein distance, for near-miss suggestions (inputs are short).
fn edit_distance(a: &str, b: &str) -> usize {
    let b_chars: Vec<char> = b.chars().collect();
    let mut previous: Vec<usize> = (0..=b_chars.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut current = vec![i + 1; b_chars.len() + 1];
        for (j, cb) in b_chars.iter().enumerate() {
            let substitution = previous[j] + usize::from(ca != *cb);
            current[j + 1] = substitution.min(previous[j + 1] + 1).min(current[j] + 1);
        }
        previous = current;
    }
    previous[b_chars.len()]
}

/// The known name nearest to `text` when it is a likely typo of it (distance 1 or 2, and
/// less than a third of the length), else `None`.
fn near_miss<'a>(text: &str, known: &[&'a str]) -> Option<&'a str> {
    if known.contains(&text) {
        return None;
    }
    known
        .iter()
        .map(|k| (edit_distance(text, k), *k))
        .filter(|(d, k)| *d <= 2 && *d * 3 < k.len())
        .min()
        .map(|(_, k)| k)
}

macro_rules! vocabulary {
    ($(#[$meta:meta])* $name:ident, $what:literal, [$($(#[$cmeta:meta])* $const_name:ident = $text:literal),* $(,)?]) => {
        $(#[$meta])*
        #[derive(Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub struct $name(Cow<'static, str>);

        impl $name {
            $($(#[$cmeta])* pub const $const_name: $name = $name(Cow::Borrowed($text));)*

            /// Every name of the built-in vocabulary, in documentation order.
            pub const KNOWN: &'static [&'static str] = &[$($text),*];

            /// Parses a name: trims, lowercases, maps `-` and spaces to `_`, and refuses
            /// empty names, names with other characters, and near-misses of known names.
            pub fn try_new(raw: &str) -> Result<Self, String> {
                let text = normalise(raw, $what)?;
                if let Some(known) = near_miss(&text, Self::KNOWN) {
                    return Err(format!(
                        "unknown {} {:?}; did you mean {:?}? (custom names must not be one or two letters away from a known one)",
                        $what, raw, known
                    ));
                }
                Ok(match Self::KNOWN.iter().find(|k| **k == text) {
                    Some(k) => $name(Cow::Borrowed(k)),
                    None => $name(Cow::Owned(text)),
                })
            }

            /// The name as a string.
            pub fn as_str(&self) -> &str {
                &self.0
            }

            /// Whether this is one of the built-in names.
            pub fn is_known(&self) -> bool {
                Self::KNOWN.contains(&self.as_str())
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(&self.0)
            }
        }

        impl fmt::Debug for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "{}({:?})", stringify!($name), self.as_str())
            }
        }

        impl PartialEq<str> for $name {
            fn eq(&self, other: &str) -> bool {
                self.as_str() == other
            }
        }

        impl PartialEq<&str> for $name {
            fn eq(&self, other: &&str) -> bool {
                self.as_str() == *other
            }
        }

        impl AsRef<str> for $name {
            fn as_ref(&self) -> &str {
                self.as_str()
            }
        }

        impl std::str::FromStr for $name {
            type Err = String;
            fn from_str(s: &str) -> Result<Self, String> {
                Self::try_new(s)
            }
        }

        #[cfg(feature = "serde")]
        impl serde::Serialize for $name {
            fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
                serializer.serialize_str(self.as_str())
            }
        }

        #[cfg(feature = "serde")]
        impl<'de> serde::Deserialize<'de> for $name {
            fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
                let text = <Cow<'de, str>>::deserialize(deserializer)?;
                Self::try_new(&text).map_err(serde::de::Error::custom)
            }
        }
    };
}

vocabulary!(
    /// The functionality label of a part (the paper's "part label"): what the part does.
    ///
    /// ```
    /// use fame_geom::Label;
    /// assert_eq!("Sitting".parse::<Label>().unwrap(), Label::SITTING);
    /// assert!("sittng".parse::<Label>().unwrap_err().contains("did you mean"));
    /// assert!(!"propeller".parse::<Label>().unwrap().is_known());
    /// ```
    Label, "label", [
        /// A surface to sit on (chair and bench seats).
        SITTING = "sitting",
        /// A back rest (the authors' `HUMAN_BACK`).
        LEANING = "leaning",
        /// Something held by hand: handles, arm rests (the authors' `HAND_HOLD`).
        HOLDING = "holding",
        /// A surface to put things on: table tops, shelf boards.
        PLACEMENT = "placement",
        /// A container: drawers, baskets, boxes.
        STORAGE = "storage",
        /// Wheels.
        ROLLING = "rolling",
        /// Rockers.
        ROCKING = "rocking",
        /// Hooks and rails to hang things on (the authors' `HANG`).
        HANGING = "hanging",
        /// Legs and frames that carry the rest.
        SUPPORT = "support",
    ]
);

impl Label {
    /// The paper's "main" functions: the ones a shape must have at least one of to be
    /// functional at all (the authors' `PLACEMENT, STORAGE, SITTING, HANG`).
    pub fn is_main(&self) -> bool {
        matches!(
            self.as_str(),
            "placement" | "storage" | "sitting" | "hanging"
        )
    }
}

vocabulary!(
    /// The functional category of a shape (the paper's "category"), which picks the
    /// functionality model that scores it. Offspring carry the categories of both parents.
    ///
    /// ```
    /// use fame_geom::Category;
    /// assert_eq!("TV bench".parse::<Category>().unwrap(), Category::TV_BENCH);
    /// ```
    Category, "category", [
        /// Chairs.
        CHAIR = "chair",
        /// Tables.
        TABLE = "table",
        /// Desks.
        DESK = "desk",
        /// Open shelves.
        SHELF = "shelf",
        /// Bookcases.
        BOOKCASE = "bookcase",
        /// Benches.
        BENCH = "bench",
        /// TV benches and units.
        TV_BENCH = "tv_bench",
        /// Cabinets and cupboards.
        CABINET = "cabinet",
        /// Beds.
        BED = "bed",
        /// Boxes.
        BOX = "box",
        /// Strollers and prams.
        STROLLER = "stroller",
        /// Baskets.
        BASKET = "basket",
        /// Handcarts and wheelbarrows.
        HANDCART = "handcart",
        /// Bicycles and tricycles.
        BICYCLE = "bicycle",
        /// Scooters.
        SCOOTER = "scooter",
        /// Drying and clothes racks.
        DRYING_RACK = "drying_rack",
        /// Vases.
        VASE = "vase",
        /// Cribs.
        CRIB = "crib",
        /// Rocking chairs.
        ROCKING_CHAIR = "rocking_chair",
        /// Stools.
        STOOL = "stool",
        /// Sofas and couches.
        SOFA = "sofa",
        /// Wheelchairs.
        WHEELCHAIR = "wheelchair",
        /// Coat hangers, wall hangers and coat stands.
        HANGER = "hanger",
    ]
);

vocabulary!(
    /// The semantic name of a part: what a person would call it (`seat`, `leg`, `door`),
    /// beside its functionality [`Label`] (what it does). Segmentation data sets need it (the
    /// paper's PointNet experiment uses seat, back, leg and arm); offspring inherit it with the
    /// part.
    ///
    /// Names describe the kind of part, not its position: all four legs are `leg`. The
    /// built-in vocabulary is small on purpose; [`Semantic::KNOWN`] order is the order of the
    /// `semantic_id`s in labelled point clouds.
    ///
    /// ```
    /// use fame_geom::Semantic;
    /// assert_eq!("Leg".parse::<Semantic>().unwrap(), Semantic::LEG);
    /// assert!("sesat".parse::<Semantic>().unwrap_err().contains("did you mean"));
    /// ```
    Semantic, "semantic name", [
        /// A seat board or seat cushion: where a person sits.
        SEAT = "seat",
        /// A back rest, back slats or a seat's back panel.
        BACK = "back",
        /// A leg (of a chair, table, bed, cabinet, ...), or a leg frame made as one piece.
        LEG = "leg",
        /// An arm rest.
        ARM = "arm",
        /// A table or desk top, a cabinet's top board, a counter.
        TOP = "top",
        /// A shelf board (including a bookcase's top and bottom boards inside the carcass).
        SHELF = "shelf",
        /// A side panel of a carcass, or a vertical divider.
        SIDE = "side",
        /// A hinged or sliding door (glass included).
        DOOR = "door",
        /// A drawer.
        DRAWER = "drawer",
        /// A wheel or castor.
        WHEEL = "wheel",
        /// A handle, grip, knob or pull.
        HANDLE = "handle",
        /// A frame: several bars or tubes made as one piece (a bicycle or stroller frame, a
        /// chair's tubular frame, a bed frame).
        FRAME = "frame",
        /// A base, plinth, pedestal foot or platform the rest stands on.
        BASE = "base",
        /// A stretcher or crossbar between legs.
        STRETCHER = "stretcher",
        /// An apron or rail under a top or a seat.
        APRON = "apron",
        /// A back, modesty or cover panel that carries nothing.
        PANEL = "panel",
        /// A rail or bar to hang things on, or a guard rail.
        RAIL = "rail",
        /// A loose cushion or pillow.
        CUSHION = "cushion",
        /// A mattress.
        MATTRESS = "mattress",
        /// A bed's headboard.
        HEADBOARD = "headboard",
        /// A bed's footboard.
        FOOTBOARD = "footboard",
        /// The main body of an object that has no finer parts (a vase body, a carcass made
        /// as one piece).
        BODY = "body",
        /// A lid or cover.
        LID = "lid",
        /// A rocker (the curved runner of a rocking chair or cradle).
        ROCKER = "rocker",
        /// A container: a basket, a barrow, a bag, a bin.
        CONTAINER = "container",
        /// A hook or peg to hang things on.
        HOOK = "hook",
        /// A column or post that carries a top or a shelf.
        COLUMN = "column",
        /// A foot or foot pad at the end of a leg.
        FOOT = "foot",
        /// A tray.
        TRAY = "tray",
        /// A foot rest.
        FOOTREST = "footrest",
        /// A pedal.
        PEDAL = "pedal",
        /// Decoration, trim or accessories that serve no function (books, flowers, screw
        /// caps, fittings).
        DECORATION = "decoration",
        /// Bedding over a mattress: a duvet, coverlet, bedspread or sheet.
        BEDDING = "bedding",
    ]
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_names_round_trip_and_normalise() {
        for name in Label::KNOWN {
            let label: Label = name.parse().unwrap();
            assert!(label.is_known());
            assert_eq!(label.as_str(), *name);
        }
        assert_eq!(
            Category::try_new(" Drying-Rack ").unwrap(),
            Category::DRYING_RACK
        );
    }

    #[test]
    fn near_misses_are_refused_custom_names_accepted() {
        let err = Label::try_new("rollin").unwrap_err();
        assert!(err.contains("\"rolling\""), "{err}");
        assert!(Label::try_new("").is_err());
        assert!(Label::try_new("9lives").is_err());
        assert!(Label::try_new("wheel/axle").is_err());
        let custom = Label::try_new("propeller").unwrap();
        assert!(!custom.is_known());
        assert_eq!(custom.to_string(), "propeller");
    }

    #[test]
    fn semantic_names_are_a_vocabulary_too() {
        assert_eq!(Semantic::try_new(" Wheel ").unwrap(), Semantic::WHEEL);
        assert!(Semantic::try_new("whel").unwrap_err().contains("\"wheel\""));
        assert!(!Semantic::try_new("saddle").unwrap().is_known());
        // Every built-in name is distinct and no built-in name is a near miss of another.
        for (i, a) in Semantic::KNOWN.iter().enumerate() {
            assert_eq!(Semantic::try_new(a).unwrap().as_str(), *a);
            assert!(!Semantic::KNOWN[..i].contains(a));
        }
    }
}
