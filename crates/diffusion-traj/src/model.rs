//! [`DiffusionModel`]: construction, saving and loading (training in `training.rs`, sampling
//! in `sampling.rs`).

use std::path::Path;
use std::sync::OnceLock;

use candle_core::{DType, Device, Tensor, Var};
use candle_nn::{VarBuilder, VarMap};
use rand_chacha::ChaCha12Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::config::{Metadata, ModelConfig, FORMAT_VERSION};
use crate::dataset::{Normalizer, TrajectoryDataset};
use crate::denoiser::{Denoiser, MlpDenoiser};
use crate::error::{DiffusionError, Result};
use crate::packed_mlp::PackedMlp;
use crate::packed_unet::PackedUNet;
use crate::schedule::NoiseSchedule;
use crate::unet::UNetDenoiser;

/// A trajectory diffusion model with an MLP denoiser and EMA weights.
pub struct DiffusionModel {
    pub(crate) meta: Metadata,
    pub(crate) schedule: NoiseSchedule,
    pub(crate) weights: VarMap,
    pub(crate) ema: VarMap,
    pub(crate) net: Network,
    pub(crate) ema_net: Network,
    /// The EMA network packed for sampling, made at the first sample after a change of
    /// weights.
    pub(crate) packed: OnceLock<PackedNet>,
}

/// A model's EMA network copied out of candle for sampling (`packed_mlp.rs`,
/// `packed_unet.rs`).
#[derive(Debug)]
pub(crate) enum PackedNet {
    Mlp(Box<PackedMlp>),
    UNet(Box<PackedUNet>),
}

impl PackedNet {
    /// The predicted noise for `rows` trajectories `x` at step `t` with context rows
    /// `context`, as the network's `Denoiser::predict` computes it.
    pub(crate) fn predict(&self, x: &[f32], t: usize, context: &[f32], rows: usize) -> Vec<f32> {
        match self {
            PackedNet::Mlp(net) => net.predict(x, t, context, rows),
            PackedNet::UNet(net) => net.predict(x, t, context, rows),
        }
    }
}

/// The denoiser a model was configured with.
#[derive(Debug)]
pub(crate) enum Network {
    Mlp(MlpDenoiser),
    UNet(Box<UNetDenoiser>),
}

impl Network {
    fn new(meta: &Metadata, vb: VarBuilder<'_>) -> candle_core::Result<Self> {
        Ok(match &meta.config.unet {
            None => Network::Mlp(MlpDenoiser::new(
                &meta.config.mlp,
                meta.horizon * meta.dim,
                meta.context_dim,
                vb,
            )?),
            Some(unet) => Network::UNet(Box::new(UNetDenoiser::new(
                unet,
                meta.horizon,
                meta.dim,
                meta.context_dim,
                vb,
            )?)),
        })
    }
}

impl Denoiser for Network {
    fn predict(&self, x: &Tensor, t: &Tensor, context: &Tensor) -> candle_core::Result<Tensor> {
        match self {
            Network::Mlp(net) => net.predict(x, t, context),
            Network::UNet(net) => net.predict(x, t, context),
        }
    }
}

impl std::fmt::Debug for DiffusionModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DiffusionModel")
            .field("meta", &self.meta)
            .finish()
    }
}

pub(crate) fn normal_vec(rng: &mut ChaCha12Rng, n: usize) -> Vec<f32> {
    (0..n).map(|_| StandardNormal.sample(rng)).collect()
}

impl DiffusionModel {
    /// A fresh model for `data`'s shapes, normalised on `data`.
    pub fn new(data: &TrajectoryDataset, config: ModelConfig) -> Result<Self> {
        let meta = Metadata {
            version: FORMAT_VERSION,
            horizon: data.horizon,
            dim: data.dim,
            condition_dim: data.condition_dim,
            context_dim: data.context_dim,
            config,
            normalizer: Normalizer::fit(data),
            training: None,
        };
        Self::from_metadata(meta)
    }

    fn from_metadata(meta: Metadata) -> Result<Self> {
        if meta.horizon == 0 || meta.dim == 0 || meta.condition_dim > meta.dim {
            return Err(DiffusionError::Config(format!(
                "horizon {} and dim {} must be >= 1, and condition_dim {} at most dim",
                meta.horizon, meta.dim, meta.condition_dim
            )));
        }
        meta.normalizer.validate(meta.dim)?;
        if !(0.0..1.0).contains(&meta.config.context_dropout) {
            return Err(DiffusionError::InvalidParameter {
                name: "context_dropout",
                value: meta.config.context_dropout,
                reason: "must be in [0, 1)",
            });
        }
        let schedule = NoiseSchedule::new(meta.config.schedule, meta.config.steps)?;
        let device = Device::Cpu;
        let weights = VarMap::new();
        let net = Network::new(
            &meta,
            VarBuilder::from_varmap(&weights, DType::F32, &device),
        )
        .map_err(|e| DiffusionError::Config(e.to_string()))?;
        let ema = VarMap::new();
        let ema_net = Network::new(&meta, VarBuilder::from_varmap(&ema, DType::F32, &device))
            .map_err(|e| DiffusionError::Config(e.to_string()))?;
        seeded_init(&weights, meta.config.init_seed)?;
        copy_vars(&weights, &ema, 0.0)?;
        Ok(Self {
            meta,
            schedule,
            weights,
            ema,
            net,
            ema_net,
            packed: OnceLock::new(),
        })
    }

    /// The packed copy of the EMA network, made on first use.
    pub(crate) fn packed_net(&self) -> Result<&PackedNet> {
        if let Some(packed) = self.packed.get() {
            return Ok(packed);
        }
        let packed = match &self.ema_net {
            Network::Mlp(net) => PackedNet::Mlp(Box::new(PackedMlp::new(net)?)),
            Network::UNet(_) => {
                let m = &self.meta;
                let config = m.config.unet.ok_or_else(|| {
                    DiffusionError::Config("a U-Net network without a U-Net config".into())
                })?;
                PackedNet::UNet(Box::new(PackedUNet::new(
                    &config, m.horizon, m.dim, &self.ema,
                )?))
            }
        };
        // Another thread may have set it meanwhile: the copies are equal.
        Ok(self.packed.get_or_init(|| packed))
    }

    /// The metadata.
    pub fn metadata(&self) -> &Metadata {
        &self.meta
    }

    /// Turns x0 clipping ([`crate::ModelConfig::clip_denoised`]) on or off for sampling; it
    /// changes no weight, only how [`DiffusionModel::sample`] steps. `Err` when turning it on
    /// for a model whose normaliser stores no data range (metadata written before the range
    /// was stored); the model is then left as it was.
    pub fn set_clip_denoised(&mut self, on: bool) -> Result<()> {
        if on {
            crate::sampling::DataRange::require(&self.meta)?;
        }
        self.meta.config.clip_denoised = on;
        Ok(())
    }

    pub(crate) fn check_shapes(&self, data: &TrajectoryDataset) -> Result<()> {
        let m = &self.meta;
        if (data.horizon, data.dim, data.condition_dim, data.context_dim)
            != (m.horizon, m.dim, m.condition_dim, m.context_dim)
        {
            return Err(DiffusionError::Data(format!(
                "dataset shape (horizon {}, dim {}, condition {}, context {}) differs from the model's ({}, {}, {}, {})",
                data.horizon, data.dim, data.condition_dim, data.context_dim, m.horizon, m.dim, m.condition_dim, m.context_dim
            )));
        }
        Ok(())
    }

    /// 1 on the conditioned entries (step 0's first condition_dim values), as (1, width).
    pub(crate) fn condition_mask(&self, _b: usize) -> Result<Tensor> {
        let w = self.meta.horizon * self.meta.dim;
        let m: Vec<f32> = (0..w)
            .map(|k| {
                if k < self.meta.condition_dim {
                    1.0
                } else {
                    0.0
                }
            })
            .collect();
        Ok(Tensor::from_vec(m, (1, w), &Device::Cpu)?)
    }

    /// Writes `DIR/model.safetensors` (EMA weights), then `DIR/model.json` (metadata with
    /// the weights' SHA-256), each to a synced temporary file then renamed. A save killed at
    /// any moment leaves the previous pair, or the new weights beside the previous metadata,
    /// whose digest no longer matches: [`DiffusionModel::load`] refuses that pair, so two
    /// models never pass as one. Two saves into one directory at once can leave either's
    /// files; the digest refuses a mix of them too.
    pub fn save(&self, dir: &Path) -> Result<()> {
        let io = |p: &Path| {
            let path = p.display().to_string();
            move |e: std::io::Error| DiffusionError::File {
                path: path.clone(),
                message: e.to_string(),
            }
        };
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let weights = dir.join("model.safetensors");
        let tmp = dir.join(".model.safetensors.tmp");
        self.ema.save(&tmp).map_err(|e| DiffusionError::File {
            path: tmp.display().to_string(),
            message: e.to_string(),
        })?;
        let bytes = std::fs::read(&tmp).map_err(io(&tmp))?;
        std::fs::File::open(&tmp)
            .and_then(|f| f.sync_all())
            .map_err(io(&tmp))?;
        let file = ModelFile {
            meta: self.meta.clone(),
            weights_sha256: sha256_hex(&bytes),
        };
        let json = serde_json::to_string_pretty(&file)
            .map_err(|e| DiffusionError::Candle(e.to_string()))?;
        let meta_tmp = dir.join(".model.json.tmp");
        write_synced(&meta_tmp, json.as_bytes()).map_err(io(&meta_tmp))?;
        std::fs::rename(&tmp, &weights).map_err(io(&weights))?;
        std::fs::rename(&meta_tmp, dir.join("model.json")).map_err(io(&dir.join("model.json")))
    }

    /// Loads a model saved by [`DiffusionModel::save`]; `Err` naming the file if it is
    /// missing, of another version, truncated or of another shape, if the weights are not the
    /// ones the metadata was saved with (their SHA-256), if a weight the configuration needs
    /// is missing, or if the file holds a weight the configuration does not use.
    pub fn load(dir: &Path) -> Result<Self> {
        let meta_path = dir.join("model.json");
        let bad = |p: &Path, m: String| DiffusionError::File {
            path: p.display().to_string(),
            message: m,
        };
        let text =
            std::fs::read_to_string(&meta_path).map_err(|e| bad(&meta_path, e.to_string()))?;
        let version = serde_json::from_str::<serde_json::Value>(&text)
            .ok()
            .and_then(|v| v.get("version").and_then(serde_json::Value::as_u64));
        if version.is_some_and(|v| v != u64::from(FORMAT_VERSION)) {
            return Err(bad(
                &meta_path,
                format!(
                    "format version {} (this crate reads {FORMAT_VERSION}; version 1 recorded no digest of the weights)",
                    version.unwrap_or_default()
                ),
            ));
        }
        let ModelFile {
            meta,
            weights_sha256: digest,
        } = serde_json::from_str(&text)
            .map_err(|e| bad(&meta_path, format!("not model metadata: {e}")))?;
        if meta.version != FORMAT_VERSION {
            return Err(bad(
                &meta_path,
                format!(
                    "format version {} (this crate reads {FORMAT_VERSION}; version 1 recorded no digest of the weights)",
                    meta.version
                ),
            ));
        }
        let mut model = Self::from_metadata(meta).map_err(|e| bad(&meta_path, e.to_string()))?;
        let weights = dir.join("model.safetensors");
        if !weights.exists() {
            return Err(bad(&weights, "missing".into()));
        }
        let bytes = std::fs::read(&weights).map_err(|e| bad(&weights, e.to_string()))?;
        if sha256_hex(&bytes) != digest {
            return Err(bad(
                &weights,
                format!(
                    "not the weights model.json was saved with (SHA-256 {}, model.json records {digest:?}): a save was interrupted, or the files are of two models",
                    sha256_hex(&bytes)
                ),
            ));
        }
        set_weights(&model.ema, &bytes).map_err(|m| bad(&weights, m))?;
        check_weights_finite(&model.ema).map_err(|m| bad(&weights, m))?;
        copy_vars(&model.ema, &model.weights, 0.0)?;
        model.packed = OnceLock::new();
        Ok(model)
    }
}

/// `model.json`: the metadata, and the SHA-256 of the `model.safetensors` saved with it (hex),
/// so that a load refuses weights of another save.
#[derive(serde::Serialize, serde::Deserialize)]
struct ModelFile {
    #[serde(flatten)]
    meta: Metadata,
    weights_sha256: String,
}

/// SHA-256 of `bytes`, as lowercase hex.
fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::{Digest, Sha256};
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Writes `bytes` to a new file at `path` and syncs it.
fn write_synced(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    let mut file = std::fs::File::create(path)?;
    file.write_all(bytes)?;
    file.sync_all()
}

/// Sets every variable of `weights` from the safetensors `bytes`; `Err` naming a weight the
/// file lacks, one of another shape, or one in the file that no variable uses.
fn set_weights(weights: &VarMap, bytes: &[u8]) -> std::result::Result<(), String> {
    let tensors = candle_core::safetensors::load_buffer(bytes, &Device::Cpu)
        .map_err(|e| format!("not a safetensors file: {e}"))?;
    let vars = weights
        .data()
        .lock()
        .map_err(|_| "the weights' lock is poisoned".to_string())?;
    let mut unused: Vec<&String> = tensors.keys().filter(|k| !vars.contains_key(*k)).collect();
    unused.sort();
    if let Some(name) = unused.first() {
        return Err(format!(
            "holds weight {name}, which the configuration in model.json does not use ({} unused)",
            unused.len()
        ));
    }
    let mut names: Vec<&String> = vars.keys().collect();
    names.sort();
    for name in names {
        let tensor = tensors.get(name).ok_or_else(|| {
            format!("lacks weight {name}, which the configuration in model.json needs")
        })?;
        let var = &vars[name];
        if tensor.dims() != var.as_tensor().dims() {
            return Err(format!(
                "weight {name} has shape {:?}; the configuration needs {:?}",
                tensor.dims(),
                var.as_tensor().dims()
            ));
        }
        let value = tensor
            .to_dtype(var.as_tensor().dtype())
            .map_err(|e| format!("weight {name}: {e}"))?;
        var.set(&value).map_err(|e| format!("weight {name}: {e}"))?;
    }
    Ok(())
}

/// `Err` naming the first weight tensor (in name order) with a NaN or infinite value.
fn check_weights_finite(weights: &VarMap) -> std::result::Result<(), String> {
    let vars = weights
        .data()
        .lock()
        .map_err(|_| "the weights' lock is poisoned".to_string())?;
    let mut names: Vec<&String> = vars.keys().collect();
    names.sort();
    for name in names {
        let values = vars[name]
            .as_tensor()
            .flatten_all()
            .and_then(|t| t.to_dtype(DType::F32))
            .and_then(|t| t.to_vec1::<f32>())
            .map_err(|e| format!("weight {name}: {e}"))?;
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(format!(
                "weight {name} is not finite (index {i} is {})",
                values[i]
            ));
        }
    }
    Ok(())
}

/// target = decay * target + (1 - decay) * source, variable by variable (same names).
/// Re-draws every weight from `seed` with candle's `linear` initialisation (weights, linear or
/// convolution, Kaiming normal, std sqrt(2 / fan_in); biases uniform within 1 / sqrt(fan_in);
/// group norms 1 and 0), in name order, so a fresh model, and so training, is reproducible
/// (candle's own init draws from a thread RNG).
fn seeded_init(weights: &VarMap, seed: u64) -> Result<()> {
    use rand::{Rng, SeedableRng};
    let vars = weights
        .data()
        .lock()
        .map_err(|_| DiffusionError::Candle("poisoned weights lock".into()))?;
    let mut names: Vec<&String> = vars.keys().collect();
    names.sort();
    let mut rng = ChaCha12Rng::seed_from_u64(seed);
    for name in names {
        let var = &vars[name];
        let dims = var.as_tensor().dims().to_vec();
        let n: usize = dims.iter().product();
        // A weight's fan-in: its dims after the first (linear: in; conv: in x kernel).
        let fan_in_of = |d: &[usize]| d.iter().skip(1).product::<usize>().max(1) as f64;
        let values: Vec<f32> = if name.ends_with("norm.weight") {
            vec![1.0; n]
        } else if name.ends_with("norm.bias") {
            vec![0.0; n]
        } else if dims.len() >= 2 {
            let std = (2.0 / fan_in_of(&dims)).sqrt();
            (0..n)
                .map(|_| {
                    let z: f64 = StandardNormal.sample(&mut rng);
                    (z * std) as f32
                })
                .collect()
        } else {
            let fan_in = vars
                .get(&name.replace("bias", "weight"))
                .map(|w| fan_in_of(w.as_tensor().dims()))
                .unwrap_or(n.max(1) as f64);
            let bound = 1.0 / fan_in.sqrt();
            (0..n)
                .map(|_| rng.gen_range(-bound..bound) as f32)
                .collect()
        };
        Var::set(var, &Tensor::from_vec(values, dims, &Device::Cpu)?)?;
    }
    Ok(())
}

pub(crate) fn copy_vars(source: &VarMap, target: &VarMap, decay: f64) -> Result<()> {
    let src = source
        .data()
        .lock()
        .map_err(|_| DiffusionError::Candle("poisoned weights lock".into()))?;
    let dst = target
        .data()
        .lock()
        .map_err(|_| DiffusionError::Candle("poisoned weights lock".into()))?;
    for (name, var) in src.iter() {
        let Some(t) = dst.get(name) else {
            return Err(DiffusionError::Candle(format!(
                "EMA has no variable {name}"
            )));
        };
        let blended = ((t.as_tensor() * decay)? + (var.as_tensor() * (1.0 - decay))?)?;
        Var::set(t, &blended)?;
    }
    Ok(())
}
