//! Velodyne data packets out of libpcap / pcapng captures (VeloView, Wireshark, tcpdump).
//!
//! The capture formats are read by the `pcap-file` crate; the link, IP and UDP headers are
//! parsed here, minimally and with every length checked: Ethernet (with VLAN tags), Linux
//! cooked captures (v1 and v2), BSD loopback and raw IP; IPv4 (unfragmented) and IPv6 without
//! extension headers. Data packets are told by their payload (1206 bytes opening with `FF EE`),
//! not by port, since sensors can be set to send elsewhere than 2368; position packets (512
//! bytes) and other traffic are skipped.

use std::borrow::Cow;
use std::path::Path;
use std::time::Duration;

use pcap_file::DataLink;
use pcap_file::pcap::PcapReader;
use pcap_file::pcapng::{Block, PcapNgReader};

use super::PACKET_BYTES;
use crate::{IoError, Result};

/// A data packet captured in a pcap file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PcapPacket {
    /// Capture time, nanoseconds since the epoch.
    pub stamp_ns: u64,
    /// UDP source port.
    pub source_port: u16,
    /// UDP destination port (2368 unless the sensor was set otherwise).
    pub destination_port: u16,
    /// The 1206-byte payload.
    pub data: Vec<u8>,
}

/// Every Velodyne data packet of a libpcap or pcapng file, in file order. A file with none is an
/// error that says what the file held.
pub fn read_pcap(path: impl AsRef<Path>) -> Result<Vec<PcapPacket>> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|e| IoError::file(path, e))?;
    let err = |reason: String| IoError::Pcap { path: path.display().to_string(), reason };
    let mut out = Vec::new();
    let mut seen = 0usize;
    let mut take = |link: DataLink, ts: Duration, frame: &[u8], seen: &mut usize| -> Result<()> {
        *seen += 1;
        if let Some(p) = data_packet(link, ts, frame).map_err(|r| err(format!("packet {seen}: {r}")))? {
            out.push(p);
        }
        Ok(())
    };
    match bytes.get(..4) {
        Some([0x0A, 0x0D, 0x0D, 0x0A]) => {
            let mut r = PcapNgReader::new(bytes.as_slice()).map_err(|e| err(format!("pcapng: {e}")))?;
            while let Some(block) = r.next_block() {
                let (block, state) = block.map_err(|e| err(format!("pcapng block: {e}")))?;
                let (interface, ts, data): (u32, Duration, Cow<'_, [u8]>) = match block {
                    Block::EnhancedPacket(p) => (p.interface_id, p.timestamp, p.data),
                    // a simple packet block has no time: 0
                    Block::SimplePacket(p) => (0, Duration::ZERO, p.data),
                    _ => continue,
                };
                let link = state
                    .interfaces()
                    .get(interface as usize)
                    .map(|i| i.linktype)
                    .ok_or_else(|| err(format!("packet on interface {interface}, which is not described")))?;
                take(link, ts, &data, &mut seen)?;
            }
        }
        _ => {
            let mut r =
                PcapReader::new(bytes.as_slice()).map_err(|e| err(format!("not a pcap or pcapng file: {e}")))?;
            let link = r.header().datalink;
            while let Some(p) = r.next_packet() {
                let p = p.map_err(|e| err(format!("after {seen} packets: {e}")))?;
                take(link, p.timestamp(), p.data(), &mut seen)?;
            }
        }
    }
    if out.is_empty() {
        return Err(err(format!(
            "no Velodyne data packet (a {PACKET_BYTES}-byte UDP payload opening FF EE) among its {seen} packets"
        )));
    }
    Ok(out)
}

/// The Velodyne data packet in one captured frame, if it holds one.
fn data_packet(link: DataLink, ts: Duration, frame: &[u8]) -> Result<Option<PcapPacket>, String> {
    let Some((ethertype, l3)) = network_layer(link, frame)? else { return Ok(None) };
    let Some(udp) = udp_of(ethertype, l3)? else { return Ok(None) };
    if udp.len() < 8 {
        return Err(format!("UDP header cut short: {} bytes", udp.len()));
    }
    let port = |i: usize| u16::from_be_bytes([udp[i], udp[i + 1]]);
    let declared = usize::from(port(4));
    if declared < 8 {
        return Err(format!("UDP length {declared} is below its 8-byte header"));
    }
    // a capture cut by its snap length holds fewer bytes than declared: not a whole packet
    let Some(payload) = udp.get(8..declared) else { return Ok(None) };
    if payload.len() != PACKET_BYTES || payload[..2] != [0xFF, 0xEE] {
        return Ok(None);
    }
    let stamp_ns = u64::try_from(ts.as_nanos()).unwrap_or(u64::MAX);
    Ok(Some(PcapPacket { stamp_ns, source_port: port(0), destination_port: port(2), data: payload.to_vec() }))
}

const IPV4: u16 = 0x0800;
const IPV6: u16 = 0x86DD;

/// The EtherType and the bytes after the link header (`None` for frames that carry no IP).
fn network_layer(link: DataLink, frame: &[u8]) -> Result<Option<(u16, &[u8])>, String> {
    let be16 = |at: usize| frame.get(at..at + 2).map(|b| u16::from_be_bytes([b[0], b[1]]));
    let short = || format!("{link:?} header cut short: {} bytes", frame.len());
    match link {
        DataLink::ETHERNET => {
            let mut at = 12;
            let mut ethertype = be16(at).ok_or_else(short)?;
            // 802.1Q / 802.1ad tags
            while ethertype == 0x8100 || ethertype == 0x88A8 {
                at += 4;
                ethertype = be16(at).ok_or_else(short)?;
            }
            Ok(Some((ethertype, &frame[at + 2..])))
        }
        DataLink::LINUX_SLL => Ok(Some((be16(14).ok_or_else(short)?, frame.get(16..).ok_or_else(short)?))),
        DataLink::LINUX_SLL2 => Ok(Some((be16(0).ok_or_else(short)?, frame.get(20..).ok_or_else(short)?))),
        DataLink::RAW | DataLink::IPV4 | DataLink::IPV6 => match frame.first().map(|b| b >> 4) {
            Some(4) => Ok(Some((IPV4, frame))),
            Some(6) => Ok(Some((IPV6, frame))),
            _ => Ok(None),
        },
        DataLink::NULL => {
            // BSD loopback: the address family in the capturing host's byte order
            let family = frame.get(..4).ok_or_else(short)?;
            let ipv4 = family == [2, 0, 0, 0] || family == [0, 0, 0, 2];
            Ok(ipv4.then(|| (IPV4, &frame[4..])))
        }
        other => Err(format!("link type {other:?} is not supported (Ethernet, Linux cooked, loopback, raw IP are)")),
    }
}

/// The UDP datagram (header and payload) of an IP packet, `None` for other protocols and for
/// IPv4 fragments.
fn udp_of(ethertype: u16, ip: &[u8]) -> Result<Option<&[u8]>, String> {
    const UDP: u8 = 17;
    match ethertype {
        IPV4 => {
            let Some(&first) = ip.first() else { return Err("IPv4 header missing".into()) };
            let header = usize::from(first & 0x0F) * 4;
            if first >> 4 != 4 || header < 20 || ip.len() < header {
                return Err(format!("bad IPv4 header (first byte {first:#04x}, {} bytes)", ip.len()));
            }
            let total = usize::from(u16::from_be_bytes([ip[2], ip[3]]));
            let fragment = u16::from_be_bytes([ip[6], ip[7]]);
            // more-fragments flag or a non-zero offset: a piece of a datagram, never a whole packet
            if ip[9] != UDP || fragment & 0x3FFF != 0 {
                return Ok(None);
            }
            if total < header {
                return Err(format!("IPv4 total length {total} is below its {header}-byte header"));
            }
            Ok(Some(&ip[header..total.min(ip.len())]))
        }
        IPV6 => {
            if ip.len() < 40 {
                return Err(format!("IPv6 header cut short: {} bytes", ip.len()));
            }
            Ok((ip[6] == UDP).then(|| &ip[40..]))
        }
        _ => Ok(None),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ethernet_udp(payload: &[u8], vlan: bool) -> Vec<u8> {
        let mut f = vec![0u8; 12];
        if vlan {
            f.extend_from_slice(&[0x81, 0x00, 0x00, 0x05]);
        }
        f.extend_from_slice(&IPV4.to_be_bytes());
        let total = (20 + 8 + payload.len()) as u16;
        let mut ip = vec![0x45, 0, 0, 0, 0, 0, 0x40, 0, 64, 17, 0, 0, 192, 168, 1, 201, 255, 255, 255, 255];
        ip[2..4].copy_from_slice(&total.to_be_bytes());
        f.extend_from_slice(&ip);
        f.extend_from_slice(&2368u16.to_be_bytes());
        f.extend_from_slice(&2368u16.to_be_bytes());
        f.extend_from_slice(&((8 + payload.len()) as u16).to_be_bytes());
        f.extend_from_slice(&[0, 0]);
        f.extend_from_slice(payload);
        f
    }

    #[test]
    fn frames_with_and_without_data_packets() {
        let mut payload = vec![0u8; PACKET_BYTES];
        payload[0] = 0xFF;
        payload[1] = 0xEE;
        let ts = Duration::from_millis(1500);
        for vlan in [false, true] {
            let p = data_packet(DataLink::ETHERNET, ts, &ethernet_udp(&payload, vlan)).unwrap().unwrap();
            assert_eq!((p.stamp_ns, p.destination_port, p.data.len()), (1_500_000_000, 2368, PACKET_BYTES));
        }
        // a position packet, and a frame cut by the snap length, are skipped
        assert_eq!(data_packet(DataLink::ETHERNET, ts, &ethernet_udp(&[0u8; 512], false)), Ok(None));
        let frame = ethernet_udp(&payload, false);
        assert_eq!(data_packet(DataLink::ETHERNET, ts, &frame[..600]), Ok(None));
        // a fragment is skipped
        let mut frag = frame.clone();
        frag[14 + 6] = 0x20;
        assert_eq!(data_packet(DataLink::ETHERNET, ts, &frag), Ok(None));
        // broken headers are errors, not garbage
        assert!(data_packet(DataLink::ETHERNET, ts, &frame[..10]).is_err());
        let mut bad = frame;
        bad[14] = 0x41;
        assert!(data_packet(DataLink::ETHERNET, ts, &bad).unwrap_err().contains("IPv4"));
        assert!(data_packet(DataLink::IEEE802_11, ts, &[0; 64]).unwrap_err().contains("not supported"));
    }

    #[test]
    fn not_a_capture_is_an_error_naming_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.pcap");
        std::fs::write(&path, b"definitely not a capture file at all").unwrap();
        let e = read_pcap(&path).unwrap_err().to_string();
        assert!(e.contains("x.pcap") && e.contains("not a pcap"), "{e}");
    }
}
