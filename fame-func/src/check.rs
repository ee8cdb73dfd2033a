//! Whether every part of a shape can do its job where it sits: the tests `fame check` runs
//! on any shape and the evolution applies to every offspring (fame-evolve's validity
//! filters call [`check`]).
//!
//! Each test reads fame-geom's measurements ([`fame_geom::Soundness`]) and, where it needs
//! them, the models' learned functional spaces ([`crate::spaces`]) and how often each label
//! occurs in a category ([`FunctionalityModel::label_frequencies`]). A failing test names
//! the part, the reason and the measured value against its limit ([`Finding`]).
//!
//! | test | a part fails it when |
//! |---|---|
//! | [`Test::FunctionInPlace`] | it cannot serve its label where it sits (below) |
//! | [`Test::Interpenetration`] | it and another part each come out of the other on both sides (a leg through a board) |
//! | [`Test::Perched`] | its group, off the ground, has its centre of mass outside what holds it and small contacts for its weight (a tub on two back posts) |
//! | [`Test::Rooted`] | a piece of its mesh has no path of holding contacts to the ground (a handle floating over a cabinet) |
//! | [`Test::KeyPart`] | (the shape) none of its categories keeps its functional core (a chair without its seat, a lone tub) |
//! | [`Test::Clutter`] | it is a doubled copy stacked on a part of the same kind (a second seat on the seat) |
//!
//! **Function in place**, label by label:
//!
//! - `rolling`, `rocking`: the part reaches the ground (within [`CheckParams::ground_fraction`]
//!   of the diagonal);
//! - `sitting`: its top lies at a height a person sits at ([`CheckParams::seat_heights`]);
//! - `leaning`: it rises above a sitting surface (or a bed's mattress) it is attached to,
//!   directly or through one part;
//! - `support`: it reaches the ground or holds at least two parts (a leg, a stretcher), not
//!   one (a leg stuck on a board's side);
//! - `sitting`, `leaning`, `storage`, `rolling`, `holding`, `hanging`: the free space its
//!   function needs ([`crate::spaces`]: above a seat, in front of a back, at a container's
//!   opening, around a wheel, at a handle, below a rail) is not filled, in at least one of
//!   the shape's categories ([`CheckParams::obstruction`]);
//! - `placement` is checked by the key part (a top raised on supports); a shelf covered by
//!   the one above is a real configuration.
//!
//! A shape with point-set parts (no triangles) is checked as far as its meshes allow.

use std::collections::BTreeSet;

use fame_geom::{Label, PartId, PartMeshes, Shape, Soundness, SoundnessParams};
use serde::{Deserialize, Serialize};

use crate::model::FunctionalityModel;
use crate::obstruction::FunctionalSpaces;
use crate::set::ModelSet;

/// The tests of [`check`], in the order they run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Test {
    /// Every labelled part can serve its label where it sits.
    FunctionInPlace,
    /// No two parts run through each other.
    Interpenetration,
    /// No group rests off its centre of mass on small contacts.
    Perched,
    /// Every piece is held, through contacts, by the ground.
    Rooted,
    /// One of the shape's categories keeps its functional core.
    KeyPart,
    /// No doubled copy of a seat or a top is stacked on another.
    Clutter,
}

impl Test {
    /// Every test, in the order [`check`] runs them.
    pub const ALL: [Test; 6] = [
        Test::Rooted,
        Test::FunctionInPlace,
        Test::KeyPart,
        Test::Perched,
        Test::Clutter,
        Test::Interpenetration,
    ];

    /// The test's name (`function-in-place`, `interpenetration`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Test::FunctionInPlace => "function-in-place",
            Test::Interpenetration => "interpenetration",
            Test::Perched => "perched",
            Test::Rooted => "rooted",
            Test::KeyPart => "key-part",
            Test::Clutter => "clutter",
        }
    }
}

impl std::fmt::Display for Test {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Which tests run and their limits.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckParams {
    /// The distances of the measurements.
    pub soundness: SoundnessParams,
    /// The tests that run (default: all).
    pub tests: BTreeSet<Test>,
    /// A rolling or rocking part reaches the ground when its lowest point is within this
    /// share of the diagonal of the shape's lowest point (wheels and casters are modelled
    /// a little above the floor).
    pub ground_fraction: f32,
    /// The heights (metres, the canonical unit) a seat's top may lie at: from a floor
    /// chair's cushion to a high chair's seat.
    pub seat_heights: (f32, f32),
    /// No part of real furniture is longer than this (metres; the library's longest is a
    /// corner sofa's body, 3.46 m).
    pub max_part_size: f32,
    /// A person sitting needs this much free height over the middle of a seat (metres) ...
    pub headroom: f32,
    /// ... of which at most this share may be covered (by anything but backs, arms and the
    /// seat's own cushions).
    pub max_headroom_blocked: f32,
    /// A shape with wheels or rockers on the ground rolls or rocks on them only when at most
    /// this share of its footprint rests flat on the ground on other parts.
    pub max_flat_on_ground: f32,
    /// A leaning part fits its seat at least this well (the share of its width over the seat, at most the seat's width and a half over its own: a sofa's
    /// back cushions behind a stroller's seat do not).
    pub min_lean_fit: f32,
    /// A leaning part's top lies at least this share of the diagonal above its seat's top
    /// (slightly below is allowed: some models' seats take in the back's lower frame).
    pub lean_rise_fraction: f32,
    /// A placement part this large seen from above (m²) is a mattress: a headboard leans on
    /// it as a back on a seat.
    pub bed_area: f32,
    /// A placement part whose top is at most this high (metres) can be sat on: a back rises
    /// behind it as behind a bench's seat.
    pub bench_height: f32,
    /// Per label, the obstruction ([`crate::obstruction::SpaceVerdict::obstruction`]) above
    /// which its free space counts as filled.
    pub obstruction: Vec<(Label, f64)>,
    /// Two parts run through each other when each comes out of the other on both sides by
    /// at least this share of the diagonal ([`fame_geom::Crossing::through`]) ...
    pub through_fraction: f32,
    /// ... or one runs through the other's middle and comes out of both its faces by at
    /// least this share ([`fame_geom::Crossing::piercing`]: a rod through a cushion, a leg
    /// through a shelf board). Parts of the same origin (from one real shape, as it had
    /// them) are not judged.
    pub piercing_fraction: f32,
    /// A group is perched when its centre of mass lies farther than this share of the
    /// diagonal outside what holds it ...
    pub perch_margin_fraction: f32,
    /// ... its contacts cover less than this share of its surface ...
    pub perch_contact_share: f32,
    /// ... and it weighs (by surface area) at least this share of the shape.
    pub perch_weight_share: f32,
    /// A group is also perched, balanced, when its centre of mass lies less than this share
    /// of the diagonal inside what holds it ...
    pub balance_margin_fraction: f32,
    /// ... the hull of its contacts covers less than this share of its footprint ...
    pub balance_support_share: f32,
    /// ... its contacts cover less than this share of its surface ...
    pub balance_contact_share: f32,
    /// ... and it weighs at least this share of the shape: a tub on two back posts, a top
    /// on a chair's back rail. A top on a central column has its centre well inside it.
    pub balance_weight_share: f32,
    /// A piece is rooted when its weakest hold on the way to the ground keeps more than this
    /// share of the smaller piece's samples ([`fame_geom::Soundness::rooted_strength`]).
    pub min_hold: f32,
    /// Loose pieces count when they hold at least this share of the shape's samples (a
    /// mirror or a tap modelled off the wall of a vanity does not).
    pub min_loose_share: f64,
    /// A label is part of a category's functional core when at least this share of the
    /// category's real shapes have it.
    pub core_frequency: f64,
    /// The core's placement part (a top, a shelf, a mattress) has its top at least this
    /// high (metres): a table top lying on the floor has lost its supports.
    pub min_top_height: f32,
    /// Two parts of one label whose box extents agree within this ratio, one over the other
    /// on more than half of the smaller footprint, are a doubled copy.
    pub duplicate_similarity: f32,
}

impl Default for CheckParams {
    fn default() -> Self {
        CheckParams {
            soundness: SoundnessParams::default(),
            tests: Test::ALL.into_iter().collect(),
            ground_fraction: 0.03,
            seat_heights: (0.1, 1.2),
            max_part_size: 3.5,
            headroom: 0.6,
            max_headroom_blocked: 0.3,
            max_flat_on_ground: 0.2,
            lean_rise_fraction: -0.05,
            min_lean_fit: 0.5,
            bed_area: 1.0,
            bench_height: 0.6,
            obstruction: vec![
                (Label::SITTING, 1.0 / 3.0),
                (Label::LEANING, 0.5),
                (Label::STORAGE, 0.7),
                (Label::ROLLING, 0.5),
                (Label::HANGING, 0.5),
            ],
            through_fraction: 0.08,
            piercing_fraction: 0.03,
            perch_margin_fraction: 0.04,
            perch_contact_share: 0.05,
            perch_weight_share: 0.01,
            balance_margin_fraction: 0.015,
            balance_support_share: 0.12,
            balance_contact_share: 0.03,
            balance_weight_share: 0.2,
            min_hold: 0.0,
            min_loose_share: 0.005,
            core_frequency: 0.95,
            min_top_height: 0.1,
            duplicate_similarity: 0.75,
        }
    }
}

impl CheckParams {
    /// The parameters with only `tests` running.
    pub fn only(tests: impl IntoIterator<Item = Test>) -> Self {
        CheckParams {
            tests: tests.into_iter().collect(),
            ..CheckParams::default()
        }
    }
}

/// One failure of a test: what failed, where, and by how much.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Finding {
    /// The test.
    pub test: Test,
    /// The parts at fault (ids), empty for the whole shape.
    pub parts: Vec<PartId>,
    /// Their names.
    pub names: Vec<String>,
    /// The label concerned, if any.
    pub label: Option<Label>,
    /// What is wrong, in words.
    pub reason: String,
    /// The measured value.
    pub measured: f64,
    /// The limit it broke.
    pub limit: f64,
}

impl std::fmt::Display for Finding {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let parts = if self.names.is_empty() {
            "the shape".to_string()
        } else {
            self.names.join(", ")
        };
        write!(
            f,
            "{}: {parts}: {} (measured {:.3}, limit {:.3})",
            self.test, self.reason, self.measured, self.limit
        )
    }
}

/// What [`check`] found.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CheckReport {
    /// The tests that ran, in order.
    pub tests: Vec<Test>,
    /// Every failure, in the order of the tests.
    pub findings: Vec<Finding>,
    /// The measured values the tests compared with their limits, at their worst over the
    /// shape, whether or not a limit was broken (for ranking; [`crate::whole`]).
    #[serde(default)]
    pub measures: Measures,
    /// Per category of the shape, whether it keeps its functional core working (`None`
    /// when the core is unknown); filled when the key-part test runs.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub cores: Vec<(fame_geom::Category, Option<bool>)>,
}

/// The worst values over a shape of what some tests measure ([`CheckReport::measures`]);
/// each stays at its default when its test did not run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Measures {
    /// The largest obstruction of a free space a function needs (the least over the shape's
    /// categories), 0 to 1.
    pub obstruction: f64,
    /// The smallest distance (over the diagonal) by which a group's centre of mass lies
    /// inside what holds it (negative outside), over the groups the perched test weighs;
    /// 0.1 when there is none.
    pub perch_margin: f64,
    /// The largest distance (over the diagonal) by which two parts come out of each other on
    /// both sides; 0 when none does.
    pub through: f64,
}

impl Default for Measures {
    fn default() -> Self {
        Measures {
            obstruction: 0.0,
            perch_margin: 0.1,
            through: 0.0,
        }
    }
}

impl CheckReport {
    /// Whether every test that ran passed.
    pub fn passed(&self) -> bool {
        self.findings.is_empty()
    }

    /// Whether `test` ran and passed.
    pub fn passed_test(&self, test: Test) -> bool {
        self.tests.contains(&test) && !self.findings.iter().any(|f| f.test == test)
    }

    /// The first failure, if any.
    pub fn first(&self) -> Option<&Finding> {
        self.findings.first()
    }
}

/// Runs the tests of `params` on `shape` (surface samples needed, as [`crate::prepare`]
/// gives), with `models`' functional spaces and label frequencies for the shape's
/// categories (all of `models` for a shape with none of them).
pub fn check(shape: &Shape, models: &ModelSet<'_>, params: &CheckParams) -> CheckReport {
    run(&PartMeshes::new(shape), models, params, false)
}

/// [`check`] on the shape of `meshes`, whose part meshes other tests may already have built
/// (fame-evolve's validity filters share them).
pub fn check_meshes(
    meshes: &PartMeshes<'_>,
    models: &ModelSet<'_>,
    params: &CheckParams,
) -> CheckReport {
    run(meshes, models, params, false)
}

/// [`check_meshes`] that stops at the first failure (what the evolution needs: one reason
/// per rejected offspring).
pub fn first_failure(
    meshes: &PartMeshes<'_>,
    models: &ModelSet<'_>,
    params: &CheckParams,
) -> Option<Finding> {
    run(meshes, models, params, true)
        .findings
        .into_iter()
        .next()
}

fn run(
    meshes: &PartMeshes<'_>,
    models: &ModelSet<'_>,
    params: &CheckParams,
    stop: bool,
) -> CheckReport {
    let mut report = CheckReport::default();
    if meshes.shape().parts.is_empty() {
        return report;
    }
    let ctx = Context::new(meshes, models, params);
    for test in Test::ALL {
        if !params.tests.contains(&test) {
            continue;
        }
        report.tests.push(test);
        let before = report.findings.len();
        match test {
            Test::Rooted => ctx.rooted(&mut report.findings),
            Test::FunctionInPlace => ctx.function_in_place(&mut report.findings),
            Test::KeyPart => ctx.key_part(&mut report.findings),
            Test::Perched => ctx.perched(&mut report.findings),
            Test::Interpenetration => ctx.interpenetration(&mut report.findings),
            Test::Clutter => ctx.clutter(&mut report.findings),
        }
        if stop && report.findings.len() > before {
            break;
        }
    }
    report.measures = ctx.measures.into_inner();
    report.cores = ctx.cores.into_inner();
    report
}

/// What the tests share: the measurements and the models of the shape's categories.
struct Context<'a> {
    shape: &'a Shape,
    params: &'a CheckParams,
    soundness: Soundness<'a, 'a>,
    models: Vec<&'a dyn FunctionalityModel>,
    /// The whole set, for its label frequencies.
    set: &'a ModelSet<'a>,
    /// The parts each part touches.
    adjacent: Vec<Vec<usize>>,
    /// Per part, whether a function-in-place finding names it.
    dead: std::cell::RefCell<Vec<bool>>,
    /// The worst values measured so far.
    measures: std::cell::RefCell<Measures>,
    /// Per category, whether its core is kept (the key-part test fills it).
    cores: std::cell::RefCell<Vec<(fame_geom::Category, Option<bool>)>>,
}

impl<'a> Context<'a> {
    fn new(meshes: &'a PartMeshes<'a>, models: &'a ModelSet<'a>, params: &'a CheckParams) -> Self {
        let shape = meshes.shape();
        let models_set = models;
        let soundness = Soundness::new(meshes, &params.soundness);
        let mut adjacent = vec![Vec::new(); shape.parts.len()];
        for t in soundness.touches() {
            let [a, b] = t.parts;
            adjacent[a].push(b);
            adjacent[b].push(a);
        }
        let own: Vec<&dyn FunctionalityModel> = models
            .models()
            .filter(|m| shape.categories.contains(m.category()))
            .collect();
        let models = if own.is_empty() {
            models.models().collect()
        } else {
            own
        };
        Context {
            shape,
            params,
            soundness,
            models,
            set: models_set,
            adjacent,
            dead: std::cell::RefCell::new(vec![false; shape.parts.len()]),
            measures: std::cell::RefCell::new(Measures::default()),
            cores: std::cell::RefCell::new(Vec::new()),
        }
    }

    fn finding(
        &self,
        test: Test,
        parts: &[usize],
        label: Option<&Label>,
        reason: String,
        measured: f64,
        limit: f64,
    ) -> Finding {
        Finding {
            test,
            parts: parts.iter().map(|&i| self.shape.parts[i].id).collect(),
            names: parts
                .iter()
                .map(|&i| self.shape.parts[i].name.clone())
                .collect(),
            label: label.cloned(),
            reason,
            measured,
            limit,
        }
    }

    fn rooted(&self, out: &mut Vec<Finding>) {
        let strength = self.soundness.rooted_strength();
        let pieces = self.soundness.pieces();
        let all: usize = self.shape.parts.iter().map(|p| p.samples.len()).sum();
        for (i, part) in self.shape.parts.iter().enumerate() {
            let total = part.samples.len();
            if total == 0 {
                continue;
            }
            let (mut loose, mut weakest) = (0usize, f32::INFINITY);
            for (piece, &s) in pieces.iter().zip(&strength) {
                if piece.part == i && piece.samples > 0 && s <= self.params.min_hold {
                    loose += piece.samples;
                    weakest = weakest.min(s);
                }
            }
            if loose > 0 && loose as f64 >= self.params.min_loose_share * all as f64 {
                let share = loose as f64 / total as f64;
                out.push(self.finding(
                    Test::Rooted,
                    &[i],
                    part.label.as_ref(),
                    format!(
                        "{:.0} % of it floats: no path of contacts to the ground holds it",
                        100.0 * share
                    ),
                    f64::from(weakest),
                    f64::from(self.params.min_hold),
                ));
            }
        }
    }

    fn function_in_place(&self, out: &mut Vec<Finding>) {
        let d = self.soundness.diagonal();
        let p = self.params;
        let start = out.len();
        let mut rolls_checked = false;
        for (i, part) in self.shape.parts.iter().enumerate() {
            let size = self.soundness.meshes().aabb(i).extent().max_element();
            if size > p.max_part_size {
                out.push(self.finding(
                    Test::FunctionInPlace,
                    &[i],
                    part.label.as_ref(),
                    "a part larger than any part of real furniture (metres)".to_string(),
                    f64::from(size),
                    f64::from(p.max_part_size),
                ));
            }
            let Some(label) = &part.label else { continue };
            match label.as_str() {
                "rolling" | "rocking" => {
                    let bottom = self.soundness.bottom(i);
                    if bottom <= p.ground_fraction * d && !rolls_checked {
                        rolls_checked = true;
                        let flat = self.soundness.flat_on_ground(|j| {
                            !self.shape.parts[j].has_label(&Label::ROLLING)
                                && !self.shape.parts[j].has_label(&Label::ROCKING)
                        });
                        if flat > p.max_flat_on_ground {
                            out.push(self.finding(
                                Test::FunctionInPlace,
                                &[i],
                                Some(label),
                                format!("a {label} part on a shape that stands flat on its base, so it cannot roll or rock (share of the footprint flat on the ground)"),
                                f64::from(flat),
                                f64::from(p.max_flat_on_ground),
                            ));
                        }
                    }
                    if bottom > p.ground_fraction * d {
                        out.push(self.finding(
                            Test::FunctionInPlace,
                            &[i],
                            Some(label),
                            format!("a {label} part that does not reach the ground (height of its lowest point over the diagonal)"),
                            f64::from(bottom / d),
                            f64::from(p.ground_fraction),
                        ));
                    }
                }
                "sitting" => {
                    let (blocked, looked) = self.soundness.headroom_blocked(i, p.headroom, |j| {
                        let other = &self.shape.parts[j];
                        !(other.has_label(&Label::LEANING)
                            || other.has_label(&Label::HOLDING)
                            || other.has_label(&Label::SITTING) && self.adjacent[i].contains(&j))
                    });
                    if looked > 0 && blocked > p.max_headroom_blocked {
                        out.push(self.finding(
                            Test::FunctionInPlace,
                            &[i],
                            Some(label),
                            format!("a seat with something over it within {} m (share of its middle covered)", p.headroom),
                            f64::from(blocked),
                            f64::from(p.max_headroom_blocked),
                        ));
                    }
                    let top = self.soundness.top(i);
                    let (lo, hi) = p.seat_heights;
                    if !(lo..=hi).contains(&top) {
                        out.push(self.finding(
                            Test::FunctionInPlace,
                            &[i],
                            Some(label),
                            format!(
                                "a seat at a height nobody sits at (metres; from {lo} to {hi})"
                            ),
                            f64::from(top),
                            f64::from(if top < lo { lo } else { hi }),
                        ));
                    }
                }
                "leaning" => {
                    let fit = self.lean_fit(i);
                    if fit < p.min_lean_fit {
                        out.push(self.finding(
                            Test::FunctionInPlace,
                            &[i],
                            Some(label),
                            "a back out of proportion with the seat it rises behind: wider than it, or beside it (share of the back's width over the seat)".to_string(),
                            f64::from(fit),
                            f64::from(p.min_lean_fit),
                        ));
                    }
                    let rise = self.lean_rise(i);
                    if rise < p.lean_rise_fraction {
                        out.push(self.finding(
                            Test::FunctionInPlace,
                            &[i],
                            Some(label),
                            "a back that does not rise above a seat it is attached to (rise over the diagonal)".to_string(),
                            f64::from(rise),
                            f64::from(p.lean_rise_fraction),
                        ));
                    }
                }
                _ => {}
            }
        }
        self.spaces(out);
        let mut dead = self.dead.borrow_mut();
        for f in &out[start..] {
            for id in &f.parts {
                if let Some(i) = self.shape.part_index(*id) {
                    dead[i] = true;
                }
            }
        }
    }

    /// How far the leaning part `i` rises above the lowest seat (or mattress) it is
    /// attached to, directly or through one part, as a share of the diagonal; `-inf` when it
    /// is attached to none.
    fn lean_rise(&self, i: usize) -> f32 {
        let d = self.soundness.diagonal();
        let mut near: BTreeSet<usize> = self.adjacent[i].iter().copied().collect();
        for &j in &self.adjacent[i] {
            near.extend(self.adjacent[j].iter().copied());
        }
        near.remove(&i);
        let top = self.soundness.top(i);
        near.into_iter()
            .filter(|&j| self.is_seat_or_bed(j))
            .map(|j| (top - self.soundness.top(j)) / d)
            .fold(f32::NEG_INFINITY, f32::max)
    }

    /// How well the leaning part `i` fits the seat (or mattress) it is attached to, directly
    /// or through one part: along the back's width (its longer horizontal axis), the share
    /// of it over the seat, and at most the seat's width, one and a half times, over the
    /// back's; the best over such seats, 1 when there is none (another rule judges that).
    fn lean_fit(&self, i: usize) -> f32 {
        let mut near: BTreeSet<usize> = self.adjacent[i].iter().copied().collect();
        for &j in &self.adjacent[i] {
            near.extend(self.adjacent[j].iter().copied());
        }
        near.remove(&i);
        let back = self.soundness.meshes().aabb(i);
        let e = back.extent();
        let w = if e.x >= e.y { 0 } else { 1 };
        let width = e[w].max(f32::MIN_POSITIVE);
        let mut best: Option<f32> = None;
        for j in near.into_iter().filter(|&j| self.is_seat_or_bed(j)) {
            let seat = self.soundness.meshes().aabb(j);
            let over = (back.max[w].min(seat.max[w]) - back.min[w].max(seat.min[w])).max(0.0);
            let fit = (over / width).min(1.5 * seat.extent()[w] / width);
            best = Some(best.map_or(fit, |b: f32| b.max(fit)));
        }
        best.unwrap_or(1.0)
    }

    /// Whether part `j`'s box lies for the most part (three quarters of its volume) inside the
    /// box of a storage part.
    fn inside_a_container(&self, j: usize) -> bool {
        let b = self.soundness.meshes().aabb(j);
        let volume = |a: fame_geom::Aabb| {
            let e = a.extent().max(fame_geom::math::Vector::ZERO);
            e.x * e.y * e.z
        };
        let own = volume(b);
        if own <= 0.0 {
            return false;
        }
        self.shape.parts.iter().enumerate().any(|(k, p)| {
            if k == j || !p.has_label(&Label::STORAGE) {
                return false;
            }
            let c = self.soundness.meshes().aabb(k);
            let meet = fame_geom::Aabb::new(b.min.max(c.min), b.max.min(c.max));
            b.min.cmple(c.max).all() && c.min.cmple(b.max).all() && volume(meet) >= 0.75 * own
        })
    }

    /// Whether part `j` is something one sits or lies on: a seat, a top at a bench's height
    /// (a bench made of a table top), or a mattress.
    fn is_seat_or_bed(&self, j: usize) -> bool {
        let part = &self.shape.parts[j];
        if part.has_label(&Label::SITTING) {
            return true;
        }
        if part.has_label(&Label::PLACEMENT) {
            let e = self.soundness.meshes().aabb(j).extent();
            let top = self.soundness.top(j);
            return e.x * e.y >= self.params.bed_area
                || (self.params.seat_heights.0..=self.params.bench_height).contains(&top);
        }
        false
    }

    /// The free spaces of the shape's patches: dead when filled in every category that has
    /// a space for the label.
    fn spaces(&self, out: &mut Vec<Finding>) {
        let limits = &self.params.obstruction;
        if limits.is_empty() || self.models.is_empty() {
            return;
        }
        let spaces = FunctionalSpaces::new(self.shape);
        let all = fame_graph::PartSet::first_n(self.shape.parts.len());
        // What a container holds (unlabelled parts inside its box: bread in a bread box,
        // flowers in a vase) does not block its opening.
        let mut without_contents = all;
        for (j, part) in self.shape.parts.iter().enumerate() {
            if part.label.is_none() && self.inside_a_container(j) {
                without_contents.remove(j);
            }
        }
        // Per patch (its parts), the least obstruction over the categories.
        let mut least: Vec<(Vec<usize>, Label, f64)> = Vec::new();
        for model in &self.models {
            let labels: Vec<Label> = model
                .patch_labels()
                .iter()
                .filter(|l| limits.iter().any(|(k, _)| k == *l))
                .cloned()
                .collect();
            if labels.is_empty() {
                continue;
            }
            let checked = spaces.check(&labels, model.functional_spaces());
            let storage = checked.verdicts(&spaces, without_contents);
            for v in checked.verdicts(&spaces, all) {
                let v = if v.label == Label::STORAGE {
                    match storage
                        .iter()
                        .find(|w| w.parts == v.parts && w.label == v.label)
                    {
                        Some(w) => w.clone(),
                        None => v,
                    }
                } else {
                    v
                };
                match least
                    .iter_mut()
                    .find(|(parts, l, _)| *parts == v.parts && *l == v.label)
                {
                    Some(entry) => entry.2 = entry.2.min(v.obstruction),
                    None => least.push((v.parts.clone(), v.label.clone(), v.obstruction)),
                }
            }
        }
        for (parts, label, obstruction) in least {
            let Some(&(_, limit)) = limits.iter().find(|(k, _)| *k == label) else {
                continue;
            };
            let mut m = self.measures.borrow_mut();
            m.obstruction = m.obstruction.max(obstruction);
            drop(m);
            if obstruction > limit {
                out.push(self.finding(
                    Test::FunctionInPlace,
                    &parts,
                    Some(&label),
                    format!(
                        "the free space a {label} part needs is filled (share of the space blocked)"
                    ),
                    obstruction,
                    limit,
                ));
            }
        }
    }

    fn key_part(&self, out: &mut Vec<Finding>) {
        let dead = self.dead.borrow();
        let lowest_top = self.params.min_top_height;
        // A working part of the label; a top or a shelf also stands above the floor.
        let alive = |label: &Label| {
            self.shape.parts.iter().enumerate().any(|(i, p)| {
                p.has_label(label)
                    && !dead[i]
                    && (*label != Label::PLACEMENT || self.soundness.top(i) >= lowest_top)
            })
        };
        let mut judged = Vec::new();
        let mut cores = Vec::new();
        for category in &self.shape.categories {
            let frequencies = self.set.label_frequencies(category);
            let core = core_of(&frequencies, self.params);
            if core.is_empty() {
                cores.push((category.clone(), None));
                continue;
            }
            let kept = core
                .iter()
                .all(|alternatives| alternatives.iter().any(alive));
            cores.push((category.clone(), Some(kept)));
            if kept {
                continue;
            }
            let names: Vec<String> = core
                .iter()
                .map(|a| {
                    a.iter()
                        .map(|l| l.as_str().to_string())
                        .collect::<Vec<_>>()
                        .join(" or ")
                })
                .collect();
            judged.push(format!("{category} ({})", names.join(" and ")));
        }
        // A category whose core is unknown cannot have lost it.
        let lost = !cores.is_empty() && cores.iter().all(|(_, kept)| *kept == Some(false));
        *self.cores.borrow_mut() = cores;
        if !lost {
            return;
        }
        out.push(self.finding(
            Test::KeyPart,
            &[],
            None,
            format!(
                "no category keeps its functional core, working (a top above the floor): {}",
                judged.join("; ")
            ),
            0.0,
            1.0,
        ));
    }

    fn perched(&self, out: &mut Vec<Finding>) {
        let p = self.params;
        for perch in self.soundness.perches() {
            // A back rests on its seat's edge by a joint along it, leaning out by design.
            if self.shape.parts[perch.parts[0]].has_label(&Label::LEANING) {
                continue;
            }
            if perch.weight_share >= p.perch_weight_share {
                let mut m = self.measures.borrow_mut();
                m.perch_margin = m.perch_margin.min(f64::from(perch.margin));
            }
            let off_centre = perch.margin < -p.perch_margin_fraction
                && perch.contact_share < p.perch_contact_share;
            // Balanced: its centre over the edge of a thin support (two post tips, a back's
            // top rail) that holds it by very little.
            let balanced = perch.margin < p.balance_margin_fraction
                && perch.support_share < p.balance_support_share
                && perch.contact_share < p.balance_contact_share
                && perch.weight_share >= p.balance_weight_share;
            if perch.weight_share >= p.perch_weight_share && (off_centre || balanced) {
                let label = self.shape.parts[perch.parts[0]].label.clone();
                out.push(self.finding(
                    Test::Perched,
                    &perch.parts,
                    label.as_ref(),
                    format!(
                        "perched: its centre of mass lies outside what holds it, on contacts covering {:.1} % of it (distance outside over the diagonal)",
                        100.0 * perch.contact_share
                    ),
                    f64::from(-perch.margin),
                    f64::from(p.perch_margin_fraction),
                ));
            }
        }
    }

    fn interpenetration(&self, out: &mut Vec<Finding>) {
        for c in self.soundness.crossings() {
            // Two parts of one real shape, as that shape had them (a tricycle's trim inside
            // its wheels), are its designer's doing.
            let [a, b] = c.parts;
            let (oa, ob) = (&self.shape.parts[a].origin, &self.shape.parts[b].origin);
            if oa == ob {
                continue;
            }
            let through = c.through();
            let (k, piercing) = if c.piercing[0] >= c.piercing[1] {
                (0, c.piercing[0])
            } else {
                (1, c.piercing[1])
            };
            let mut m = self.measures.borrow_mut();
            m.through = m.through.max(f64::from(through)).max(f64::from(piercing));
            drop(m);
            if through >= self.params.through_fraction {
                out.push(self.finding(
                    Test::Interpenetration,
                    &c.parts,
                    None,
                    "the two run through each other, each coming out of the other on both sides (how far, over the diagonal)".to_string(),
                    f64::from(through),
                    f64::from(self.params.through_fraction),
                ));
            } else if piercing >= self.params.piercing_fraction {
                let (through_part, pierced) = if k == 0 { (a, b) } else { (b, a) };
                out.push(self.finding(
                    Test::Interpenetration,
                    &[through_part, pierced],
                    None,
                    format!(
                        "the first runs through the middle of the second ({}), coming out of both its faces (how far, over the diagonal)",
                        self.shape.parts[pierced].name
                    ),
                    f64::from(piercing),
                    f64::from(self.params.piercing_fraction),
                ));
            }
        }
    }

    fn clutter(&self, out: &mut Vec<Finding>) {
        let s = self.params.duplicate_similarity;
        for t in self.soundness.touches() {
            let [a, b] = t.parts;
            let (pa, pb) = (&self.shape.parts[a], &self.shape.parts[b]);
            let Some(label) = &pa.label else { continue };
            if pb.label.as_ref() != Some(label) || *label != Label::SITTING {
                continue;
            }
            let (ba, bb) = (
                self.soundness.meshes().aabb(a),
                self.soundness.meshes().aabb(b),
            );
            let (ea, eb) = (ba.extent(), bb.extent());
            let similar = (0..3).all(|k| ea[k].min(eb[k]) >= s * ea[k].max(eb[k]));
            if !similar {
                continue;
            }
            let ox = (ba.max.x.min(bb.max.x) - ba.min.x.max(bb.min.x)).max(0.0);
            let oy = (ba.max.y.min(bb.max.y) - ba.min.y.max(bb.min.y)).max(0.0);
            let footprint = (ea.x * ea.y).min(eb.x * eb.y).max(f32::MIN_POSITIVE);
            let overlap = ox * oy / footprint;
            if overlap > 0.5 {
                out.push(self.finding(
                    Test::Clutter,
                    &[a, b],
                    Some(label),
                    format!("a doubled {label} part stacked on another of its size (share of the smaller footprint covered)"),
                    f64::from(overlap),
                    0.5,
                ));
            }
        }
    }
}

/// A category's functional core from its label frequencies: the labels at least
/// [`CheckParams::core_frequency`] of the category's real shapes have, support aside (what it
/// holds up is the core), each an entry of one label. Empty (the core unknown) for a
/// category where no label is that common: cabinets have tops, shelves or drawers.
pub fn core_of(frequencies: &[(Label, f64)], params: &CheckParams) -> Vec<Vec<Label>> {
    frequencies
        .iter()
        .filter(|(l, f)| *l != Label::SUPPORT && *f >= params.core_frequency)
        .map(|(l, _)| vec![l.clone()])
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use fame_geom::testutil::{box_cart, box_chair, box_part};
    use fame_geom::{PartTransform, math::Vector};

    fn sampled(mut shape: Shape) -> Shape {
        fame_geom::add_detected_contacts(&mut shape, &fame_geom::ContactParams::default());
        fame_geom::sample_surface(&mut shape, 3000, 1);
        shape
    }

    fn all(shape: &Shape) -> CheckReport {
        check(shape, &ModelSet::new(), &CheckParams::default())
    }

    fn names(report: &CheckReport, test: Test) -> Vec<String> {
        report
            .findings
            .iter()
            .filter(|f| f.test == test)
            .flat_map(|f| f.names.clone())
            .collect()
    }

    #[test]
    fn a_sound_chair_and_cart_pass() {
        for shape in [sampled(box_chair()), sampled(box_cart())] {
            let report = all(&shape);
            assert!(report.passed(), "{}: {:?}", shape.name, report.findings);
            assert_eq!(report.tests, Test::ALL.to_vec());
        }
    }

    #[test]
    fn a_floating_piece_is_not_rooted() {
        let mut chair = box_chair();
        chair.parts.push(box_part(
            9,
            "floating",
            [0.1, 0.1, 1.2],
            [0.4, 0.4, 1.25],
            None,
        ));
        let report = all(&sampled(chair));
        assert_eq!(names(&report, Test::Rooted), ["floating"]);
        let f = report.first().unwrap();
        assert!(f.to_string().contains("floating"), "{f}");
    }

    #[test]
    fn a_wheel_off_the_ground_cannot_roll() {
        let mut cart = box_cart();
        // The wheel still hangs from the frame, 5 cm up: it carries nothing.
        let lift = PartTransform::from_translation(Vector::new(0.0, 0.0, 0.05));
        let wheel = cart.parts.iter_mut().find(|p| p.name == "wheel_0").unwrap();
        wheel.transform(&lift);
        let report = all(&sampled(cart));
        assert!(
            names(&report, Test::FunctionInPlace).contains(&"wheel_0".to_string()),
            "{:?}",
            report.findings
        );
    }

    #[test]
    fn a_seat_under_a_board_has_no_headroom() {
        let mut chair = box_chair();
        // A board 0.25 above the seat, held by the back.
        chair.parts.push(box_part(
            9,
            "board",
            [0.0, 0.0, 0.7],
            [0.5, 0.45, 0.72],
            Some(Label::PLACEMENT),
        ));
        let report = all(&sampled(chair));
        assert!(
            names(&report, Test::FunctionInPlace).contains(&"seat".to_string()),
            "{:?}",
            report.findings
        );
    }

    #[test]
    fn a_rod_through_the_seat_runs_through_it() {
        let mut chair = box_chair();
        let mut rod = box_part(9, "rod", [0.22, 0.22, 0.2], [0.28, 0.28, 0.7], None);
        rod.origin = Some("another_shape".into());
        chair.parts.push(rod);
        let report = all(&sampled(chair));
        assert!(
            names(&report, Test::Interpenetration).contains(&"rod".to_string()),
            "{:?}",
            report.findings
        );
        // The same rod as the chair's own part (one origin) is the chair's design.
        let mut chair = box_chair();
        chair.parts.push(box_part(
            9,
            "rod",
            [0.22, 0.22, 0.2],
            [0.28, 0.28, 0.7],
            None,
        ));
        let report = all(&sampled(chair));
        assert!(
            names(&report, Test::Interpenetration).is_empty(),
            "{:?}",
            report.findings
        );
    }

    #[test]
    fn a_top_on_a_corner_post_is_perched() {
        let mut shape = Shape::new("perched");
        shape.parts.push(box_part(
            0,
            "post",
            [0.0, 0.0, 0.0],
            [0.05, 0.05, 0.7],
            Some(Label::SUPPORT),
        ));
        shape.parts.push(box_part(
            1,
            "base",
            [-0.3, -0.3, 0.0],
            [0.35, 0.35, 0.02],
            Some(Label::SUPPORT),
        ));
        shape.parts.push(box_part(
            2,
            "top",
            [0.0, 0.0, 0.7],
            [0.8, 0.8, 0.74],
            Some(Label::PLACEMENT),
        ));
        let report = all(&sampled(shape));
        assert_eq!(
            names(&report, Test::Perched),
            ["top"],
            "{:?}",
            report.findings
        );
    }

    #[test]
    fn a_chair_without_its_seat_lost_its_core() {
        let kb = crate::KnowledgeBase::default_model().unwrap();
        let models = ModelSet::from(&kb);
        let mut chair = box_chair();
        chair.remove_parts(&[fame_geom::PartId(0)]);
        let report = check(
            &sampled(chair),
            &models,
            &CheckParams::only([Test::KeyPart]),
        );
        assert!(!report.passed_test(Test::KeyPart), "{:?}", report);
        assert!(report.first().unwrap().reason.contains("chair (sitting)"));
        let report = check(
            &sampled(box_chair()),
            &models,
            &CheckParams::only([Test::KeyPart]),
        );
        assert!(report.passed(), "{:?}", report.findings);
    }

    #[test]
    fn only_the_tests_asked_for_run() {
        let report = check(
            &sampled(box_chair()),
            &ModelSet::new(),
            &CheckParams::only([Test::Rooted]),
        );
        assert_eq!(report.tests, [Test::Rooted]);
        assert!(report.passed_test(Test::Rooted));
        assert!(
            !report.passed_test(Test::Perched),
            "a test that did not run did not pass"
        );
    }
}
