//! rosbag2's SQLite storage (`sqlite3`, the default of ROS 2 up to Humble): a `.db3` file with a
//! `topics` table (id, name, type, serialization_format, ...) and a `messages` table (id,
//! topic_id, timestamp in ns, data: the CDR payload).
//!
//! Files are opened read-only and never written. Messages stream in timestamp order (as
//! rosbag2's reader gives them): the (timestamp, id, topic) index of the file is read first,
//! then each payload when its turn comes, so a large bag is not held in memory.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use rusqlite::{Connection, OpenFlags};

use crate::message::{ChannelInfo, Topic};
use crate::{IoError, Result};

/// One open `.db3` file.
#[derive(Debug)]
pub(crate) struct Db3 {
    path: PathBuf,
    conn: Mutex<Connection>,
    topics: BTreeMap<i64, Arc<Topic>>,
}

/// A message's place in the file: timestamp (ns), row id, topic id.
type Entry = (i64, i64, i64);

/// A message as stored: its topic, receive time (ns) and CDR payload.
pub(crate) type Row = (Arc<Topic>, u64, Vec<u8>);

impl Db3 {
    pub(crate) fn open(path: &Path) -> Result<Self> {
        let sql = |source| IoError::Sqlite { path: path.display().to_string(), source };
        // read-only, and no SQLite mutex: the connection sits behind our own
        let flags = OpenFlags::SQLITE_OPEN_READ_ONLY | OpenFlags::SQLITE_OPEN_NO_MUTEX;
        let conn = Connection::open_with_flags(path, flags).map_err(sql)?;
        let tables: Vec<String> = conn
            .prepare("SELECT name FROM sqlite_master WHERE type = 'table'")
            .and_then(|mut s| s.query_map([], |r| r.get(0))?.collect())
            .map_err(sql)?;
        if !["topics", "messages"].iter().all(|t| tables.iter().any(|x| x == t)) {
            return Err(IoError::Recording {
                path: path.display().to_string(),
                reason: format!(
                    "an SQLite file without the rosbag2 `topics` and `messages` tables (it has: {})",
                    tables.join(", ")
                ),
            });
        }
        let topics = conn
            .prepare("SELECT id, name, type, serialization_format FROM topics ORDER BY id")
            .and_then(|mut s| {
                s.query_map([], |r| {
                    let topic = Topic { topic: r.get(1)?, schema_name: r.get(2)?, message_encoding: r.get(3)? };
                    Ok((r.get::<_, i64>(0)?, Arc::new(topic)))
                })?
                .collect::<rusqlite::Result<BTreeMap<_, _>>>()
            })
            .map_err(sql)?;
        Ok(Self { path: path.to_path_buf(), conn: Mutex::new(conn), topics })
    }

    fn sql_error(&self, source: rusqlite::Error) -> IoError {
        IoError::Sqlite { path: self.path.display().to_string(), source }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Connection> {
        // a panic while holding the lock cannot leave a read-only connection inconsistent
        self.conn.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// The topics with their message counts.
    pub(crate) fn channels(&self) -> Result<Vec<ChannelInfo>> {
        let counts: BTreeMap<i64, i64> = self
            .lock()
            .prepare("SELECT topic_id, COUNT(*) FROM messages GROUP BY topic_id")
            .and_then(|mut s| s.query_map([], |r| Ok((r.get(0)?, r.get(1)?)))?.collect())
            .map_err(|e| self.sql_error(e))?;
        Ok(self
            .topics
            .iter()
            .map(|(id, t)| ChannelInfo {
                topic: t.topic.clone(),
                schema_name: t.schema_name.clone(),
                message_encoding: t.message_encoding.clone(),
                message_count: counts.get(id).map_or(0, |&n| u64::try_from(n).unwrap_or(0)),
            })
            .collect())
    }

    /// The first and last timestamps (ns), `None` for a file without messages.
    pub(crate) fn time_span(&self) -> Result<Option<(u64, u64)>> {
        let span: (Option<i64>, Option<i64>) = self
            .lock()
            .query_row("SELECT MIN(timestamp), MAX(timestamp) FROM messages", [], |r| Ok((r.get(0)?, r.get(1)?)))
            .map_err(|e| self.sql_error(e))?;
        Ok(match span {
            (Some(a), Some(b)) => Some((u64::try_from(a).unwrap_or(0), u64::try_from(b).unwrap_or(0))),
            _ => None,
        })
    }

    /// Every message in timestamp order: topic, receive time (ns) and payload.
    pub(crate) fn messages(&self) -> Result<impl Iterator<Item = Result<Row>> + '_> {
        let index: Vec<Entry> = self
            .lock()
            .prepare("SELECT timestamp, id, topic_id FROM messages ORDER BY timestamp, id")
            .and_then(|mut s| s.query_map([], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?)))?.collect())
            .map_err(|e| self.sql_error(e))?;
        Ok(index.into_iter().map(move |(timestamp, id, topic_id)| {
            let topic = self.topics.get(&topic_id).cloned().ok_or_else(|| IoError::Recording {
                path: self.path.display().to_string(),
                reason: format!("message {id} names topic id {topic_id}, which the topics table lacks"),
            })?;
            let time = u64::try_from(timestamp).map_err(|_| IoError::Recording {
                path: self.path.display().to_string(),
                reason: format!("message {id} has a negative timestamp {timestamp}"),
            })?;
            let data = self
                .lock()
                .query_row("SELECT data FROM messages WHERE id = ?1", [id], |r| r.get::<_, Vec<u8>>(0))
                .map_err(|e| self.sql_error(e))?;
            Ok((topic, time, data))
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msg::{Header, Odometry};
    use crate::{Recording, RosMessage, cdr};
    use vltgs_core::{Pose2, Twist2};

    /// A rosbag2-shaped SQLite file (the schema `ros2 bag record` writes on Humble) with
    /// messages inserted out of time order.
    fn bag(path: &Path, rows: &[(i64, i64)]) {
        let c = Connection::open(path).unwrap();
        c.execute_batch(
            "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL);
             CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL,
                 serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);
             CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL,
                 timestamp INTEGER NOT NULL, data BLOB NOT NULL);
             INSERT INTO topics VALUES (1, '/odom', 'nav_msgs/msg/Odometry', 'cdr', '');",
        )
        .unwrap();
        for &(topic, t) in rows {
            let odom = Odometry::from_planar(
                Header::new(t as u64, "odom"),
                "base_link",
                &Pose2::new(t as f64, 0.0, 0.0),
                &Twist2::ZERO,
            );
            c.execute(
                "INSERT INTO messages (topic_id, timestamp, data) VALUES (?1, ?2, ?3)",
                rusqlite::params![topic, t, cdr::encode(&odom).unwrap()],
            )
            .unwrap();
        }
    }

    #[test]
    fn messages_stream_in_timestamp_order_with_counts() {
        let dir = tempfile::tempdir().unwrap();
        bag(&dir.path().join("b_0.db3"), &[(1, 30), (1, 10), (1, 20)]);
        // a directory without metadata.yaml: its .db3 files
        let rec = Recording::open(dir.path()).unwrap();
        let ch = rec.channels().unwrap();
        assert_eq!(
            (ch[0].topic.as_str(), ch[0].schema_name.as_str(), ch[0].message_count),
            ("/odom", Odometry::TYPE_NAME, 3)
        );
        let odoms = rec.read_topic::<Odometry>("/odom").unwrap();
        assert_eq!(
            odoms.iter().map(|(t, o)| (*t, o.pose.pose.position.x)).collect::<Vec<_>>(),
            [(10, 10.0), (20, 20.0), (30, 30.0)]
        );
        assert_eq!(rec.time_span().unwrap(), Some((10, 30)));
    }

    #[test]
    fn broken_and_foreign_files_are_named_errors() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.db3");
        bag(&path, &[(1, 1), (7, 2)]);
        let rec = Recording::open(&path).unwrap();
        let err = rec.messages().unwrap().find_map(Result::err).unwrap().to_string();
        assert!(err.contains("bad.db3") && err.contains("topic id 7"), "{err}");
        let other = dir.path().join("other.sqlite");
        Connection::open(&other).unwrap().execute_batch("CREATE TABLE t(x INTEGER);").unwrap();
        let err = Recording::open(&other).unwrap_err().to_string();
        assert!(err.contains("other.sqlite") && err.contains("`messages`"), "{err}");
        std::fs::write(dir.path().join("junk.db3"), b"hello").unwrap();
        assert!(Recording::open(dir.path().join("junk.db3")).unwrap_err().to_string().contains("neither"));
    }
}
