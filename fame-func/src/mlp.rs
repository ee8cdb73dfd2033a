//! A small multi-layer perceptron classifier, trained deterministically on the CPU.
//!
//! Used by the patch predictor ([`crate::predict`]): per point, the probabilities of a
//! category's proto-patches and of "no patch". Inputs are standardised with the training
//! mean and deviation, hidden layers are ReLU, the output is a softmax. Training minimises
//! the mean cross-entropy with Adam on mini-batches in a seeded order, with decoupled weight
//! decay, on one thread in a fixed order of operations, so the same data and seed give the
//! same weights bit for bit on any machine with IEEE f32 arithmetic.
//!
//! The network is a continuous function of its inputs, so predicted weight fields (and the
//! scores built from them) do not jump when float rounding moves a descriptor.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// One fully connected layer: `out = b + sum_i in_i w_i`, where `w_i` is row `i` of `w`
/// (`inputs x outputs`, row-major). Rows per input make both passes loops over contiguous
/// outputs without a floating-point reduction, which the compiler vectorises.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct Dense {
    pub(crate) inputs: usize,
    pub(crate) outputs: usize,
    pub(crate) w: Vec<f32>,
    pub(crate) b: Vec<f32>,
}

impl Dense {
    fn new(inputs: usize, outputs: usize, rng: &mut ChaCha8Rng) -> Self {
        // He initialisation for ReLU layers, from a uniform distribution of the same variance.
        let bound = (6.0 / inputs as f32).sqrt();
        let w = (0..inputs * outputs)
            .map(|_| (rng.random::<f32>() * 2.0 - 1.0) * bound)
            .collect();
        Dense {
            inputs,
            outputs,
            w,
            b: vec![0.0; outputs],
        }
    }

    #[inline]
    fn forward(&self, x: &[f32], out: &mut [f32]) {
        out.copy_from_slice(&self.b);
        for (&v, row) in x.iter().zip(self.w.chunks_exact(self.outputs)) {
            if v != 0.0 {
                for (o, w) in out.iter_mut().zip(row) {
                    *o += v * w;
                }
            }
        }
    }
}

/// Training options of [`Mlp::train`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct TrainOptions {
    pub(crate) epochs: usize,
    pub(crate) batch: usize,
    pub(crate) learning_rate: f32,
    pub(crate) weight_decay: f32,
    pub(crate) seed: u64,
}

impl Default for TrainOptions {
    fn default() -> Self {
        TrainOptions {
            epochs: 30,
            batch: 64,
            learning_rate: 3e-3,
            weight_decay: 1e-4,
            seed: 0xfa3e,
        }
    }
}

/// A ReLU multi-layer perceptron with a softmax output (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct Mlp {
    /// Per input, the training mean.
    pub(crate) mean: Vec<f32>,
    /// Per input, one over the training deviation (1 where the deviation vanishes).
    pub(crate) inv_std: Vec<f32>,
    pub(crate) layers: Vec<Dense>,
}

impl Mlp {
    /// Number of classes.
    pub(crate) fn classes(&self) -> usize {
        self.layers.last().map_or(0, |l| l.outputs)
    }

    /// Checks a network read from a file: `inputs` inputs, `classes` outputs, layers that
    /// chain, and weights of the sizes the layers say. `Err` names the field at fault.
    pub(crate) fn check(&self, inputs: usize, classes: usize) -> Result<(), (String, String)> {
        let bad = |field: String, message: String| Err((field, message));
        if self.mean.len() != inputs || self.inv_std.len() != inputs {
            return bad(
                "mean".into(),
                format!(
                    "has {} and {} values; the predictor has {inputs} inputs",
                    self.mean.len(),
                    self.inv_std.len()
                ),
            );
        }
        let mut width = inputs;
        for (k, l) in self.layers.iter().enumerate() {
            if l.inputs != width {
                return bad(
                    format!("layers[{k}].inputs"),
                    format!("is {}, but the layer before gives {width}", l.inputs),
                );
            }
            if l.w.len() != l.inputs * l.outputs || l.b.len() != l.outputs {
                return bad(
                    format!("layers[{k}].w"),
                    format!(
                        "has {} weights and {} biases for {} x {}",
                        l.w.len(),
                        l.b.len(),
                        l.outputs,
                        l.inputs
                    ),
                );
            }
            width = l.outputs;
        }
        if width != classes || self.layers.is_empty() {
            return bad(
                "layers".into(),
                format!("give {width} outputs; the predictor has {classes} classes"),
            );
        }
        Ok(())
    }

    /// The class probabilities of one input, written to `out` (`classes()` values);
    /// `scratch` is reused between calls.
    pub(crate) fn probabilities(&self, x: &[f32], scratch: &mut Scratch, out: &mut [f32]) {
        let acts = &mut scratch.acts;
        acts.resize(self.layers.len() + 1, Vec::new());
        acts[0].clear();
        acts[0].extend(
            x.iter()
                .zip(self.mean.iter().zip(&self.inv_std))
                .map(|(v, (m, s))| (v - m) * s),
        );
        for (k, layer) in self.layers.iter().enumerate() {
            let (before, after) = acts.split_at_mut(k + 1);
            let next = &mut after[0];
            next.resize(layer.outputs, 0.0);
            layer.forward(&before[k], next);
            if k + 1 < self.layers.len() {
                next.iter_mut().for_each(|v| *v = v.max(0.0));
            }
        }
        softmax(&acts[self.layers.len()], out);
    }

    /// Trains a network with hidden layers `hidden` on `n` inputs (`xs`, `n x inputs`
    /// row-major) and their classes (`ys`, each `< classes`).
    pub(crate) fn train(
        xs: &[f32],
        ys: &[u8],
        inputs: usize,
        classes: usize,
        hidden: &[usize],
        options: &TrainOptions,
    ) -> Self {
        let n = ys.len();
        debug_assert_eq!(xs.len(), n * inputs);
        let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
        let (mean, inv_std) = standardisation(xs, inputs, n);
        let mut sizes = vec![inputs];
        sizes.extend_from_slice(hidden);
        sizes.push(classes);
        let layers: Vec<Dense> = sizes
            .windows(2)
            .map(|w| Dense::new(w[0], w[1], &mut rng))
            .collect();
        let mut net = Mlp {
            mean,
            inv_std,
            layers,
        };
        if n == 0 || classes == 0 {
            return net;
        }
        let x_std: Vec<f32> = xs
            .chunks_exact(inputs)
            .flat_map(|row| {
                row.iter()
                    .zip(net.mean.iter().zip(&net.inv_std))
                    .map(|(v, (m, s))| (v - m) * s)
                    .collect::<Vec<_>>()
            })
            .collect();
        let mut adam = Adam::new(&net.layers);
        let mut grads: Vec<Dense> = net.layers.iter().map(Dense::zeroed).collect();
        let mut order: Vec<usize> = (0..n).collect();
        let mut acts: Vec<Vec<f32>> = sizes.iter().map(|&s| vec![0.0; s]).collect();
        let mut deltas: Vec<Vec<f32>> = sizes.iter().map(|&s| vec![0.0; s]).collect();
        let batch = options.batch.max(1);
        for _ in 0..options.epochs {
            // Fisher-Yates with the seeded stream.
            for i in (1..n).rev() {
                let j = rng.random_range(0..=i);
                order.swap(i, j);
            }
            for chunk in order.chunks(batch) {
                grads.iter_mut().for_each(Dense::clear);
                for &i in chunk {
                    acts[0].copy_from_slice(&x_std[i * inputs..(i + 1) * inputs]);
                    for (k, layer) in net.layers.iter().enumerate() {
                        let (before, after) = acts.split_at_mut(k + 1);
                        layer.forward(&before[k], &mut after[0]);
                        if k + 1 < net.layers.len() {
                            after[0].iter_mut().for_each(|v| *v = v.max(0.0));
                        }
                    }
                    // Softmax cross-entropy: d loss / d logits = p - onehot.
                    let last = net.layers.len();
                    let logits = acts[last].clone();
                    softmax(&logits, &mut deltas[last]);
                    deltas[last][usize::from(ys[i])] -= 1.0;
                    for k in (0..last).rev() {
                        let layer = &net.layers[k];
                        let g = &mut grads[k];
                        let delta = &deltas[k + 1];
                        for (gb, d) in g.b.iter_mut().zip(delta) {
                            *gb += d;
                        }
                        for (&a, row) in acts[k].iter().zip(g.w.chunks_exact_mut(layer.outputs)) {
                            if a != 0.0 {
                                for (gw, d) in row.iter_mut().zip(delta) {
                                    *gw += a * d;
                                }
                            }
                        }
                        if k > 0 {
                            let (lower, upper) = deltas.split_at_mut(k + 1);
                            let delta = &upper[0];
                            for ((p, &a), row) in lower[k]
                                .iter_mut()
                                .zip(&acts[k])
                                .zip(layer.w.chunks_exact(layer.outputs))
                            {
                                // ReLU: no gradient where the unit was off.
                                *p = if a > 0.0 { dot(row, delta) } else { 0.0 };
                            }
                        }
                    }
                }
                let scale = 1.0 / chunk.len() as f32;
                adam.step(&mut net.layers, &grads, scale, options);
            }
        }
        net
    }
}

impl Dense {
    fn zeroed(&self) -> Dense {
        Dense {
            inputs: self.inputs,
            outputs: self.outputs,
            w: vec![0.0; self.w.len()],
            b: vec![0.0; self.b.len()],
        }
    }

    fn clear(&mut self) {
        self.w.iter_mut().for_each(|v| *v = 0.0);
        self.b.iter_mut().for_each(|v| *v = 0.0);
    }
}

/// Reusable activations of [`Mlp::probabilities`].
#[derive(Clone, Debug, Default)]
pub(crate) struct Scratch {
    acts: Vec<Vec<f32>>,
}

/// A dot product in eight interleaved lanes (a fixed order, so deterministic, and one the
/// compiler vectorises).
#[inline]
fn dot(a: &[f32], b: &[f32]) -> f32 {
    let mut lanes = [0.0f32; 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..8 {
            lanes[k] += x[k] * y[k];
        }
    }
    let tail: f32 = ra.iter().zip(rb).map(|(x, y)| x * y).sum();
    lanes.iter().sum::<f32>() + tail
}

fn softmax(logits: &[f32], out: &mut [f32]) {
    let max = logits.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let mut sum = 0.0;
    for (o, &l) in out.iter_mut().zip(logits) {
        *o = (l - max).exp();
        sum += *o;
    }
    if sum > 0.0 && sum.is_finite() {
        out.iter_mut().for_each(|v| *v /= sum);
    } else {
        let u = 1.0 / out.len().max(1) as f32;
        out.iter_mut().for_each(|v| *v = u);
    }
}

/// Per input, the mean and one over the deviation of `n` rows.
fn standardisation(xs: &[f32], inputs: usize, n: usize) -> (Vec<f32>, Vec<f32>) {
    let mut mean = vec![0.0f64; inputs];
    let mut sq = vec![0.0f64; inputs];
    for row in xs.chunks_exact(inputs) {
        for (c, &v) in row.iter().enumerate() {
            mean[c] += f64::from(v);
            sq[c] += f64::from(v) * f64::from(v);
        }
    }
    let n = n.max(1) as f64;
    let m: Vec<f32> = mean.iter().map(|s| (s / n) as f32).collect();
    let inv: Vec<f32> = mean
        .iter()
        .zip(&sq)
        .map(|(s, q)| {
            let var = (q / n - (s / n) * (s / n)).max(0.0);
            if var > 1e-12 {
                (1.0 / var.sqrt()) as f32
            } else {
                1.0
            }
        })
        .collect();
    (m, inv)
}

/// Adam's moment estimates per parameter.
struct Adam {
    m: Vec<Dense>,
    v: Vec<Dense>,
    t: i32,
}

impl Adam {
    fn new(layers: &[Dense]) -> Self {
        Adam {
            m: layers.iter().map(Dense::zeroed).collect(),
            v: layers.iter().map(Dense::zeroed).collect(),
            t: 0,
        }
    }

    fn step(&mut self, layers: &mut [Dense], grads: &[Dense], scale: f32, o: &TrainOptions) {
        const B1: f32 = 0.9;
        const B2: f32 = 0.999;
        const EPS: f32 = 1e-8;
        self.t += 1;
        let c1 = 1.0 - B1.powi(self.t);
        let c2 = 1.0 - B2.powi(self.t);
        for (((layer, g), m), v) in layers
            .iter_mut()
            .zip(grads)
            .zip(&mut self.m)
            .zip(&mut self.v)
        {
            let update = |p: &mut [f32], g: &[f32], m: &mut [f32], v: &mut [f32], decay: bool| {
                for (((p, &g), m), v) in p.iter_mut().zip(g).zip(m).zip(v) {
                    let g = g * scale;
                    *m = B1 * *m + (1.0 - B1) * g;
                    *v = B2 * *v + (1.0 - B2) * g * g;
                    let step = (*m / c1) / ((*v / c2).sqrt() + EPS);
                    if decay {
                        *p -= o.learning_rate * o.weight_decay * *p;
                    }
                    *p -= o.learning_rate * step;
                }
            };
            update(&mut layer.w, &g.w, &mut m.w, &mut v.w, true);
            update(&mut layer.b, &g.b, &mut m.b, &mut v.b, false);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two interleaved spirals are not linearly separable; a small network separates them.
    #[test]
    fn learns_a_nonlinear_boundary_deterministically() {
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        for i in 0..400 {
            let t = i as f32 / 400.0 * 3.0 * std::f32::consts::PI;
            for (class, phase) in [(0u8, 0.0f32), (1, std::f32::consts::PI)] {
                let r = 0.1 + t / 10.0;
                xs.push(r * (t + phase).cos());
                xs.push(r * (t + phase).sin());
                ys.push(class);
            }
        }
        let options = TrainOptions {
            epochs: 200,
            ..TrainOptions::default()
        };
        let net = Mlp::train(&xs, &ys, 2, 2, &[32, 32], &options);
        let mut scratch = Scratch::default();
        let mut p = [0.0f32; 2];
        let mut right = 0;
        for (x, &y) in xs.chunks_exact(2).zip(&ys) {
            net.probabilities(x, &mut scratch, &mut p);
            assert!((p[0] + p[1] - 1.0).abs() < 1e-5);
            right += usize::from((p[1] > p[0]) == (y == 1));
        }
        assert!(
            right as f32 / ys.len() as f32 > 0.95,
            "{right} of {}",
            ys.len()
        );
        // The same data and seed give the same network, bit for bit.
        assert_eq!(net, Mlp::train(&xs, &ys, 2, 2, &[32, 32], &options));
    }
}
