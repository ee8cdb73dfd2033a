//! The native module of the `fame` Python package (`fame._native`): PyO3 bindings of
//! fame-geom (shapes, labelled point clouds), fame-func (the knowledge base, scoring) and
//! fame-evolve (runs, sharded generations). The Python layer (`python/python/fame`) wraps it
//! in typed records and adds `fame.evolve` and `fame.ray`.
//!
//! Every long call (loading, scoring, a generation, a shard, a merge) releases the GIL, so
//! Python threads and Ray workers run in parallel. Errors become Python exceptions whose
//! message names the file and the field: `FileNotFoundError` and `OSError` for files that
//! cannot be read or written, `fame.FameError` (a `ValueError`) for bad input.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::{Arc, OnceLock};

use fame_evolve::run::{RankingName, Run as RustRun, RunConfig};
use fame_evolve::{FunctionalFitness, LfdDiversity, TopK};
use fame_func::KnowledgeBase as RustKnowledgeBase;
use fame_geom::{Label, Semantic};
use numpy::ndarray::{Array1, Array2};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(
    _native,
    FameError,
    PyValueError,
    "Bad input to FAME-rs: the message names the file and the field."
);

/// The Python exception for a Rust error: `FileNotFoundError` or `OSError` when an I/O error
/// is its cause, else `FameError`. The message is the error and its causes.
fn py_error(error: &(dyn std::error::Error + 'static)) -> PyErr {
    let mut message = error.to_string();
    let mut io_kind = None;
    let mut source: Option<&(dyn std::error::Error + 'static)> = Some(error);
    while let Some(e) = source {
        if let Some(io) = e.downcast_ref::<std::io::Error>() {
            io_kind = Some(io.kind());
        }
        let text = e.to_string();
        if !message.contains(&text) {
            message = format!("{message}: {text}");
        }
        source = e.source();
    }
    match io_kind {
        Some(std::io::ErrorKind::NotFound) => PyFileNotFoundError::new_err(message),
        Some(_) => PyOSError::new_err(message),
        None => FameError::new_err(message),
    }
}

/// Runs `work` on a pool of `threads` threads (all cores when `None`); results are the same
/// for any number.
fn with_threads<T: Send>(threads: Option<usize>, work: impl FnOnce() -> T + Send) -> PyResult<T> {
    match threads {
        None => Ok(work()),
        Some(0) => Err(FameError::new_err("threads: must be at least 1")),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| FameError::new_err(format!("threads: {e}")))?;
            Ok(pool.install(work))
        }
    }
}

/// A segmented shape: parts with functionality labels and semantic names, and their
/// contacts.
#[pyclass(module = "fame._native", frozen)]
#[derive(Clone)]
struct Shape {
    inner: Arc<fame_geom::Shape>,
}

/// `'text'` or `None`, as Python writes an optional string.
fn py_repr(text: Option<&str>) -> String {
    text.map_or_else(|| "None".to_owned(), |t| format!("{t:?}"))
}

/// One part of a shape.
#[pyclass(module = "fame._native", frozen, get_all)]
struct Part {
    /// The part's id in its shape.
    id: u32,
    /// Its name, unique in the shape.
    name: String,
    /// Its functionality label, if any.
    label: Option<String>,
    /// Its semantic name (`seat`, `leg`), if any.
    semantic: Option<String>,
    /// The shape it first came from, for an offspring's part.
    origin: Option<String>,
    /// The mesh's vertices, `(n, 3)` float32.
    vertices: Py<PyArray2<f32>>,
    /// The mesh's triangles, `(m, 3)` uint32 indices into the vertices.
    faces: Py<PyArray2<u32>>,
}

#[pymethods]
impl Part {
    fn __repr__(&self) -> String {
        format!(
            "Part(id={}, name={:?}, label={}, semantic={})",
            self.id,
            self.name,
            py_repr(self.label.as_deref()),
            py_repr(self.semantic.as_deref())
        )
    }
}

fn rows<T: numpy::Element + Copy, const N: usize>(
    py: Python<'_>,
    items: &[[T; N]],
) -> Py<PyArray2<T>> {
    let flat: Vec<T> = items.iter().flatten().copied().collect();
    let array = Array2::from_shape_vec((items.len(), N), flat).expect("rows of N values");
    PyArray2::from_owned_array(py, array).unbind()
}

/// `numpy.asarray(value, dtype)`, the error naming `field`.
fn as_array<'py>(
    numpy: &Bound<'py, PyModule>,
    value: Bound<'py, PyAny>,
    dtype: &str,
    field: &str,
) -> PyResult<Bound<'py, PyAny>> {
    numpy
        .call_method1("asarray", (value, dtype))
        .map_err(|e| FameError::new_err(format!("{field}: {e}")))
}

/// The optional string item `key` of a part's dict.
fn optional_item(part: &Bound<'_, PyAny>, key: &str, field: &str) -> PyResult<Option<String>> {
    match part.get_item(key) {
        Ok(value) if value.is_none() => Ok(None),
        Ok(value) => value
            .extract::<String>()
            .map(Some)
            .map_err(|_| FameError::new_err(format!("{field}.{key}: not a string"))),
        Err(_) => Ok(None),
    }
}

#[pymethods]
impl Shape {
    /// A shape from meshes made in Python (trimesh, Open3D, numpy): `parts` is a list of
    /// dicts with `vertices` (`(n, 3)`, any float dtype), `faces` (`(m, 3)`, any integer
    /// dtype) and the optional `name` (default `part_K`), `label` (a functionality label)
    /// and `semantic` (a semantic name). Contacts are detected and the surface sampled, as
    /// [`load`] does; coordinates are taken as they are (Z up, metres, as the library).
    /// Errors name the part and the field.
    #[staticmethod]
    #[pyo3(signature = (name, parts, category = None, seed = 0))]
    fn from_meshes(
        py: Python<'_>,
        name: String,
        parts: Vec<Bound<'_, PyAny>>,
        category: Option<String>,
        seed: u64,
    ) -> PyResult<Shape> {
        let mut shape = fame_geom::Shape::new(name);
        if let Some(category) = category {
            shape.categories.push(
                fame_geom::Category::try_new(&category)
                    .map_err(|e| FameError::new_err(format!("category: {e}")))?,
            );
        }
        if parts.is_empty() {
            return Err(FameError::new_err("parts: a shape needs at least one part"));
        }
        for (k, part) in parts.iter().enumerate() {
            let field = format!("parts[{k}]");
            let vertices = part
                .get_item("vertices")
                .map_err(|_| FameError::new_err(format!("{field}.vertices: missing")))?;
            let faces = part
                .get_item("faces")
                .map_err(|_| FameError::new_err(format!("{field}.faces: missing")))?;
            let numpy_mod = py.import("numpy")?;
            let vertices = as_array(
                &numpy_mod,
                vertices,
                "float32",
                &format!("{field}.vertices"),
            )?;
            let vertices = vertices.cast_into::<PyArray2<f32>>().map_err(|_| {
                FameError::new_err(format!("{field}.vertices: not an (n, 3) array"))
            })?;
            let faces = as_array(&numpy_mod, faces, "int64", &format!("{field}.faces"))?;
            let faces = faces
                .cast_into::<PyArray2<i64>>()
                .map_err(|_| FameError::new_err(format!("{field}.faces: not an (m, 3) array")))?;
            let (vertices, faces) = (vertices.readonly(), faces.readonly());
            let (vertices, faces) = (vertices.as_array(), faces.as_array());
            if vertices.ncols() != 3 {
                return Err(FameError::new_err(format!(
                    "{field}.vertices: {} columns, expected 3 (x, y, z)",
                    vertices.ncols()
                )));
            }
            if faces.ncols() != 3 {
                return Err(FameError::new_err(format!(
                    "{field}.faces: {} columns, expected 3 (triangles)",
                    faces.ncols()
                )));
            }
            let points: Vec<fame_geom::math::Vector> = vertices
                .rows()
                .into_iter()
                .map(|r| fame_geom::math::Vector::new(r[0], r[1], r[2]))
                .collect();
            let mut triangles = Vec::with_capacity(faces.nrows());
            for (t, row) in faces.rows().into_iter().enumerate() {
                let mut tri = [0u32; 3];
                for (c, &index) in row.iter().enumerate() {
                    if index < 0 || index as usize >= points.len() {
                        return Err(FameError::new_err(format!(
                            "{field}.faces[{t}]: vertex index {index} is not below the {} vertices",
                            points.len()
                        )));
                    }
                    tri[c] = index as u32;
                }
                triangles.push(tri);
            }
            let mesh = fame_geom::Mesh::try_new(points, triangles)
                .map_err(|e| FameError::new_err(format!("{field}: {e}")))?;
            let part_name =
                optional_item(part, "name", &field)?.unwrap_or_else(|| format!("part_{k}"));
            let mut made = fame_geom::Part::new(fame_geom::PartId(k as u32), part_name, mesh);
            if let Some(label) = optional_item(part, "label", &field)? {
                made.label = Some(
                    Label::try_new(&label)
                        .map_err(|e| FameError::new_err(format!("{field}.label: {e}")))?,
                );
            }
            if let Some(semantic) = optional_item(part, "semantic", &field)? {
                made.semantic = Some(
                    Semantic::try_new(&semantic)
                        .map_err(|e| FameError::new_err(format!("{field}.semantic: {e}")))?,
                );
            }
            shape.parts.push(made);
        }
        let shape = py
            .detach(move || fame_func::query::prepare(&mut shape, seed).map(|_| shape))
            .map_err(|e| py_error(&e))?;
        Ok(Shape {
            inner: Arc::new(shape),
        })
    }

    /// The shape's name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// Its categories (one for a library shape, the parents' for an offspring).
    #[getter]
    fn categories(&self) -> Vec<String> {
        self.inner
            .categories
            .iter()
            .map(|c| c.to_string())
            .collect()
    }

    /// Its parts, with their meshes as numpy arrays.
    #[getter]
    fn parts(&self, py: Python<'_>) -> Vec<Part> {
        self.inner
            .parts
            .iter()
            .map(|p| Part {
                id: p.id.0,
                name: p.name.clone(),
                label: p.label.as_ref().map(|l| l.to_string()),
                semantic: p.semantic.as_ref().map(|s| s.to_string()),
                origin: p.origin.clone(),
                vertices: rows(
                    py,
                    &p.mesh
                        .vertices()
                        .iter()
                        .map(|v| v.to_array())
                        .collect::<Vec<_>>(),
                ),
                faces: rows(py, p.mesh.triangles()),
            })
            .collect()
    }

    /// The functionality labels of its parts, sorted, without repeats.
    #[getter]
    fn labels(&self) -> Vec<String> {
        self.inner.labels().iter().map(|l| l.to_string()).collect()
    }

    /// The semantic names of its parts, sorted, without repeats.
    #[getter]
    fn semantics(&self) -> Vec<String> {
        let names: std::collections::BTreeSet<String> = self
            .inner
            .parts
            .iter()
            .filter_map(|p| p.semantic.as_ref().map(|s| s.to_string()))
            .collect();
        names.into_iter().collect()
    }

    /// Its contacts: `(part index, part index, (x, y, z))`, the indices into `parts`.
    #[getter]
    fn contacts(&self) -> Vec<(usize, usize, (f32, f32, f32))> {
        let index = |id: fame_geom::PartId| {
            self.inner
                .parts
                .iter()
                .position(|p| p.id == id)
                .unwrap_or(usize::MAX)
        };
        self.inner
            .contacts
            .iter()
            .map(|c| {
                let p = c.position;
                (index(c.parts[0]), index(c.parts[1]), (p.x, p.y, p.z))
            })
            .collect()
    }

    /// The shape as canonical GLB bytes (what [`Shape::save`] writes).
    fn to_glb<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyBytes>> {
        let shape = Arc::clone(&self.inner);
        let bytes = py
            .detach(move || fame_geom::io::glb_to_vec(&shape))
            .map_err(|e| py_error(&e))?;
        Ok(pyo3::types::PyBytes::new(py, &bytes))
    }

    /// A shape from canonical GLB bytes ([`Shape::to_glb`]).
    #[staticmethod]
    fn from_glb(py: Python<'_>, data: Vec<u8>) -> PyResult<Shape> {
        let shape = py
            .detach(move || {
                fame_geom::io::read_glb_slice(&data, std::path::Path::new("(GLB bytes)"))
            })
            .map_err(|e| py_error(&e))?;
        Ok(Shape {
            inner: Arc::new(shape),
        })
    }

    /// Pickling (Ray, multiprocessing) goes through the GLB bytes.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, pyo3::types::PyBytes>,))> {
        let from_glb = slf.get_type().getattr("from_glb")?;
        Ok((from_glb, (slf.get().to_glb(py)?,)))
    }

    /// Writes the shape as canonical GLB (to a temporary name, then renamed).
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let shape = Arc::clone(&self.inner);
        py.detach(move || fame_geom::io::write_glb(&shape, &path))
            .map_err(|e| py_error(&e))
    }

    fn __len__(&self) -> usize {
        self.inner.parts.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Shape(name={:?}, parts={}, labels={:?})",
            self.inner.name,
            self.inner.parts.len(),
            self.labels()
        )
    }
}

/// Reads a shape file (`.glb`, `.obj` with its sidecar, IKEA `.xml`, `.off`/`.pts` with
/// `.seg`, `.stl`), adding contacts and surface samples when the file has none.
#[pyfunction]
fn load(py: Python<'_>, path: PathBuf) -> PyResult<Shape> {
    let shape = py
        .detach(move || fame_func::load(&path))
        .map_err(|e| py_error(&e))?;
    Ok(Shape {
        inner: Arc::new(shape),
    })
}

/// A labelled point cloud ([`export_points`]).
#[pyclass(module = "fame._native", frozen, get_all)]
struct PointCloud {
    /// `(n, 3)` float32 positions.
    points: Py<PyArray2<f32>>,
    /// `(n, 3)` float32 unit normals.
    normals: Py<PyArray2<f32>>,
    /// `(n,)` uint32: the index into the shape's parts of the part each point lies on.
    part: Py<PyArray1<u32>>,
    /// `(n,)` int32: the functionality label id of each point (an index into
    /// `label_names`), -1 for none.
    label: Py<PyArray1<i32>>,
    /// `(n,)` int32: the semantic name id of each point (an index into `semantic_names`),
    /// -1 for none.
    semantic: Py<PyArray1<i32>>,
    /// The label vocabulary: the built-in labels, then any others of this shape.
    label_names: Vec<String>,
    /// The semantic vocabulary: the built-in names, then any others of this shape.
    semantic_names: Vec<String>,
}

#[pymethods]
impl PointCloud {
    fn __len__(&self, py: Python<'_>) -> PyResult<usize> {
        self.part.bind(py).len()
    }
}

/// Numbers names by a vocabulary that starts with the built-in ones; other names are added
/// in order of first appearance (the numbering of `fame export --format points`).
fn vocabulary_id(names: &mut Vec<String>, name: Option<&str>) -> i32 {
    let Some(name) = name else { return -1 };
    match names.iter().position(|n| n == name) {
        Some(i) => i as i32,
        None => {
            names.push(name.to_owned());
            names.len() as i32 - 1
        }
    }
}

/// Samples `n` labelled points on the shape's surface (seeded: the same points every time
/// for one seed) and returns them as numpy arrays, with no copy of the sampled arrays.
#[pyfunction]
#[pyo3(signature = (shape, n = 2048, seed = 0))]
fn export_points(py: Python<'_>, shape: &Shape, n: usize, seed: u64) -> PyResult<PointCloud> {
    if n == 0 {
        return Err(FameError::new_err(
            "n: the number of points must be at least 1",
        ));
    }
    if shape.inner.is_point_set() {
        return Err(FameError::new_err(format!(
            "shape {:?}: a point set has no surface to sample",
            shape.inner.name
        )));
    }
    let source = Arc::clone(&shape.inner);
    let (columns, label_names, semantic_names) = py.detach(move || {
        let mut sampled = (*source).clone();
        fame_geom::sample_surface(&mut sampled, n, seed);
        let cloud = fame_geom::io::shape_points(&sampled);
        let part_index: BTreeMap<fame_geom::PartId, u32> = sampled
            .parts
            .iter()
            .enumerate()
            .map(|(i, p)| (p.id, i as u32))
            .collect();
        let mut label_names: Vec<String> = Label::KNOWN.iter().map(|s| s.to_string()).collect();
        let mut semantic_names: Vec<String> =
            Semantic::KNOWN.iter().map(|s| s.to_string()).collect();
        let count = cloud.len();
        let (mut points, mut normals) =
            (Vec::with_capacity(3 * count), Vec::with_capacity(3 * count));
        let (mut part, mut label, mut semantic) = (
            Vec::with_capacity(count),
            Vec::with_capacity(count),
            Vec::with_capacity(count),
        );
        for p in &cloud {
            points.extend_from_slice(&p.position.to_array());
            normals.extend_from_slice(&p.normal.to_array());
            part.push(part_index[&p.part]);
            label.push(vocabulary_id(
                &mut label_names,
                p.label.as_ref().map(Label::as_str),
            ));
            semantic.push(vocabulary_id(
                &mut semantic_names,
                p.semantic.as_ref().map(Semantic::as_str),
            ));
        }
        (
            (count, points, normals, part, label, semantic),
            label_names,
            semantic_names,
        )
    });
    let (count, points, normals, part, label, semantic) = columns;
    let matrix = |v: Vec<f32>| {
        PyArray2::from_owned_array(
            py,
            Array2::from_shape_vec((count, 3), v).expect("three values per point"),
        )
        .unbind()
    };
    Ok(PointCloud {
        points: matrix(points),
        normals: matrix(normals),
        part: PyArray1::from_owned_array(py, Array1::from_vec(part)).unbind(),
        label: PyArray1::from_owned_array(py, Array1::from_vec(label)).unbind(),
        semantic: PyArray1::from_owned_array(py, Array1::from_vec(semantic)).unbind(),
        label_names,
        semantic_names,
    })
}

/// The knowledge base built into fame-func, loaded once per process.
fn default_kb() -> PyResult<Arc<RustKnowledgeBase>> {
    static DEFAULT: OnceLock<Arc<RustKnowledgeBase>> = OnceLock::new();
    if let Some(kb) = DEFAULT.get() {
        return Ok(Arc::clone(kb));
    }
    let kb = Arc::new(RustKnowledgeBase::default_model().map_err(|e| py_error(&e))?);
    Ok(Arc::clone(DEFAULT.get_or_init(|| kb)))
}

/// Category functionality models: scores how plausible a shape is as each category.
#[pyclass(module = "fame._native", frozen)]
#[derive(Clone)]
struct KnowledgeBase {
    inner: Arc<RustKnowledgeBase>,
}

/// How a shape scores ([`KnowledgeBase::score`]).
#[pyclass(module = "fame._native", frozen, get_all)]
struct Score {
    /// Plausibility in [0, 1], by `ranking`: `"whole"` (the default) the probability that a
    /// person would keep the shape (every part earning its place, the tests of `fame check`,
    /// calibrated on judged shapes); `"paper"` the paper's rule, the best score of the
    /// shape's own categories (of its most probable category for a shape of none).
    plausibility: f64,
    /// The paper's plausibility, whatever the ranking.
    paper_plausibility: f64,
    /// How many functions work in place (`"whole"`), or how many categories score above 0.9
    /// (`"paper"`).
    multi_functionality: usize,
    /// The tests of `fame check` that failed (empty when every part works in place).
    failed_tests: Vec<String>,
    /// What they found, one line each.
    findings: Vec<String>,
    /// The category plausibility is taken from, if any was scored.
    category: Option<String>,
    /// The names of the parts of that category's best-matching subset.
    parts: Vec<String>,
    /// Every scored category's score.
    per_category: BTreeMap<String, f64>,
}

#[pymethods]
impl Score {
    fn __repr__(&self) -> String {
        format!(
            "Score(plausibility={:.4}, multi_functionality={}, category={})",
            self.plausibility,
            self.multi_functionality,
            py_repr(self.category.as_deref())
        )
    }
}

#[pymethods]
impl KnowledgeBase {
    /// The knowledge base built into fame-func (trained on the shipped library).
    #[staticmethod]
    fn default() -> PyResult<Self> {
        Ok(KnowledgeBase {
            inner: default_kb()?,
        })
    }

    /// Reads a knowledge base that `fame train` wrote.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let kb = py
            .detach(move || RustKnowledgeBase::load(&path))
            .map_err(|e| py_error(&e))?;
        Ok(KnowledgeBase {
            inner: Arc::new(kb),
        })
    }

    /// The categories it models.
    #[getter]
    fn categories(&self) -> Vec<String> {
        self.inner
            .models
            .iter()
            .map(|m| m.category.to_string())
            .collect()
    }

    /// Scores a shape by functionality partial matching against every category (the
    /// reverse beam search; `simplified` for the paper's simplified matching), then judges
    /// it whole (`ranking="whole"`, the default) or by the paper's rule (`ranking="paper"`).
    #[pyo3(signature = (shape, simplified = false, ranking = "whole"))]
    fn score(
        &self,
        py: Python<'_>,
        shape: &Shape,
        simplified: bool,
        ranking: &str,
    ) -> PyResult<Score> {
        let whole = match ranking {
            "whole" => true,
            "paper" => false,
            other => {
                return Err(FameError::new_err(format!(
                    "ranking: {other:?}; use \"whole\" or \"paper\""
                )));
            }
        };
        let kb = Arc::clone(&self.inner);
        let shape = Arc::clone(&shape.inner);
        let judged = py
            .detach(move || {
                let params = fame_func::PartialParams::for_any_category();
                if simplified {
                    kb.simplified_match(&shape, &params)
                } else {
                    kb.partial_match(&shape, &params)
                }
                .map(|m| {
                    let j = fame_func::whole::judge(
                        &shape,
                        &fame_func::ModelSet::from(&*kb),
                        m,
                        &fame_func::check::CheckParams::default(),
                    );
                    (j, shape)
                })
            })
            .map_err(|e| py_error(&e))?;
        let (judgement, shape) = judged;
        let matched = &judgement.matched;
        let judged = matched.judged_category();
        let check = &judgement.check;
        Ok(Score {
            plausibility: if whole {
                judgement.plausibility
            } else {
                matched.plausibility
            },
            paper_plausibility: matched.plausibility,
            multi_functionality: if whole {
                judgement.multi_functionality
            } else {
                matched.multi_functionality
            },
            failed_tests: check
                .tests
                .iter()
                .filter(|t| !check.passed_test(**t))
                .map(|t| t.name().to_string())
                .collect(),
            findings: check.findings.iter().map(|f| f.to_string()).collect(),
            category: judged.map(|c| c.category.to_string()),
            parts: judged.map_or_else(Vec::new, |c| {
                c.judged()
                    .parts
                    .iter()
                    .filter_map(|&i| shape.parts.get(i).map(|p| p.name.clone()))
                    .collect()
            }),
            per_category: matched
                .categories
                .iter()
                .map(|c| (c.category.to_string(), c.score))
                .collect(),
        })
    }

    fn __repr__(&self) -> String {
        format!("KnowledgeBase(categories={})", self.inner.models.len())
    }
}

fn kb_or_default(kb: Option<&KnowledgeBase>) -> PyResult<Arc<RustKnowledgeBase>> {
    match kb {
        Some(kb) => Ok(Arc::clone(&kb.inner)),
        None => default_kb(),
    }
}

fn labels_of(labels: &[String]) -> PyResult<std::collections::BTreeSet<Label>> {
    labels
        .iter()
        .enumerate()
        .map(|(i, name)| {
            Label::try_new(name).map_err(|e| FameError::new_err(format!("labels[{i}]: {e}")))
        })
        .collect()
}

/// A run folder (`run.json`, `gen-NNN/`): the generations of an evolution, resumable, and
/// made in one process ([`Run::step`]) or in shards ([`Run::write_shard`], then
/// [`Run::merge_shards`]) with byte-identical results.
#[pyclass(module = "fame._native")]
struct Run {
    inner: RustRun,
}

#[pymethods]
impl Run {
    /// Creates a run in `dir` (absent or empty) from an initial population.
    #[staticmethod]
    #[pyo3(signature = (
        dir, population, *, labels = Vec::new(), generations = 3, seed = 0, keep = 4,
        max_offspring = fame_evolve::EvolveConfig::DEFAULT_MAX_OFFSPRING, simplified = false,
        multi_functionality = false, all_categories = false, space_filter = false,
        paper_filters = false, paper_ranking = false
    ))]
    #[allow(clippy::too_many_arguments)]
    fn create(
        py: Python<'_>,
        dir: PathBuf,
        population: Vec<PyRef<'_, Shape>>,
        labels: Vec<String>,
        generations: usize,
        seed: u64,
        keep: usize,
        max_offspring: usize,
        simplified: bool,
        multi_functionality: bool,
        all_categories: bool,
        space_filter: bool,
        paper_filters: bool,
        paper_ranking: bool,
    ) -> PyResult<Self> {
        let user_labels = labels_of(&labels)?;
        let parents: Vec<fame_geom::Shape> =
            population.iter().map(|s| (*s.inner).clone()).collect();
        if keep < 2 {
            return Err(FameError::new_err(
                "keep: at least two offspring must become the next parents",
            ));
        }
        let present: std::collections::BTreeSet<Label> =
            parents.iter().flat_map(|p| p.labels()).collect();
        if let Some((i, absent)) = user_labels
            .iter()
            .enumerate()
            .find(|(_, l)| !present.contains(*l))
        {
            return Err(FameError::new_err(format!(
                "labels[{i}]: no shape of the population has a part labelled {:?}",
                absent.as_str()
            )));
        }
        let config = RunConfig {
            seed,
            generations,
            user_labels,
            ranking: if multi_functionality {
                RankingName::MultiFunctionality
            } else if paper_ranking {
                RankingName::Paper
            } else {
                RankingName::Plausibility
            },
            max_offspring,
            simplified,
            keep,
            categories: fame_evolve::population_categories(&parents),
            all_categories,
            space_filter,
            paper_filters,
        };
        let run = py
            .detach(move || RustRun::create(&dir, &parents, config))
            .map_err(|e| py_error(&e))?;
        Ok(Run { inner: run })
    }

    /// Opens an existing run.
    #[staticmethod]
    fn open(py: Python<'_>, dir: PathBuf) -> PyResult<Self> {
        let run = py
            .detach(move || RustRun::open(&dir))
            .map_err(|e| py_error(&e))?;
        Ok(Run { inner: run })
    }

    /// The run folder.
    #[getter]
    fn dir(&self) -> PathBuf {
        self.inner.dir().to_path_buf()
    }

    /// `run.json` as text (the Python layer reads it into records).
    fn record_json(&self) -> PyResult<String> {
        serde_json::to_string(self.inner.record())
            .map_err(|e| FameError::new_err(format!("run.json: {e}")))
    }

    /// The index of the generation a step would make next, `None` when the run is complete.
    #[getter]
    fn next_generation(&self) -> Option<usize> {
        self.inner.next_index()
    }

    /// Whether the run has all its generations.
    #[getter]
    fn is_complete(&self) -> bool {
        self.inner.is_complete()
    }

    /// Raises the run's number of generations to `generations` (saved with the next one).
    fn extend_to(&mut self, generations: usize) {
        self.inner.extend_to(generations);
    }

    /// Makes the offspring of the newest generation at `ranks` the next parents.
    fn select_parents(&mut self, py: Python<'_>, ranks: Vec<usize>) -> PyResult<()> {
        let inner = &mut self.inner;
        py.detach(move || inner.select_parents(&ranks))
            .map_err(|e| py_error(&e))
    }

    /// Evolves the next generation in this process and records it. Returns its index, or
    /// `None` when the run was complete.
    #[pyo3(signature = (kb = None, threads = None))]
    fn step(
        &mut self,
        py: Python<'_>,
        kb: Option<&KnowledgeBase>,
        threads: Option<usize>,
    ) -> PyResult<Option<usize>> {
        let kb = kb_or_default(kb)?;
        let inner = &mut self.inner;
        py.detach(move || {
            with_threads(threads, move || {
                let fitness = FunctionalFitness::for_run(&*kb, &inner.record().config);
                let keep = inner.record().config.keep;
                inner
                    .step(&fitness, &LfdDiversity::default(), &mut TopK(keep))
                    .map(|g| g.map(|g| g.index))
            })
        })?
        .map_err(|e| py_error(&e))
    }

    /// The shards of the next generation as `(start, end)` ranges of its crossovers.
    fn plan_shards(&self, py: Python<'_>, shards: usize) -> PyResult<Vec<(usize, usize)>> {
        let inner = &self.inner;
        py.detach(move || inner.plan_shards(shards))
            .map(|plan| plan.iter().map(|s| (s.start, s.end)).collect())
            .map_err(|e| py_error(&e))
    }

    /// Performs shard `shard` of `shards` of the next generation and writes its fragment
    /// (`shards/gen-NNN/KKK-of-NNN.json`) atomically. Returns what it wrote: `generation`,
    /// `shard`, `start`, `end`, `path`, `bytes`, `valid`.
    #[pyo3(signature = (shards, shard, kb = None, threads = None))]
    fn write_shard<'py>(
        &self,
        py: Python<'py>,
        shards: usize,
        shard: usize,
        kb: Option<&KnowledgeBase>,
        threads: Option<usize>,
    ) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let kb = kb_or_default(kb)?;
        let inner = &self.inner;
        let written = py
            .detach(move || {
                with_threads(threads, move || {
                    let fitness = FunctionalFitness::for_run(&*kb, &inner.record().config);
                    inner.write_shard(shards, shard, &fitness, &LfdDiversity::default())
                })
            })?
            .map_err(|e| py_error(&e))?;
        let out = pyo3::types::PyDict::new(py);
        out.set_item("generation", written.generation)?;
        out.set_item("shard", written.shard.index)?;
        out.set_item("start", written.shard.start)?;
        out.set_item("end", written.shard.end)?;
        out.set_item("path", written.path)?;
        out.set_item("bytes", written.bytes)?;
        out.set_item("valid", written.valid)?;
        Ok(out)
    }

    /// Performs shard `shard` of `shards` of the next generation and returns its fragment as
    /// JSON bytes, writing nothing: for a worker that does not share the run folder, whose
    /// driver then calls [`Run::write_fragment`].
    #[pyo3(signature = (shards, shard, kb = None, threads = None))]
    fn shard_fragment<'py>(
        &self,
        py: Python<'py>,
        shards: usize,
        shard: usize,
        kb: Option<&KnowledgeBase>,
        threads: Option<usize>,
    ) -> PyResult<Bound<'py, pyo3::types::PyBytes>> {
        let kb = kb_or_default(kb)?;
        let inner = &self.inner;
        let bytes = py
            .detach(move || {
                with_threads(threads, move || {
                    let fitness = FunctionalFitness::for_run(&*kb, &inner.record().config);
                    let fragment =
                        inner.shard_fragment(shards, shard, &fitness, &LfdDiversity::default())?;
                    serde_json::to_vec(&fragment).map_err(|e| fame_evolve::EvolveError::Invalid {
                        message: format!("serialising the fragment: {e}"),
                    })
                })
            })?
            .map_err(|e| py_error(&e))?;
        Ok(pyo3::types::PyBytes::new(py, &bytes))
    }

    /// Writes a fragment that [`Run::shard_fragment`] made elsewhere into this run's folder,
    /// where [`Run::write_shard`] would have written it. Returns its path.
    fn write_fragment(&self, py: Python<'_>, fragment: &[u8]) -> PyResult<PathBuf> {
        let parsed: fame_evolve::Fragment = serde_json::from_slice(fragment)
            .map_err(|e| FameError::new_err(format!("fragment: not a fragment: {e}")))?;
        let inner = &self.inner;
        py.detach(move || inner.write_fragment(&parsed))
            .map(|w| w.path)
            .map_err(|e| py_error(&e))
    }

    /// The shards of a split into `shards` whose fragment of the next generation is written.
    fn written_shards(&self, shards: usize) -> PyResult<Vec<usize>> {
        self.inner.written_shards(shards).map_err(|e| py_error(&e))
    }

    /// Merges the written fragments of the next generation, records it (byte-identical to
    /// [`Run::step`]) and removes the fragments. Returns the generation's index.
    #[pyo3(signature = (threads = None))]
    fn merge_shards(&mut self, py: Python<'_>, threads: Option<usize>) -> PyResult<usize> {
        let inner = &mut self.inner;
        py.detach(move || {
            with_threads(threads, move || {
                let keep = inner.record().config.keep;
                inner
                    .merge_shards(&LfdDiversity::default(), &mut TopK(keep))
                    .map(|g| g.index)
            })
        })?
        .map_err(|e| py_error(&e))
    }

    fn __repr__(&self) -> String {
        format!(
            "Run(dir={:?}, generations={})",
            self.inner.dir(),
            self.inner.record().generations.len()
        )
    }
}

/// The built-in functionality labels, in the order of their ids.
#[pyfunction]
fn known_labels() -> Vec<&'static str> {
    Label::KNOWN.to_vec()
}

/// The built-in semantic names, in the order of their ids.
#[pyfunction]
fn known_semantics() -> Vec<&'static str> {
    Semantic::KNOWN.to_vec()
}

/// The `fame._native` module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("FameError", m.py().get_type::<FameError>())?;
    m.add_class::<Shape>()?;
    m.add_class::<Part>()?;
    m.add_class::<PointCloud>()?;
    m.add_class::<KnowledgeBase>()?;
    m.add_class::<Score>()?;
    m.add_class::<Run>()?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(export_points, m)?)?;
    m.add_function(wrap_pyfunction!(known_labels, m)?)?;
    m.add_function(wrap_pyfunction!(known_semantics, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
