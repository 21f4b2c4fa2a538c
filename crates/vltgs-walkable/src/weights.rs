//! Weight files: a burnpack whose metadata carries the configuration and a format version
//! (the layout of `vltgs-cvae`'s, with this crate's kind).

use burn::prelude::*;
use burn::store::burn_pack::{Bytes, Reader};
use burn::store::{BurnpackStore, FloatCastAdapter, ModuleSnapshot};
use burn::tensor::DType;

use crate::WalkableError;
use crate::config::WalkableConfig;
use crate::net::WalkableNet;

const KIND_KEY: &str = "vltgs-walkable.kind";
const KIND: &str = "walkable-ground";
const VERSION_KEY: &str = "vltgs-walkable.format-version";
const CONFIG_KEY: &str = "vltgs-walkable.config";
const PRECISION_KEY: &str = "vltgs-walkable.precision";
/// The format version written; files with another version are refused.
pub const FORMAT_VERSION: u32 = 1;

/// The network and its configuration as one self-describing burnpack; tensors as half floats
/// when `half` (read back as `f32`).
pub(crate) fn to_bytes(net: &WalkableNet, config: &WalkableConfig, half: bool) -> Result<Vec<u8>, WalkableError> {
    let json = serde_json::to_string(config).map_err(|e| WalkableError::Config(e.to_string()))?;
    let mut store = BurnpackStore::from_bytes(None)
        .metadata(KIND_KEY, KIND)
        .metadata(VERSION_KEY, FORMAT_VERSION.to_string())
        .metadata(CONFIG_KEY, json)
        .metadata(PRECISION_KEY, if half { "f16" } else { "f32" });
    if half {
        store = store.with_to_adapter(FloatCastAdapter::to(DType::F16));
    }
    net.save_into(&mut store).map_err(|e| WalkableError::Weights(e.to_string()))?;
    let bytes = store.get_bytes().map_err(|e| WalkableError::Weights(e.to_string()))?;
    Ok(bytes.to_vec())
}

fn read_config(bytes: &Bytes) -> Result<WalkableConfig, WalkableError> {
    let reader = Reader::from_bytes(bytes.clone()).map_err(|e| WalkableError::WeightFormat(e.to_string()))?;
    let meta = reader.metadata();
    match meta.get(KIND_KEY) {
        Some(kind) if kind == KIND => {}
        Some(kind) => return Err(WalkableError::WeightFormat(format!("file kind is {kind:?}, expected {KIND:?}"))),
        None => return Err(WalkableError::WeightFormat(format!("a burnpack without the {KIND_KEY:?} entry"))),
    }
    let version = meta.get(VERSION_KEY).and_then(|v| v.parse::<u32>().ok());
    if version != Some(FORMAT_VERSION) {
        return Err(WalkableError::WeightFormat(format!(
            "format version {version:?}, this build reads version {FORMAT_VERSION}"
        )));
    }
    let json = meta.get(CONFIG_KEY).ok_or_else(|| WalkableError::WeightFormat("no stored configuration".into()))?;
    WalkableConfig::from_json(json).map_err(|e| WalkableError::WeightFormat(format!("stored configuration: {e}")))
}

/// Builds the network a weight file describes and loads its tensors.
pub(crate) fn from_bytes(bytes: Vec<u8>, device: &Device) -> Result<(WalkableNet, WalkableConfig), WalkableError> {
    let bytes = Bytes::from_bytes_vec(bytes);
    let config = read_config(&bytes)?;
    let mut net = WalkableNet::init(&config, device);
    let mut store = BurnpackStore::from_bytes(Some(bytes)).with_from_adapter(FloatCastAdapter::to(DType::F32));
    net.load_from(&mut store).map_err(|e| WalkableError::Weights(e.to_string()))?;
    Ok((net, config))
}
