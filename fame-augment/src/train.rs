//! Training a [`PointNet`] on labelled clouds (AdamW, per-point cross-entropy) and measuring
//! it: per-point label accuracy and the mean IoU over part classes.

use candle_core::{Device, Tensor};
use candle_nn::{AdamW, Optimizer, ParamsAdamW};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::{Cloud, PointNet};

/// How a network is trained.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainConfig {
    /// Optimisation steps. The same for every training set of an experiment, so that a
    /// larger set gets no more training, only more varied batches.
    pub steps: usize,
    /// Clouds per batch.
    pub batch: usize,
    /// Points drawn (without replacement) from each cloud of a batch.
    pub points: usize,
    /// AdamW's learning rate; it falls linearly to a tenth of this over the steps.
    pub learning_rate: f64,
    /// AdamW's weight decay.
    pub weight_decay: f64,
}

impl Default for TrainConfig {
    /// 2,000 steps of 8 clouds × 256 points, learning rate 2e-3, weight decay 1e-4.
    fn default() -> Self {
        TrainConfig {
            steps: 2000,
            batch: 8,
            points: 256,
            learning_rate: 2e-3,
            weight_decay: 1e-4,
        }
    }
}

/// Trains `net` on `clouds` (batches drawn with seed `seed`) and returns the loss of every
/// step. `progress` is called after each step with the step count done.
///
/// # Errors
/// No clouds, a cloud with fewer than [`TrainConfig::points`] points, or a candle error.
pub fn train(
    net: &PointNet,
    clouds: &[&Cloud],
    config: &TrainConfig,
    seed: u64,
    mut progress: impl FnMut(usize),
) -> anyhow::Result<Vec<f32>> {
    anyhow::ensure!(!clouds.is_empty(), "no training clouds");
    if let Some(c) = clouds.iter().find(|c| c.positions.len() < config.points) {
        anyhow::bail!(
            "{}: {} points, fewer than the {} a batch takes",
            c.name,
            c.positions.len(),
            config.points
        );
    }
    let mut optimiser = AdamW::new(
        net.vars(),
        ParamsAdamW {
            lr: config.learning_rate,
            weight_decay: config.weight_decay,
            ..ParamsAdamW::default()
        },
    )?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut losses = Vec::with_capacity(config.steps);
    let (b, p) = (config.batch.max(1), config.points);
    let mut order: Vec<u32> = Vec::new();
    for step in 0..config.steps {
        let mut xs = Vec::with_capacity(b * p * 3);
        let mut ys = Vec::with_capacity(b * p);
        for _ in 0..b {
            let cloud = clouds[rng.random_range(0..clouds.len())];
            let n = cloud.positions.len();
            order.clear();
            order.extend(0..n as u32);
            for i in 0..p {
                let j = rng.random_range(i..n);
                order.swap(i, j);
                let k = order[i] as usize;
                xs.extend_from_slice(&cloud.positions[k]);
                ys.push(cloud.classes[k] as u32);
            }
        }
        let x = Tensor::from_vec(xs, (b, p, 3), &Device::Cpu)?;
        let y = Tensor::from_vec(ys, b * p, &Device::Cpu)?;
        let logits = net.forward(&x)?.reshape((b * p, net.config().classes))?;
        let loss = candle_nn::loss::cross_entropy(&logits, &y)?;
        let fraction = step as f64 / config.steps.max(1) as f64;
        optimiser.set_learning_rate(config.learning_rate * (1.0 - 0.9 * fraction));
        optimiser.backward_step(&loss)?;
        losses.push(loss.to_scalar::<f32>()?);
        progress(step + 1);
    }
    Ok(losses)
}

/// Segmentation quality over a set of clouds.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// The share of all points whose class is predicted right.
    pub accuracy: f64,
    /// The mean over clouds of the mean over the task's classes of the intersection over
    /// union of predicted and true points, a class absent from both counting 1 (PointNet's
    /// part-segmentation mIoU).
    pub miou: f64,
    /// How many clouds were measured.
    pub clouds: usize,
}

/// Measures predictions `predicted` against the clouds' classes, over `classes` classes.
pub fn metrics(clouds: &[Cloud], predicted: &[Vec<u8>], classes: usize) -> Metrics {
    let mut right = 0usize;
    let mut total = 0usize;
    let mut miou = 0.0;
    for (cloud, predicted) in clouds.iter().zip(predicted) {
        let mut inter = vec![0usize; classes];
        let mut union = vec![0usize; classes];
        for (&t, &p) in cloud.classes.iter().zip(predicted) {
            total += 1;
            if t == p {
                right += 1;
                inter[t as usize] += 1;
                union[t as usize] += 1;
            } else {
                union[t as usize] += 1;
                if (p as usize) < classes {
                    union[p as usize] += 1;
                }
            }
        }
        miou += (0..classes)
            .map(|c| {
                if union[c] == 0 {
                    1.0
                } else {
                    inter[c] as f64 / union[c] as f64
                }
            })
            .sum::<f64>()
            / classes as f64;
    }
    Metrics {
        accuracy: if total == 0 {
            0.0
        } else {
            right as f64 / total as f64
        },
        miou: if clouds.is_empty() {
            0.0
        } else {
            miou / clouds.len() as f64
        },
        clouds: clouds.len(),
    }
}

/// Predicts every cloud with `net` and measures it ([`metrics`]).
pub fn evaluate(net: &PointNet, clouds: &[Cloud]) -> anyhow::Result<Metrics> {
    let points: Vec<&[[f32; 3]]> = clouds.iter().map(|c| c.positions.as_slice()).collect();
    let predicted = net.predict(&points, 16)?;
    Ok(metrics(clouds, &predicted, net.config().classes))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PointNetConfig;

    fn cloud(name: &str, offset: f32) -> Cloud {
        // Points below z = 0 are class 0, above class 1.
        let positions: Vec<[f32; 3]> = (0..64)
            .map(|i| {
                let t = i as f32 / 63.0;
                [
                    offset + 0.3 * (7.0 * t).sin(),
                    0.2 * (3.0 * t).cos(),
                    2.0 * t - 1.0,
                ]
            })
            .collect();
        let classes = positions.iter().map(|p| u8::from(p[2] > 0.0)).collect();
        Cloud {
            name: name.into(),
            positions,
            classes,
            origins: [name.to_string()].into(),
        }
    }

    #[test]
    fn a_tiny_network_learns_two_shapes() {
        let clouds = [cloud("a", -0.2), cloud("b", 0.3)];
        let refs: Vec<&Cloud> = clouds.iter().collect();
        let net = PointNet::new(&PointNetConfig::tiny(2), 5).unwrap();
        let before = evaluate(&net, &clouds).unwrap();
        let config = TrainConfig {
            steps: 60,
            batch: 2,
            points: 32,
            learning_rate: 1e-2,
            weight_decay: 0.0,
        };
        let mut calls = 0;
        let losses = train(&net, &refs, &config, 1, |_| calls += 1).unwrap();
        assert_eq!(calls, 60);
        let first: f32 = losses[..5].iter().sum::<f32>() / 5.0;
        let last: f32 = losses[55..].iter().sum::<f32>() / 5.0;
        assert!(last < 0.5 * first, "loss {first} -> {last}");
        let after = evaluate(&net, &clouds).unwrap();
        assert!(
            after.accuracy > 0.9 && after.accuracy > before.accuracy,
            "{before:?} -> {after:?}"
        );

        // The same seeds give the same losses, on one thread or two.
        let again = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| {
                    let net = PointNet::new(&PointNetConfig::tiny(2), 5).unwrap();
                    train(&net, &refs, &config, 1, |_| ()).unwrap()
                })
        };
        assert_eq!(again(1), losses);
        assert_eq!(again(2), losses);
        assert!(train(&net, &[], &config, 1, |_| ()).is_err());
    }

    #[test]
    fn metrics_count_absent_classes_as_one() {
        let c = Cloud {
            name: "c".into(),
            positions: vec![[0.0; 3]; 4],
            classes: vec![0, 0, 1, 1],
            origins: Default::default(),
        };
        let m = metrics(std::slice::from_ref(&c), &[vec![0, 1, 1, 1]], 3);
        assert!((m.accuracy - 0.75).abs() < 1e-12);
        // class 0: 1/2, class 1: 2/3, class 2 absent: 1
        assert!((m.miou - (0.5 + 2.0 / 3.0 + 1.0) / 3.0).abs() < 1e-12);
    }
}
