//! Weight files: a burnpack (`.bpk`) whose metadata carries the configuration and a format
//! version, and the import of the authors' PyTorch `state_dict`.

use burn::prelude::*;
use burn::store::burn_pack::{Bytes, Reader};
use burn::store::{BurnpackStore, FloatCastAdapter, ModuleSnapshot};
use burn::tensor::DType;

use crate::CvaeError;
use crate::config::MtgConfig;
use crate::model::Mtg;

/// Metadata key naming the file kind.
const KIND_KEY: &str = "vltgs-cvae.kind";
/// The only kind this crate writes.
const KIND: &str = "mtg-generator";
/// Metadata key of the format version.
const VERSION_KEY: &str = "vltgs-cvae.format-version";
/// Metadata key of the JSON configuration.
const CONFIG_KEY: &str = "vltgs-cvae.config";
/// The format version written; files with another version are refused.
pub const FORMAT_VERSION: u32 = 1;

/// Metadata key of the stored float precision (`"f32"` or `"f16"`).
const PRECISION_KEY: &str = "vltgs-cvae.precision";

/// Serialises a network and its configuration into one self-describing burnpack.
pub(crate) fn to_bytes(model: &Mtg, config: &MtgConfig) -> Result<Vec<u8>, CvaeError> {
    to_bytes_with(model, config, false)
}

/// [`to_bytes`], with the tensors stored as IEEE half floats when `half` (half the size; the
/// weights are read back as `f32`).
pub(crate) fn to_bytes_with(model: &Mtg, config: &MtgConfig, half: bool) -> Result<Vec<u8>, CvaeError> {
    let json = serde_json::to_string(config).map_err(|e| CvaeError::Config(e.to_string()))?;
    let mut store = BurnpackStore::from_bytes(None)
        .metadata(KIND_KEY, KIND)
        .metadata(VERSION_KEY, FORMAT_VERSION.to_string())
        .metadata(CONFIG_KEY, json)
        .metadata(PRECISION_KEY, if half { "f16" } else { "f32" });
    if half {
        store = store.with_to_adapter(FloatCastAdapter::to(DType::F16));
    }
    model.save_into(&mut store).map_err(|e| CvaeError::Weights(e.to_string()))?;
    let bytes = store.get_bytes().map_err(|e| CvaeError::Weights(e.to_string()))?;
    Ok(bytes.to_vec())
}

/// Reads the configuration stored in a weight file, checking its kind and version.
pub(crate) fn read_config(bytes: &Bytes) -> Result<MtgConfig, CvaeError> {
    let reader = Reader::from_bytes(bytes.clone()).map_err(|e| CvaeError::WeightFormat(e.to_string()))?;
    let meta = reader.metadata();
    match meta.get(KIND_KEY) {
        Some(kind) if kind == KIND => {}
        Some(kind) => return Err(CvaeError::WeightFormat(format!("file kind is {kind:?}, expected {KIND:?}"))),
        None => return Err(CvaeError::WeightFormat(format!("a burnpack without the {KIND_KEY:?} entry"))),
    }
    let version = meta.get(VERSION_KEY).and_then(|v| v.parse::<u32>().ok());
    if version != Some(FORMAT_VERSION) {
        return Err(CvaeError::WeightFormat(format!(
            "format version {version:?}, this build reads version {FORMAT_VERSION}"
        )));
    }
    let json = meta.get(CONFIG_KEY).ok_or_else(|| CvaeError::WeightFormat("no stored configuration".into()))?;
    let config =
        MtgConfig::from_json(json).map_err(|e| CvaeError::WeightFormat(format!("stored configuration: {e}")))?;
    config.validate()?;
    Ok(config)
}

/// Builds the network a weight file describes and loads its tensors.
pub(crate) fn from_bytes(bytes: Vec<u8>, device: &Device) -> Result<(Mtg, MtgConfig), CvaeError> {
    let bytes = Bytes::from_bytes_vec(bytes);
    let config = read_config(&bytes)?;
    let mut model = Mtg::init(&config, device);
    let mut store = BurnpackStore::from_bytes(Some(bytes)).with_from_adapter(FloatCastAdapter::to(DType::F32));
    model.load_from(&mut store).map_err(|e| CvaeError::Weights(e.to_string()))?;
    Ok((model, config))
}

/// How the authors' PyTorch names map onto this crate's modules: `(regex on the torch name,
/// replacement)`. The torch side is the released `MTG` module (`perception` + `generator` =
/// `DiversityDiagAE` with `w_others=True`, `activation_func=None`): `nn.Sequential` indices
/// count activations too, hence the gaps. torch `nn.Linear` weights are `[out, in]` and burn's
/// are `[in, out]`; burn-store's `PyTorchToBurnAdapter` transposes them and renames LayerNorm
/// `weight`/`bias` to `gamma`/`beta`. `nn.GRUCell`'s `weight_ih`/`weight_hh` stack the r, z, n
/// gates in the order this crate's GRU cell uses.
pub const PYTORCH_NAME_MAP: &[(&str, &str)] = &[
    (r"^perception\.lidar_model\.conv\.0\.", "lidar.conv1."),
    (r"^perception\.lidar_model\.conv\.2\.", "lidar.conv2."),
    (r"^perception\.lidar_model\.conv\.4\.", "lidar.conv3."),
    (r"^perception\.lidar_model\.conv\.6\.", "lidar.conv4."),
    (r"^perception\.lidar_model\.conv\.9\.", "lidar.fc1."),
    (r"^perception\.lidar_model\.conv\.11\.", "lidar.fc2."),
    (r"^perception\.lidar_model\.conv\.13\.", "lidar.fc3."),
    (r"^perception\.vel_model\.0\.", "velocity.fc1."),
    (r"^perception\.vel_model\.2\.", "velocity.fc2."),
    (r"^perception\.vel_model\.4\.", "velocity.fc3."),
    (r"^generator\.encoder\.0\.", "encoder.fc1."),
    (r"^generator\.encoder\.2\.", "encoder.fc2."),
    (r"^generator\.encoder\.4\.", "encoder.fc3."),
    (r"^generator\.encoder\.6\.", "encoder.fc4."),
    (r"^generator\.e_mu\.", "encoder.mu."),
    (r"^generator\.e_logvar\.", "encoder.logvar."),
    (r"^generator\.mlp\.0\.", "diversity.fc1."),
    (r"^generator\.mlp\.2\.", "diversity.fc2."),
    (r"^generator\.head_A\.", "diversity.head_a."),
    (r"^generator\.head_b\.", "diversity.head_b."),
    (r"^generator\.coverage_transformer\.self_attention\.attention\.proj_q\.", "attention.query."),
    (r"^generator\.coverage_transformer\.self_attention\.attention\.proj_k\.", "attention.key."),
    (r"^generator\.coverage_transformer\.self_attention\.attention\.proj_v\.", "attention.value."),
    (r"^generator\.coverage_transformer\.self_attention\.linear\.", "attention.output."),
    (r"^generator\.coverage_transformer\.self_attention\.norm_out\.", "attention.norm_attn."),
    (r"^generator\.coverage_transformer\.self_attention\.output\.0\.", "attention.ffn1."),
    (r"^generator\.coverage_transformer\.self_attention\.output\.2\.", "attention.ffn2."),
    (r"^generator\.coverage_transformer\.self_attention\.output\.4\.", "attention.norm_ffn."),
    (r"^generator\.coverage_transformer\.f_linear\.", "attention.final_linear."),
    (r"^generator\.coverage_mlp\.0\.", "fusion.fc1."),
    (r"^generator\.coverage_mlp\.2\.", "fusion.fc2."),
    (r"^generator\.decoder\.in_fc\.0\.", "decoder.init1."),
    (r"^generator\.decoder\.in_fc\.2\.", "decoder.init2."),
    (r"^generator\.decoder\.rnn\.weight_ih$", "decoder.gru.input.weight"),
    (r"^generator\.decoder\.rnn\.bias_ih$", "decoder.gru.input.bias"),
    (r"^generator\.decoder\.rnn\.weight_hh$", "decoder.gru.hidden.weight"),
    (r"^generator\.decoder\.rnn\.bias_hh$", "decoder.gru.hidden.bias"),
    (r"^generator\.decoder\.out_fc\.0\.", "decoder.step1."),
    (r"^generator\.decoder\.out_fc\.2\.", "decoder.step2."),
    (r"^generator\.decoder\.out_fc\.4\.", "decoder.step3."),
];

/// Loads a PyTorch checkpoint (`torch.save(model.state_dict())`, or a dict holding it under
/// `top_level_key`, e.g. `"model"` as the authors' trainer writes) into a network of `config`.
/// Every network tensor must be found with the right shape; torch tensors that map to nothing
/// are an error too, so a checkpoint of another architecture cannot load silently.
#[cfg(feature = "pytorch")]
pub(crate) fn from_pytorch(
    path: &std::path::Path,
    top_level_key: Option<&str>,
    config: &MtgConfig,
    device: &Device,
) -> Result<Mtg, CvaeError> {
    use burn::store::PytorchStore;

    if !path.is_file() {
        return Err(CvaeError::Io {
            path: path.to_path_buf(),
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"),
        });
    }
    config.validate()?;
    let mut store = PytorchStore::from_file(path).map_indices_contiguous(false);
    if let Some(key) = top_level_key {
        store = store.with_top_level_key(key);
    }
    for (from, to) in PYTORCH_NAME_MAP {
        store = store.with_key_remapping(*from, *to);
    }
    let mut model = Mtg::init(config, device);
    let result = model.load_from(&mut store).map_err(|e| CvaeError::Weights(e.to_string()))?;
    if !result.unused.is_empty() {
        return Err(CvaeError::Weights(format!("torch tensors with no place in the network: {:?}", result.unused)));
    }
    Ok(model)
}
