//! KITTI raw-data OXTS packets and timestamp files.

use std::path::Path;

use vltgs_core::{GeoFix, LocalTangentPlane, Pose2, Twist2};

use crate::{IoError, Result};

fn kerr(what: impl Into<String>, reason: impl Into<String>) -> IoError {
    IoError::Kitti { what: what.into(), reason: reason.into() }
}

/// One OXTS RT3003 GPS/IMU packet of the KITTI raw data (`oxts/data/NNNNNNNNNN.txt`), the
/// fields vltgs uses (see the drive's `oxts/dataformat.txt`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oxts {
    /// Latitude, degrees.
    pub lat: f64,
    /// Longitude, degrees.
    pub lon: f64,
    /// Altitude, metres.
    pub alt: f64,
    /// Roll, radians (positive = left side up).
    pub roll: f64,
    /// Pitch, radians (positive = front down).
    pub pitch: f64,
    /// Heading, radians: 0 = east, counter-clockwise positive (an ENU yaw).
    pub yaw: f64,
    /// Forward velocity parallel to the ground, m/s.
    pub vf: f64,
    /// Leftward velocity, m/s.
    pub vl: f64,
    /// Angular rate about the upward axis, rad/s.
    pub wu: f64,
}

impl Oxts {
    /// Parses one packet: 30 space-separated numbers (at least the first 23 are needed).
    pub fn parse(text: &str) -> Result<Self> {
        let v: Vec<f64> = text
            .split_whitespace()
            .map(|t| t.parse::<f64>().map_err(|_| kerr("OXTS packet", format!("{t:?} is not a number"))))
            .collect::<Result<_>>()?;
        if v.len() < 23 {
            return Err(kerr("OXTS packet", format!("{} numbers, expected 30 (at least 23)", v.len())));
        }
        if let Some(bad) = v[..23].iter().find(|x| !x.is_finite()) {
            return Err(kerr("OXTS packet", format!("value {bad} is not finite")));
        }
        Ok(Self { lat: v[0], lon: v[1], alt: v[2], roll: v[3], pitch: v[4], yaw: v[5], vf: v[8], vl: v[9], wu: v[22] })
    }

    /// Reads a packet file.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| IoError::file(path, e))?;
        Self::parse(&text).map_err(|e| kerr(path.display().to_string(), e.to_string()))
    }

    /// The fix (WGS-84).
    pub fn fix(&self) -> Result<GeoFix> {
        Ok(GeoFix::new(self.lat, self.lon, self.alt)?)
    }

    /// The planar pose in `plane` (x east, y north, metres; the heading as yaw).
    pub fn pose_in(&self, plane: &LocalTangentPlane) -> Result<Pose2> {
        let p = plane.to_enu(&self.fix()?);
        Ok(Pose2::new(p.east, p.north, self.yaw))
    }

    /// The planar body velocity: forward speed and yaw rate.
    pub fn twist(&self) -> Twist2 {
        Twist2::new(self.vf, self.wu)
    }
}

/// Nanoseconds since the epoch (UTC) of a KITTI timestamp line, `2011-09-26 13:02:25.964389445`.
pub fn parse_kitti_timestamp(line: &str) -> Result<u64> {
    let bad = || kerr("timestamp", format!("{line:?} is not `YYYY-MM-DD HH:MM:SS.fraction`"));
    let (date, time) = line.trim().split_once(' ').ok_or_else(bad)?;
    let d: Vec<i64> = date.split('-').map(|x| x.parse().map_err(|_| bad())).collect::<Result<_>>()?;
    let (hms, frac) = time.split_once('.').unwrap_or((time, "0"));
    let t: Vec<i64> = hms.split(':').map(|x| x.parse().map_err(|_| bad())).collect::<Result<_>>()?;
    let ([y, mo, da], [h, mi, s]) = (d.as_slice(), t.as_slice()) else { return Err(bad()) };
    if !(1..=12).contains(mo)
        || !(1..=31).contains(da)
        || !(0..24).contains(h)
        || !(0..60).contains(mi)
        || !(0..61).contains(s)
    {
        return Err(bad());
    }
    if frac.is_empty() || frac.len() > 9 || !frac.bytes().all(|b| b.is_ascii_digit()) {
        return Err(bad());
    }
    let nanos: i64 = format!("{frac:0<9}").parse().map_err(|_| bad())?;
    let secs = days_from_civil(*y, *mo, *da) * 86_400 + h * 3600 + mi * 60 + s;
    u64::try_from(secs * 1_000_000_000 + nanos).map_err(|_| bad())
}

/// Days since 1970-01-01 of a proleptic Gregorian date (H. Hinnant's algorithm).
fn days_from_civil(y: i64, m: i64, d: i64) -> i64 {
    let y = if m <= 2 { y - 1 } else { y };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let mp = (m + 9) % 12;
    let doy = (153 * mp + 2) / 5 + d - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

/// Every line of a KITTI `timestamps.txt` as ns since the epoch (empty lines skipped).
pub fn read_timestamps(path: &Path) -> Result<Vec<u64>> {
    let text = std::fs::read_to_string(path).map_err(|e| IoError::file(path, e))?;
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .enumerate()
        .map(|(i, l)| {
            parse_kitti_timestamp(l).map_err(|e| kerr(format!("{} line {}", path.display(), i + 1), e.to_string()))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timestamps() {
        // 2011-09-26 13:02:25 UTC is 1317042145 s after the epoch
        assert_eq!(parse_kitti_timestamp("2011-09-26 13:02:25.964389445").unwrap(), 1_317_042_145_964_389_445);
        assert_eq!(parse_kitti_timestamp("1970-01-01 00:00:01.5").unwrap(), 1_500_000_000);
        assert_eq!(parse_kitti_timestamp("2000-03-01 00:00:00.0").unwrap(), 951_868_800_000_000_000);
        for bad in ["2011-09-26", "2011-13-01 00:00:00.0", "2011-09-26 13:02:25.x", "yesterday 13:00"] {
            assert!(parse_kitti_timestamp(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn packet() {
        let mut fields = vec!["0"; 30];
        fields[0] = "49.0";
        fields[1] = "8.4";
        fields[5] = "-2.6";
        fields[8] = "13.2";
        fields[22] = "0.02";
        let o = Oxts::parse(&fields.join(" ")).unwrap();
        assert_eq!((o.lat, o.yaw, o.vf, o.wu), (49.0, -2.6, 13.2, 0.02));
        assert!(Oxts::parse("1 2 3").unwrap_err().to_string().contains("3 numbers"));
        let plane = LocalTangentPlane::new(o.fix().unwrap());
        let p = o.pose_in(&plane).unwrap();
        assert!(p.x.abs() < 1e-9 && p.y.abs() < 1e-9 && (p.theta + 2.6).abs() < 1e-12);
    }
}
