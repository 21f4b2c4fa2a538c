//! rosbag2 bag directories: `metadata.yaml` names the storage (`sqlite3` or `mcap`) and the
//! files, in recording order (a bag split by size or duration has several).

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::{IoError, Result};

/// The storage plugin of a bag.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Storage {
    /// `.db3` files.
    Sqlite,
    /// `.mcap` files.
    Mcap,
}

impl Storage {
    fn extension(self) -> &'static str {
        match self {
            Self::Sqlite => "db3",
            Self::Mcap => "mcap",
        }
    }
}

/// The part of `metadata.yaml` that says where the messages are.
#[derive(Debug, Deserialize)]
struct Metadata {
    rosbag2_bagfile_information: BagInfo,
}

#[derive(Debug, Deserialize)]
struct BagInfo {
    storage_identifier: String,
    #[serde(default)]
    relative_file_paths: Vec<String>,
    #[serde(default)]
    compression_format: String,
    #[serde(default)]
    compression_mode: String,
}

/// The storage and files of a bag directory: from its `metadata.yaml`, or, without one, the
/// `.db3` or `.mcap` files it holds (sorted by name, as rosbag2 numbers splits `_0`, `_1`, ...).
pub(crate) fn files_of(dir: &Path) -> Result<(Storage, Vec<PathBuf>)> {
    let bad = |reason: String| IoError::Recording { path: dir.display().to_string(), reason };
    let meta_path = dir.join("metadata.yaml");
    if !meta_path.exists() {
        return files_without_metadata(dir);
    }
    let text = std::fs::read_to_string(&meta_path).map_err(|e| IoError::file(&meta_path, e))?;
    let meta: Metadata = serde_norway::from_str(&text).map_err(|e| IoError::Recording {
        path: meta_path.display().to_string(),
        reason: format!("not rosbag2 metadata: {e}"),
    })?;
    let info = meta.rosbag2_bagfile_information;
    let storage = match info.storage_identifier.as_str() {
        "sqlite3" => Storage::Sqlite,
        "mcap" => Storage::Mcap,
        other => return Err(bad(format!("storage `{other}` is not supported (sqlite3 and mcap are)"))),
    };
    if !info.compression_format.is_empty() || !info.compression_mode.is_empty() {
        return Err(bad(format!(
            "compressed bag ({} {}): decompress it first (`ros2 bag decompress`)",
            info.compression_format, info.compression_mode
        )));
    }
    if info.relative_file_paths.is_empty() {
        return Err(bad("metadata.yaml lists no file".into()));
    }
    let files = info
        .relative_file_paths
        .iter()
        .map(|rel| {
            // rosbag2 before version 4 wrote paths with the bag's own directory in front, and
            // very old bags left the extension off
            let name = Path::new(rel).file_name().map(PathBuf::from).unwrap_or_default();
            let with_ext = name.with_extension(storage.extension());
            [dir.join(rel), dir.join(&name), dir.join(&with_ext)]
                .into_iter()
                .find(|p| p.is_file())
                .ok_or_else(|| bad(format!("metadata.yaml lists {rel}, which is not in the directory")))
        })
        .collect::<Result<Vec<_>>>()?;
    Ok((storage, files))
}

fn files_without_metadata(dir: &Path) -> Result<(Storage, Vec<PathBuf>)> {
    let entries = std::fs::read_dir(dir).map_err(|e| IoError::file(dir, e))?;
    let mut files: Vec<PathBuf> = Vec::new();
    for entry in entries {
        let path = entry.map_err(|e| IoError::file(dir, e))?.path();
        files.push(path);
    }
    files.sort();
    let of = |storage: Storage| -> Vec<PathBuf> {
        files.iter().filter(|p| p.extension().is_some_and(|e| e == storage.extension())).cloned().collect()
    };
    match (of(Storage::Sqlite), of(Storage::Mcap)) {
        (db3, mcap) if !db3.is_empty() && mcap.is_empty() => Ok((Storage::Sqlite, db3)),
        (db3, mcap) if db3.is_empty() && !mcap.is_empty() => Ok((Storage::Mcap, mcap)),
        (db3, _) => Err(IoError::Recording {
            path: dir.display().to_string(),
            reason: if db3.is_empty() {
                "a directory without metadata.yaml and without .db3 or .mcap files".into()
            } else {
                "a directory without metadata.yaml that holds both .db3 and .mcap files".into()
            },
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const META: &str = "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n  \
                        relative_file_paths:\n    - b_0.db3\n    - b_1.db3\n  compression_format: \"\"\n  \
                        compression_mode: \"\"\n";

    #[test]
    fn metadata_lists_the_files_in_order() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("metadata.yaml"), META).unwrap();
        std::fs::write(dir.path().join("b_1.db3"), b"").unwrap();
        let err = files_of(dir.path()).unwrap_err().to_string();
        assert!(err.contains("b_0.db3"), "{err}");
        std::fs::write(dir.path().join("b_0.db3"), b"").unwrap();
        let (storage, files) = files_of(dir.path()).unwrap();
        assert_eq!(storage, Storage::Sqlite);
        assert_eq!(files, [dir.path().join("b_0.db3"), dir.path().join("b_1.db3")]);
        // compressed bags and unknown storage are refused by name
        let zstd = META.replace("compression_format: \"\"", "compression_format: zstd");
        std::fs::write(dir.path().join("metadata.yaml"), zstd).unwrap();
        assert!(files_of(dir.path()).unwrap_err().to_string().contains("zstd"));
        std::fs::write(dir.path().join("metadata.yaml"), META.replace("sqlite3", "ros1")).unwrap();
        assert!(files_of(dir.path()).unwrap_err().to_string().contains("ros1"));
        std::fs::write(dir.path().join("metadata.yaml"), "just: [text").unwrap();
        assert!(files_of(dir.path()).unwrap_err().to_string().contains("metadata.yaml"));
    }

    #[test]
    fn without_metadata_the_files_decide() {
        let dir = tempfile::tempdir().unwrap();
        assert!(files_of(dir.path()).is_err());
        std::fs::write(dir.path().join("x_0.mcap"), b"").unwrap();
        assert_eq!(files_of(dir.path()).unwrap(), (Storage::Mcap, vec![dir.path().join("x_0.mcap")]));
        std::fs::write(dir.path().join("x_0.db3"), b"").unwrap();
        assert!(files_of(dir.path()).unwrap_err().to_string().contains("both"));
    }
}
