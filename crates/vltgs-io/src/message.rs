//! The vocabulary every recording format shares: channels, topics and undecoded messages,
//! and merging message streams by time. Apart from `recording` so that the formats (`db3`)
//! and the recording's extensions (`still`) use it without depending on each other.

use std::sync::Arc;

use crate::schema::MESSAGE_ENCODING;
use crate::{IoError, Result, RosMessage, cdr};

/// A channel of a recording.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChannelInfo {
    /// Topic name, e.g. `/velodyne_points`.
    pub topic: String,
    /// Schema (ROS type) name, e.g. `sensor_msgs/msg/PointCloud2`; empty without a schema.
    pub schema_name: String,
    /// Message encoding (`cdr` for ROS 2).
    pub message_encoding: String,
    /// Messages on the channel.
    pub message_count: u64,
}

/// A topic of a rosbag2 SQLite file (MCAP channels keep mcap's own type).
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Topic {
    pub(crate) topic: String,
    pub(crate) schema_name: String,
    pub(crate) message_encoding: String,
}

#[derive(Debug, Clone)]
pub(crate) enum Channel {
    Mcap(Arc<mcap::Channel<'static>>),
    Topic(Arc<Topic>),
}

/// One message of a recording, not yet decoded.
#[derive(Debug, Clone)]
pub struct RawMessage<'a> {
    pub(crate) channel: Channel,
    pub(crate) log_time: u64,
    pub(crate) publish_time: u64,
    pub(crate) data: Vec<u8>,
    /// Borrowed from its recording (`Recording::messages`).
    pub(crate) _recording: std::marker::PhantomData<&'a ()>,
}

impl RawMessage<'_> {
    /// The topic.
    pub fn topic(&self) -> &str {
        match &self.channel {
            Channel::Mcap(c) => &c.topic,
            Channel::Topic(t) => &t.topic,
        }
    }

    /// The schema (ROS type) name, empty when the channel has none.
    pub fn schema_name(&self) -> &str {
        match &self.channel {
            Channel::Mcap(c) => c.schema.as_ref().map_or("", |s| s.name.as_str()),
            Channel::Topic(t) => &t.schema_name,
        }
    }

    /// The message encoding (`cdr` for ROS 2).
    pub fn message_encoding(&self) -> &str {
        match &self.channel {
            Channel::Mcap(c) => &c.message_encoding,
            Channel::Topic(t) => &t.message_encoding,
        }
    }

    /// When the recorder received the message, nanoseconds since the epoch.
    pub fn log_time_ns(&self) -> u64 {
        self.log_time
    }

    /// When the message was published, nanoseconds since the epoch (rosbag2's SQLite storage
    /// keeps only the receive time: the same as [`Self::log_time_ns`] there).
    pub fn publish_time_ns(&self) -> u64 {
        self.publish_time
    }

    /// The CDR payload.
    pub fn data(&self) -> &[u8] {
        &self.data
    }

    /// True when the channel carries `M` (by schema name).
    pub fn is<M: RosMessage>(&self) -> bool {
        same_type(self.schema_name(), M::TYPE_NAME)
    }

    /// Decodes the payload as `M`, checking the channel's encoding and schema name first.
    pub fn decode<M: RosMessage>(&self) -> Result<M> {
        if self.message_encoding() != MESSAGE_ENCODING {
            return Err(IoError::WrongType {
                topic: self.topic().into(),
                expected: format!("message encoding {MESSAGE_ENCODING}"),
                found: self.message_encoding().into(),
            });
        }
        if !self.schema_name().is_empty() && !self.is::<M>() {
            return Err(IoError::WrongType {
                topic: self.topic().into(),
                expected: M::TYPE_NAME.into(),
                found: self.schema_name().into(),
            });
        }
        cdr::decode(self.data())
    }
}

/// `nav_msgs/msg/Odometry` and `nav_msgs/Odometry` name the same type.
pub(crate) fn same_type(a: &str, b: &str) -> bool {
    let norm = |s: &str| s.replace("/msg/", "/");
    norm(a) == norm(b)
}

/// Two message streams, each in time order, as one in time order (the first stream's message
/// goes first on a tie). An error in the first stream is passed on where it comes.
pub(crate) fn merge_by_time<'a>(
    a: impl Iterator<Item = Result<RawMessage<'a>>>,
    b: impl Iterator<Item = RawMessage<'a>>,
) -> impl Iterator<Item = Result<RawMessage<'a>>> {
    let mut a = a.peekable();
    let mut b = b.peekable();
    std::iter::from_fn(move || match (a.peek(), b.peek()) {
        (Some(Ok(x)), Some(y)) if y.log_time_ns() < x.log_time_ns() => b.next().map(Ok),
        (Some(_), _) => a.next(),
        (None, _) => b.next().map(Ok),
    })
}
