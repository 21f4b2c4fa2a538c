//! Recordings of ROS 2 messages: reading any `ros2 bag` recording (MCAP files, rosbag2 SQLite
//! `.db3` files, bag directories of either) and writing MCAP (files that `ros2 bag play`,
//! Foxglove and the mcap CLI read, with `ros2msg` schemas and CDR payloads).

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Read, Seek, Write};
use std::path::Path;
use std::sync::Arc;

use crate::bag::Storage;
#[cfg(feature = "sqlite")]
use crate::db3::Db3;
pub(crate) use crate::message::{Channel, Topic};
pub use crate::message::{ChannelInfo, RawMessage};
use crate::schema::{MESSAGE_ENCODING, SCHEMA_ENCODING, schema_text};
use crate::{IoError, Result, RosMessage, cdr};

/// A recording: an MCAP file (held in memory), or a rosbag2 bag of `.db3` (SQLite, read from
/// disk as its messages are asked for) or `.mcap` files.
#[derive(Debug)]
pub struct Recording {
    pub(crate) source: Source,
}

#[derive(Debug)]
pub(crate) enum Source {
    /// One or more MCAP files (a split bag), in recording order.
    Mcap(Vec<Vec<u8>>),
    /// One or more rosbag2 SQLite files, in recording order.
    #[cfg(feature = "sqlite")]
    Sqlite(Vec<Db3>),
    /// A recording with messages of one more topic merged in by time (see
    /// [`Recording::with_still_odometry`]).
    Overlay { base: Box<Recording>, topic: Arc<Topic>, messages: Vec<(u64, Vec<u8>)> },
}

impl Recording {
    /// Opens a recording: an MCAP file, a rosbag2 `.db3` file, or a rosbag2 bag directory (or
    /// its `metadata.yaml`) of `.db3` or `.mcap` files. The format is told by the file's
    /// first bytes, not its name.
    pub fn open(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        if path.is_dir() {
            return Self::open_bag(path);
        }
        if path.file_name().is_some_and(|n| n == "metadata.yaml") {
            return Self::open_bag(path.parent().unwrap_or(Path::new(".")));
        }
        let mut head = [0u8; 16];
        let n = File::open(path).and_then(|mut f| read_up_to(&mut f, &mut head)).map_err(|e| IoError::file(path, e))?;
        if head[..n].starts_with(mcap::MAGIC) {
            let bytes = std::fs::read(path).map_err(|e| IoError::file(path, e))?;
            return Self::from_bytes(bytes);
        }
        if &head[..n] == SQLITE_MAGIC {
            return Ok(Self { source: sqlite_source(&[path.to_path_buf()])? });
        }
        Err(IoError::Recording {
            path: path.display().to_string(),
            reason: "neither an MCAP file, a rosbag2 SQLite (.db3) file nor a rosbag2 bag directory".into(),
        })
    }

    fn open_bag(dir: &Path) -> Result<Self> {
        let (storage, files) = crate::bag::files_of(dir)?;
        let source = match storage {
            Storage::Sqlite => sqlite_source(&files)?,
            Storage::Mcap => Source::Mcap(
                files
                    .iter()
                    .map(|f| {
                        let bytes = std::fs::read(f).map_err(|e| IoError::file(f, e))?;
                        check_mcap(&bytes)?;
                        Ok(bytes)
                    })
                    .collect::<Result<_>>()?,
            ),
        };
        Ok(Self { source })
    }

    /// A recording from the bytes of an MCAP file (checks the magic).
    pub fn from_bytes(bytes: Vec<u8>) -> Result<Self> {
        check_mcap(&bytes)?;
        Ok(Self { source: Source::Mcap(vec![bytes]) })
    }

    /// The storage format: `mcap` or `sqlite3` (rosbag2's names).
    pub fn storage(&self) -> &'static str {
        match &self.source {
            Source::Mcap(_) => "mcap",
            #[cfg(feature = "sqlite")]
            Source::Sqlite(_) => "sqlite3",
            Source::Overlay { base, .. } => base.storage(),
        }
    }

    /// The channels, from the summary section when the file has one, else by scanning the
    /// messages (a recording cut short by a crash has no summary: its channels are those seen
    /// before the cut). The channels of a split bag are merged by topic and type.
    pub fn channels(&self) -> Result<Vec<ChannelInfo>> {
        let per_file: Vec<Vec<ChannelInfo>> = match &self.source {
            Source::Mcap(files) => files.iter().map(|b| Ok(mcap_channels(b))).collect::<Result<_>>()?,
            #[cfg(feature = "sqlite")]
            Source::Sqlite(files) => files.iter().map(Db3::channels).collect::<Result<_>>()?,
            Source::Overlay { base, topic, messages } => vec![
                base.channels()?,
                vec![ChannelInfo {
                    topic: topic.topic.clone(),
                    schema_name: topic.schema_name.clone(),
                    message_encoding: topic.message_encoding.clone(),
                    message_count: messages.len() as u64,
                }],
            ],
        };
        let mut out: Vec<ChannelInfo> = Vec::new();
        for c in per_file.into_iter().flatten() {
            match out.iter_mut().find(|o| o.topic == c.topic && o.schema_name == c.schema_name) {
                Some(o) => o.message_count += c.message_count,
                None => out.push(c),
            }
        }
        Ok(out)
    }

    /// Every message in recording order: MCAP chunk order (which `ros2 bag` writes by log
    /// time), rosbag2 SQLite timestamp order; the files of a split bag one after the other.
    pub fn messages(&self) -> Result<Box<dyn Iterator<Item = Result<RawMessage<'_>>> + '_>> {
        Ok(match &self.source {
            Source::Mcap(files) => Box::new(files.iter().flat_map(|bytes| {
                crate::stream::BoundedMessageStream::new(bytes).map(|m| {
                    let m = m?;
                    Ok(RawMessage {
                        channel: Channel::Mcap(m.channel),
                        log_time: m.log_time,
                        publish_time: m.publish_time,
                        data: m.data,
                        _recording: std::marker::PhantomData,
                    })
                })
            })),
            #[cfg(feature = "sqlite")]
            Source::Sqlite(files) => {
                let streams = files.iter().map(Db3::messages).collect::<Result<Vec<_>>>()?;
                Box::new(streams.into_iter().flatten().map(|m| {
                    let (topic, time, data) = m?;
                    Ok(RawMessage {
                        channel: Channel::Topic(topic),
                        log_time: time,
                        publish_time: time,
                        data,
                        _recording: std::marker::PhantomData,
                    })
                }))
            }
            Source::Overlay { base, topic, messages } => {
                let extra = messages.iter().map(|(t, data)| RawMessage {
                    channel: Channel::Topic(topic.clone()),
                    log_time: *t,
                    publish_time: *t,
                    data: data.clone(),
                    _recording: std::marker::PhantomData,
                });
                Box::new(crate::message::merge_by_time(base.messages()?, extra))
            }
        })
    }

    /// Every message of one topic, decoded as `M`, with its log time (ns).
    pub fn read_topic<M: RosMessage>(&self, topic: &str) -> Result<Vec<(u64, M)>> {
        let mut out = Vec::new();
        for m in self.messages()? {
            let m = m?;
            if m.topic() == topic {
                out.push((m.log_time_ns(), m.decode::<M>()?));
            }
        }
        Ok(out)
    }
}

/// Reads as many bytes as fit in `buf` (fewer at the end of the file).
/// The first 16 bytes of every SQLite 3 database file.
const SQLITE_MAGIC: &[u8; 16] = b"SQLite format 3\0";

/// rosbag2 SQLite files, in recording order.
#[cfg(feature = "sqlite")]
fn sqlite_source(files: &[std::path::PathBuf]) -> Result<Source> {
    Ok(Source::Sqlite(files.iter().map(|f| Db3::open(f)).collect::<Result<_>>()?))
}

/// Without the `sqlite` feature a `.db3` recording is refused by name (the format is known,
/// the reader is not built in).
#[cfg(not(feature = "sqlite"))]
fn sqlite_source(files: &[std::path::PathBuf]) -> Result<Source> {
    Err(IoError::Recording {
        path: files.first().map_or_else(String::new, |f| f.display().to_string()),
        reason: "a rosbag2 SQLite (.db3) recording: this build of vltgs-io has no `sqlite` feature".into(),
    })
}

fn read_up_to(f: &mut File, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut n = 0;
    while n < buf.len() {
        match f.read(&mut buf[n..])? {
            0 => break,
            k => n += k,
        }
    }
    Ok(n)
}

fn check_mcap(bytes: &[u8]) -> Result<()> {
    if !bytes.starts_with(mcap::MAGIC) {
        return Err(IoError::Mcap(mcap::McapError::BadMagic));
    }
    check_chunk_sizes(bytes)
}

fn mcap_channels(bytes: &[u8]) -> Vec<ChannelInfo> {
    let mut out: BTreeMap<u16, ChannelInfo> = BTreeMap::new();
    let info = |c: &mcap::Channel<'_>| ChannelInfo {
        topic: c.topic.clone(),
        schema_name: c.schema.as_ref().map_or(String::new(), |s| s.name.clone()),
        message_encoding: c.message_encoding.clone(),
        message_count: 0,
    };
    if let Ok(Some(s)) = mcap::Summary::read(bytes)
        && let Some(stats) = &s.stats
    {
        for (id, c) in &s.channels {
            let mut i = info(c);
            i.message_count = stats.channel_message_counts.get(id).copied().unwrap_or(0);
            out.insert(*id, i);
        }
        return out.into_values().collect();
    }
    for m in crate::stream::BoundedMessageStream::new(bytes) {
        let Ok(m) = m else { break };
        out.entry(m.channel.id).or_insert_with(|| info(&m.channel)).message_count += 1;
    }
    out.into_values().collect()
}

/// The largest uncompressed chunk accepted whatever its compressed size, bytes.
const CHUNK_FLOOR: u64 = 256 << 20;
/// Beyond [`CHUNK_FLOOR`], how many times its compressed size a chunk may inflate to.
const CHUNK_MAX_RATIO: u64 = 1024;

/// The mcap reader allocates a chunk's declared uncompressed size before decompressing it, so a
/// corrupt or hostile size field would abort the process. Walk the top-level records first and
/// refuse chunks that claim to inflate beyond `max(256 MiB, 1024 x their compressed size)`
/// (zstd on real sensor data inflates 2-10x) or, uncompressed, to another size than they hold.
/// A truncated file just ends the walk; the reader reports it.
fn check_chunk_sizes(bytes: &[u8]) -> Result<()> {
    const CHUNK: u8 = 0x06;
    const FOOTER: u8 = 0x02;
    let u64_at = |i: usize| bytes.get(i..i.checked_add(8)?).map(|b| u64::from_le_bytes(b.try_into().unwrap_or([0; 8])));
    let mut at = mcap::MAGIC.len();
    while let (Some(&opcode), Some(len)) = (bytes.get(at), u64_at(at + 1)) {
        if opcode == FOOTER {
            break;
        }
        let body = at + 9;
        // the reader streams a chunk, so a chunk cut short still has its header read: check it
        // against the bytes really present
        let end =
            usize::try_from(len).ok().and_then(|l| body.checked_add(l)).map_or(bytes.len(), |e| e.min(bytes.len()));
        if opcode == CHUNK {
            let bad = |reason: String| IoError::invalid("MCAP chunk", reason);
            // start time, end time, uncompressed size, crc, compression string, records
            let Some(uncompressed) = u64_at(body + 16) else { break };
            let Some(name_len) = bytes.get(body + 28..body + 32) else { break };
            let name_len = u32::from_le_bytes(name_len.try_into().unwrap_or([0; 4])) as usize;
            let records_at = (body + 32).saturating_add(name_len);
            let compression = bytes.get(body + 32..records_at.min(end)).unwrap_or_default();
            let present = end.saturating_sub(records_at.saturating_add(8)) as u64;
            let records = u64_at(records_at).map_or(present, |r| r.min(present));
            let ok = if compression.is_empty() {
                uncompressed <= records
            } else {
                uncompressed <= CHUNK_FLOOR.max(records.saturating_mul(CHUNK_MAX_RATIO))
            };
            if !ok {
                return Err(bad(format!(
                    "at byte {at}: {records} bytes ({}) claim to inflate to {uncompressed}",
                    String::from_utf8_lossy(compression)
                )));
            }
        }
        if end >= bytes.len() {
            break;
        }
        at = end;
    }
    Ok(())
}

/// Writes ROS 2 messages into an MCAP file with the `ros2` profile, zstd chunks, `ros2msg`
/// schemas and CDR payloads. Channels are created on a topic's first message.
pub struct RecordingWriter<W: Write + Seek> {
    inner: mcap::Writer<W>,
    channels: BTreeMap<String, (u16, &'static str)>,
    sequence: u32,
}

impl RecordingWriter<BufWriter<File>> {
    /// Creates (or truncates) an MCAP file.
    pub fn create(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let f = File::create(path).map_err(|e| IoError::file(path, e))?;
        Self::new(BufWriter::new(f))
    }
}

impl<W: Write + Seek> RecordingWriter<W> {
    /// A writer into any seekable sink (a `Cursor<Vec<u8>>` for in-memory files).
    pub fn new(sink: W) -> Result<Self> {
        let inner = mcap::WriteOptions::new()
            .profile("ros2")
            .library(concat!("vltgs-io ", env!("CARGO_PKG_VERSION")))
            .compression(Some(mcap::Compression::Zstd))
            .create(sink)?;
        Ok(Self { inner, channels: BTreeMap::new(), sequence: 0 })
    }

    /// Writes one message at `log_time_ns` (ns since the epoch; also used as publish time).
    /// A topic keeps the type of its first message: writing another type to it is an error.
    pub fn write<M: RosMessage>(&mut self, topic: &str, log_time_ns: u64, msg: &M) -> Result<()> {
        let channel_id = match self.channels.get(topic) {
            Some(&(id, ty)) if ty == M::TYPE_NAME => id,
            Some(&(_, ty)) => {
                return Err(IoError::WrongType {
                    topic: topic.into(),
                    expected: ty.into(),
                    found: M::TYPE_NAME.into(),
                });
            }
            None => {
                let schema = self.inner.add_schema(M::TYPE_NAME, SCHEMA_ENCODING, schema_text::<M>().as_bytes())?;
                let id = self.inner.add_channel(schema, topic, MESSAGE_ENCODING, &BTreeMap::new())?;
                self.channels.insert(topic.to_string(), (id, M::TYPE_NAME));
                id
            }
        };
        let data = cdr::encode(msg)?;
        self.sequence = self.sequence.wrapping_add(1);
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: self.sequence,
            log_time: log_time_ns,
            publish_time: log_time_ns,
        };
        self.inner.write_to_known_channel(&header, &data)?;
        Ok(())
    }

    /// Whether a message was written on `topic` already (e.g. to write `/tf_static` once).
    pub fn has_topic(&self, topic: &str) -> bool {
        self.channels.contains_key(topic)
    }

    /// Writes the summary and footer and gives back the sink.
    pub fn finish(mut self) -> Result<W> {
        self.inner.finish()?;
        Ok(self.inner.into_inner())
    }
}
