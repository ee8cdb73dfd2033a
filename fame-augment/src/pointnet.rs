//! A PointNet part-segmentation network (Qi et al. 2017) on candle's CPU tensors: a shared
//! per-point MLP, a max-pooled global feature, and a per-point head on the point's local
//! feature concatenated with the global one.
//!
//! Two things differ from the paper's network, both for a CPU budget of minutes:
//! - no input or feature transform networks (T-Nets): every shape of the library is upright
//!   and faces the same way, which is what the T-Nets learn to undo;
//! - no batch normalisation and narrower layers (defaults in [`PointNetConfig`]).
//!
//! candle's CPU random numbers cannot be seeded, so the weights are drawn here from a
//! seeded ChaCha stream (He-uniform weights, zero biases): one seed gives one network.

use candle_core::{D, DType, Device, Tensor, Var};
use candle_nn::{Linear, Module};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// The layer widths of a [`PointNet`].
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PointNetConfig {
    /// The shared MLP up to the local feature the head sees (input: x, y, z).
    pub local: Vec<usize>,
    /// The shared MLP from the local feature to the global feature, which is max-pooled
    /// over the points.
    pub global: Vec<usize>,
    /// The per-point head's hidden layers (input: local and global feature).
    pub head: Vec<usize>,
    /// The number of part classes.
    pub classes: usize,
}

impl PointNetConfig {
    /// The experiment's network for `classes` classes: local 3 → 32 → 64, global
    /// 64 → 128 (max-pooled), head 192 → 64 → 32 → classes; 25 k multiply-adds a point.
    /// PointNet's own widths are 64, 128, 1024 and 512, 256, 128.
    pub fn new(classes: usize) -> Self {
        PointNetConfig {
            local: vec![32, 64],
            global: vec![128],
            head: vec![64, 32],
            classes,
        }
    }

    /// A small network for tests: local 3 → 16, global 16 → 32, head 48 → 16 → classes.
    pub fn tiny(classes: usize) -> Self {
        PointNetConfig {
            local: vec![16],
            global: vec![32],
            head: vec![16],
            classes,
        }
    }
}

/// A PointNet segmentation network: a shared per-point MLP, a max-pooled global feature and
/// a per-point head on the local and global features. It has no T-Nets (the library's shapes
/// are aligned) and no batch normalisation, and it is narrower than PointNet
/// ([`PointNetConfig::new`]); its weights are drawn from a seeded ChaCha stream.
#[derive(Debug)]
pub struct PointNet {
    local: Vec<Linear>,
    global: Vec<Linear>,
    head: Vec<Linear>,
    out: Linear,
    vars: Vec<Var>,
    config: PointNetConfig,
}

impl PointNet {
    /// A network with freshly initialised weights drawn with seed `seed`.
    ///
    /// # Errors
    /// A layer width of 0, or fewer than two classes.
    pub fn new(config: &PointNetConfig, seed: u64) -> candle_core::Result<PointNet> {
        if config.classes < 2
            || config.local.is_empty()
            || config.global.is_empty()
            || config
                .local
                .iter()
                .chain(&config.global)
                .chain(&config.head)
                .any(|&w| w == 0)
        {
            candle_core::bail!(
                "a PointNet needs non-empty local and global MLPs, widths of at least 1 and two \
                 classes or more, got {config:?}"
            );
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut vars = Vec::new();
        let mut layer = |fan_in: usize, fan_out: usize| -> candle_core::Result<Linear> {
            // He-uniform: variance 2 / fan_in, for ReLU layers.
            let bound = (6.0 / fan_in as f32).sqrt();
            let weights: Vec<f32> = (0..fan_in * fan_out)
                .map(|_| bound * (2.0 * rng.random::<f32>() - 1.0))
                .collect();
            let w = Var::from_tensor(&Tensor::from_vec(weights, (fan_out, fan_in), &Device::Cpu)?)?;
            let b = Var::from_tensor(&Tensor::zeros(fan_out, DType::F32, &Device::Cpu)?)?;
            let linear = Linear::new(w.as_tensor().clone(), Some(b.as_tensor().clone()));
            vars.push(w);
            vars.push(b);
            Ok(linear)
        };
        let mut width = 3;
        let mut stack = |widths: &[usize], width: &mut usize| -> candle_core::Result<Vec<Linear>> {
            widths
                .iter()
                .map(|&w| {
                    let l = layer(*width, w);
                    *width = w;
                    l
                })
                .collect()
        };
        let local = stack(&config.local, &mut width)?;
        let local_width = width;
        let global = stack(&config.global, &mut width)?;
        let mut head_width = local_width + width;
        let head = stack(&config.head, &mut head_width)?;
        let out = layer(head_width, config.classes)?;
        Ok(PointNet {
            local,
            global,
            head,
            out,
            vars,
            config: config.clone(),
        })
    }

    /// The trainable tensors (weights and biases), for an optimiser.
    pub fn vars(&self) -> Vec<Var> {
        self.vars.clone()
    }

    /// The layer widths.
    pub fn config(&self) -> &PointNetConfig {
        &self.config
    }

    /// The number of trainable numbers.
    pub fn parameter_count(&self) -> usize {
        self.vars.iter().map(|v| v.elem_count()).sum()
    }

    /// Per-point class logits `(batch, points, classes)` of points `(batch, points, 3)`.
    pub fn forward(&self, points: &Tensor) -> candle_core::Result<Tensor> {
        let (_, n, _) = points.dims3()?;
        let mut local = points.clone();
        for l in &self.local {
            local = l.forward(&local)?.relu()?;
        }
        let mut global = local.clone();
        for l in &self.global {
            global = l.forward(&global)?.relu()?;
        }
        let (b, _, g) = global.dims3()?;
        let pooled = global.max_keepdim(1)?.broadcast_as((b, n, g))?;
        let mut h = Tensor::cat(&[&local, &pooled], D::Minus1)?;
        for l in &self.head {
            h = l.forward(&h)?.relu()?;
        }
        self.out.forward(&h)
    }

    /// The predicted class of every point of each cloud (`clouds[i]` is a list of x, y, z),
    /// in batches of `batch` clouds of the same size.
    pub fn predict(
        &self,
        clouds: &[&[[f32; 3]]],
        batch: usize,
    ) -> candle_core::Result<Vec<Vec<u8>>> {
        let mut out = Vec::with_capacity(clouds.len());
        let mut start = 0;
        while start < clouds.len() {
            let n = clouds[start].len();
            let mut end = start + 1;
            while end < clouds.len() && end - start < batch.max(1) && clouds[end].len() == n {
                end += 1;
            }
            let flat: Vec<f32> = clouds[start..end]
                .iter()
                .flat_map(|c| c.iter().flatten().copied())
                .collect();
            let x = Tensor::from_vec(flat, (end - start, n, 3), &Device::Cpu)?;
            let classes = self.forward(&x)?.argmax(D::Minus1)?.to_dtype(DType::U8)?;
            out.extend(classes.to_vec2::<u8>()?);
            start = end;
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_and_seeds() {
        let net = PointNet::new(&PointNetConfig::tiny(3), 1).unwrap();
        // 3*16+16, 16*32+32, 48*16+16, 16*3+3
        assert_eq!(net.parameter_count(), 64 + 544 + 784 + 51);
        let x = Tensor::zeros((2, 7, 3), DType::F32, &Device::Cpu).unwrap();
        assert_eq!(net.forward(&x).unwrap().dims(), &[2, 7, 3]);
        let same = PointNet::new(&PointNetConfig::tiny(3), 1).unwrap();
        let other = PointNet::new(&PointNetConfig::tiny(3), 2).unwrap();
        let w = |n: &PointNet| {
            n.vars()[0]
                .as_tensor()
                .flatten_all()
                .unwrap()
                .to_vec1::<f32>()
                .unwrap()
        };
        assert_eq!(w(&net), w(&same));
        assert_ne!(w(&net), w(&other));
        let cloud = [[0.1f32, 0.2, 0.3]; 5];
        let predicted = net.predict(&[&cloud, &cloud[..3]], 8).unwrap();
        assert_eq!(predicted.iter().map(Vec::len).collect::<Vec<_>>(), [5, 3]);
        assert!(
            PointNet::new(
                &PointNetConfig {
                    classes: 1,
                    ..PointNetConfig::tiny(3)
                },
                0
            )
            .is_err()
        );
    }
}
