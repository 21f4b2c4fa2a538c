//! LZF (liblzf) decompression, for PCD's `binary_compressed` payloads.

use super::perr;
use crate::Result;

/// LZF (liblzf) decompression into exactly `out_len` bytes.
pub(super) fn lzf_decompress(src: &[u8], out_len: usize) -> Result<Vec<u8>> {
    let bad = |what: &str| perr(0, format!("corrupt LZF data: {what}"));
    let mut out = Vec::with_capacity(out_len.min(src.len().saturating_mul(64)));
    let mut i = 0;
    while i < src.len() {
        let ctrl = src[i] as usize;
        i += 1;
        if ctrl < 32 {
            let len = ctrl + 1;
            let lit = src.get(i..i + len).ok_or_else(|| bad("literal past the end"))?;
            if out.len() + len > out_len {
                return Err(bad("output too long"));
            }
            out.extend_from_slice(lit);
            i += len;
        } else {
            let mut len = ctrl >> 5;
            if len == 7 {
                len += *src.get(i).ok_or_else(|| bad("truncated length"))? as usize;
                i += 1;
            }
            len += 2;
            let lo = *src.get(i).ok_or_else(|| bad("truncated offset"))? as usize;
            i += 1;
            let back = ((ctrl & 0x1f) << 8) + lo + 1;
            if back > out.len() {
                return Err(bad("back reference before the start"));
            }
            if out.len() + len > out_len {
                return Err(bad("output too long"));
            }
            let start = out.len() - back;
            for k in 0..len {
                out.push(out[start + k]); // may overlap what it writes
            }
        }
    }
    if out.len() != out_len {
        return Err(bad("output too short"));
    }
    Ok(out)
}
