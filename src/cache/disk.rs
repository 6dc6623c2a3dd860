//! The disk cache of built tables (the FASTSIM table, the profile contact tables): what a
//! run would otherwise rebuild at every start, kept between processes, so that a user's
//! runs, the report and every shard of a sweep pay the build once per machine.
//!
//! *Where.* `RAILDYN_CACHE_DIR` when set, else `$XDG_CACHE_HOME/raildyn`, else
//! `$HOME/.cache/raildyn`; `RAILDYN_CACHE=off` switches it off (every table is then built
//! in the process). `raildyn cache path|list|clear` shows and empties it.
//!
//! *What identifies an entry.* Its kind and a key text naming everything the table depends
//! on (the parameters, the profiles' samples), to which the cache adds the crate version
//! and a fingerprint of the source code the tables are built by ([`CODE_FINGERPRINT`],
//! from `build.rs`). The file name is a 64-bit FNV-1a hash of that text; the text itself is
//! stored in the entry and compared on reading, so two keys with one hash cannot be
//! confused.
//!
//! *Never a wrong table.* An entry is used only when its magic line, format version, key
//! text, payload length and payload checksum all match; the caller then checks the payload
//! itself (the FASTSIM table recomputes sample nodes and compares them bit for bit). Any
//! mismatch — a truncated write, a flipped bit, an entry of another build — is a miss: the
//! table is built and the entry rewritten. Entries are written to a temporary file and
//! renamed, so a reader never sees half an entry, and two processes storing one entry at
//! once both leave a complete file. A cache that cannot be written (read-only directory,
//! full disk) costs the build, never the run.
//!
//! *Bounded.* After a store the cache keeps at most [`MAX_BYTES`]: the least recently
//! written entries go first.

use std::fs;
use std::hash::Hasher;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// First bytes of an entry.
const MAGIC: &[u8; 16] = b"raildyn cache\n\0\0";

/// Version of the entry layout.
const FORMAT: u32 = 2;

/// File extension of an entry.
const EXT: &str = "rdc";

/// Largest total size the cache keeps [bytes].
pub const MAX_BYTES: u64 = 512 * 1024 * 1024;

/// Largest key text an entry may hold [bytes] (a bound for reading foreign files).
const MAX_KEY_BYTES: usize = 1 << 20;

/// Hash of the source files the cached tables are built by (`build.rs`).
pub const CODE_FINGERPRINT: &str = env!("RAILDYN_CACHE_CODE");

/// 64-bit FNV-1a of `bytes`.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h = fnv::FnvHasher::default();
    h.write(bytes);
    h.finish()
}

/// The cache directory, or `None` when the cache is switched off (`RAILDYN_CACHE=off`) or
/// no directory can be named (no `HOME`).
pub fn directory() -> Option<PathBuf> {
    if std::env::var("RAILDYN_CACHE").is_ok_and(|v| v.eq_ignore_ascii_case("off")) {
        return None;
    }
    let non_empty = |k: &str| std::env::var_os(k).filter(|v| !v.is_empty());
    if let Some(d) = non_empty("RAILDYN_CACHE_DIR") {
        return Some(PathBuf::from(d));
    }
    if let Some(d) = non_empty("XDG_CACHE_HOME") {
        return Some(PathBuf::from(d).join("raildyn"));
    }
    non_empty("HOME").map(|h| PathBuf::from(h).join(".cache").join("raildyn"))
}

/// The full key of an entry: kind, crate version, code fingerprint and the caller's key.
fn full_key(kind: &str, key: &str) -> String {
    format!(
        "{kind}\nraildyn {}\ncode {CODE_FINGERPRINT}\n{key}",
        env!("CARGO_PKG_VERSION")
    )
}

/// The entry file of (`kind`, `key`) in `dir`.
fn entry_path(dir: &Path, kind: &str, full: &str) -> PathBuf {
    dir.join(format!("{kind}-{:016x}.{EXT}", fnv1a(full.as_bytes())))
}

/// The entry checksum: 64-bit FNV-1a taken over little-endian 8-byte words (the tail byte
/// by byte), one multiply per 8 bytes instead of per byte. Each step (xor, then a multiply
/// by the odd FNV prime modulo 2⁶⁴) is a bijection of the running hash, so a change
/// confined to one word or byte always changes the sum.
fn checksum(bytes: &[u8]) -> u64 {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    let mut words = bytes.chunks_exact(8);
    let mut h = OFFSET;
    for w in &mut words {
        let mut b = [0u8; 8];
        b.copy_from_slice(w);
        h = (h ^ u64::from_le_bytes(b)).wrapping_mul(PRIME);
    }
    for &b in words.remainder() {
        h = (h ^ u64::from(b)).wrapping_mul(PRIME);
    }
    h
}

/// The entry's bytes: magic, format, key length and text, payload length and bytes, then
/// the [`checksum`] of everything before it.
fn encode(full: &str, payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(payload.len() + full.len() + 48);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT.to_le_bytes());
    out.extend_from_slice(&(full.len() as u64).to_le_bytes());
    out.extend_from_slice(full.as_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(payload);
    let sum = checksum(&out);
    out.extend_from_slice(&sum.to_le_bytes());
    out
}

/// The payload of an entry's `bytes` when they are a complete, intact entry of `full`.
fn decode<'a>(bytes: &'a [u8], full: &str) -> Option<&'a [u8]> {
    let body_len = bytes.len().checked_sub(8)?;
    let (body, sum) = bytes.split_at(body_len);
    if u64::from_le_bytes(sum.try_into().ok()?) != checksum(body) {
        return None;
    }
    let rest = body.strip_prefix(MAGIC.as_slice())?;
    let (format, rest) = rest.split_at_checked(4)?;
    if u32::from_le_bytes(format.try_into().ok()?) != FORMAT {
        return None;
    }
    let (len, rest) = rest.split_at_checked(8)?;
    let len = usize::try_from(u64::from_le_bytes(len.try_into().ok()?)).ok()?;
    if len > MAX_KEY_BYTES {
        return None;
    }
    let (key, rest) = rest.split_at_checked(len)?;
    if key != full.as_bytes() {
        return None;
    }
    let (len, payload) = rest.split_at_checked(8)?;
    let len = usize::try_from(u64::from_le_bytes(len.try_into().ok()?)).ok()?;
    (payload.len() == len).then_some(payload)
}

/// The cached payload of (`kind`, `key`), if the cache holds an intact entry of it.
pub fn load(kind: &str, key: &str) -> Option<Vec<u8>> {
    let dir = directory()?;
    let full = full_key(kind, key);
    let mut bytes = fs::read(entry_path(&dir, kind, &full)).ok()?;
    // the payload moved to the front of the buffer read, not copied into a new one
    let payload = decode(&bytes, &full)?;
    let (start, len) = (bytes.len() - 8 - payload.len(), payload.len());
    bytes.truncate(start + len);
    bytes.drain(..start);
    Some(bytes)
}

/// Store `payload` as the entry of (`kind`, `key`); true when it was written. Written to
/// a temporary file and renamed into place; then the cache is trimmed to [`MAX_BYTES`].
pub fn store(kind: &str, key: &str, payload: &[u8]) -> bool {
    let Some(dir) = directory() else {
        return false;
    };
    let full = full_key(kind, key);
    let path = entry_path(&dir, kind, &full);
    let tmp = dir.join(format!(
        ".{}.{}.{:?}.tmp",
        path.file_name().and_then(|n| n.to_str()).unwrap_or("entry"),
        std::process::id(),
        std::thread::current().id()
    ));
    let written = fs::create_dir_all(&dir).is_ok()
        && fs::File::create(&tmp)
            .and_then(|mut f| {
                f.write_all(&encode(&full, payload))?;
                f.sync_all()
            })
            .is_ok()
        && fs::rename(&tmp, &path).is_ok();
    if !written {
        let _ = fs::remove_file(&tmp);
        return false;
    }
    trim(&dir, MAX_BYTES);
    true
}

/// The value of (`kind`, `key`): decoded from the cache when an intact entry decodes
/// (`decode` returns `None` for a payload it rejects), else built and stored (`encode`;
/// `None`: not cacheable). A build error is returned and nothing stored.
pub fn get_or_build<T, E>(
    kind: &str,
    key: &str,
    decode: impl FnOnce(&[u8]) -> Option<T>,
    encode: impl FnOnce(&T) -> Option<Vec<u8>>,
    build: impl FnOnce() -> Result<T, E>,
) -> Result<T, E> {
    if let Some(v) = load(kind, key).and_then(|p| decode(&p)) {
        return Ok(v);
    }
    let v = build()?;
    if let Some(p) = encode(&v) {
        store(kind, key, &p);
    }
    Ok(v)
}

/// One entry of the cache, for `raildyn cache list`.
#[derive(Debug, Clone, PartialEq)]
pub struct EntryInfo {
    /// The entry file.
    pub path: PathBuf,
    /// Its size [bytes].
    pub bytes: u64,
    /// When it was written.
    pub modified: SystemTime,
}

/// The entries of the cache in `dir` (entry files only), oldest first.
pub fn entries(dir: &Path) -> Vec<EntryInfo> {
    let Ok(read) = fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut out: Vec<EntryInfo> = read
        .filter_map(Result::ok)
        .filter(|e| e.path().extension().is_some_and(|x| x == EXT))
        .filter_map(|e| {
            let m = e.metadata().ok()?;
            m.is_file().then(|| EntryInfo {
                path: e.path(),
                bytes: m.len(),
                modified: m.modified().unwrap_or(SystemTime::UNIX_EPOCH),
            })
        })
        .collect();
    out.sort_by_key(|e| e.modified);
    out
}

/// Remove the oldest entries of `dir` until the rest hold at most `max_bytes`.
fn trim(dir: &Path, max_bytes: u64) {
    let list = entries(dir);
    let mut total: u64 = list.iter().map(|e| e.bytes).sum();
    for e in list {
        if total <= max_bytes {
            break;
        }
        if fs::remove_file(&e.path).is_ok() {
            total -= e.bytes;
        }
    }
}

/// Remove every entry (and stale temporary file) of the cache in `dir`: (files, bytes).
pub fn clear(dir: &Path) -> std::io::Result<(usize, u64)> {
    let mut removed = (0, 0);
    let read = match fs::read_dir(dir) {
        Ok(r) => r,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(removed),
        Err(e) => return Err(e),
    };
    for e in read.filter_map(Result::ok) {
        let p = e.path();
        let name = e.file_name().to_string_lossy().into_owned();
        let ours = p.extension().is_some_and(|x| x == EXT)
            || (name.starts_with('.') && name.ends_with(".tmp"));
        if ours && e.metadata().is_ok_and(|m| m.is_file()) {
            let bytes = e.metadata().map(|m| m.len()).unwrap_or(0);
            fs::remove_file(&p)?;
            removed.0 += 1;
            removed.1 += bytes;
        }
    }
    Ok(removed)
}

/// Nodes a table read back is checked at against a fresh computation.
pub const SPOT_CHECKS: usize = 16;

/// [`SPOT_CHECKS`] node indices spread below `count` (a multiplicative hash of 0, 1, 2, …):
/// where a table read from the cache is recomputed and compared bit for bit.
pub fn spot_check_nodes(count: usize) -> impl Iterator<Item = usize> {
    (0..SPOT_CHECKS as u64)
        .map(move |k| k.wrapping_mul(0x9E37_79B9_7F4A_7C15) as usize % count.max(1))
}

/// f64 values as little-endian bytes (a payload helper).
pub fn f64s_to_bytes(values: impl IntoIterator<Item = f64>) -> Vec<u8> {
    values.into_iter().flat_map(f64::to_le_bytes).collect()
}

/// Little-endian bytes back to f64 values; `None` unless the length is a multiple of 8.
pub fn bytes_to_f64s(bytes: &[u8]) -> Option<Vec<f64>> {
    if bytes.len() % 8 != 0 {
        return None;
    }
    Some(
        bytes
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Catches an entry read back that is not the one written, and a damaged or foreign
    /// entry taken as valid.
    #[test]
    fn entries_round_trip_and_reject_damage() {
        let full = full_key("test", "key a");
        let payload: Vec<u8> = (0..=255u8).collect();
        let bytes = encode(&full, &payload);
        assert_eq!(decode(&bytes, &full), Some(payload.as_slice()));
        // another key with the same bytes
        assert_eq!(decode(&bytes, &full_key("test", "key b")), None);
        // every truncation and every single flipped bit
        for n in 0..bytes.len() {
            assert_eq!(decode(&bytes[..n], &full), None, "truncated at {n}");
        }
        for i in 0..bytes.len() {
            for bit in [0, 3, 7] {
                let mut b = bytes.clone();
                b[i] ^= 1 << bit;
                assert_eq!(decode(&b, &full), None, "byte {i} bit {bit}");
            }
        }
        // the key names the build: another code fingerprint is another key
        assert!(full.contains(CODE_FINGERPRINT) && full.contains(env!("CARGO_PKG_VERSION")));
    }

    /// Catches values that do not survive the payload helpers.
    #[test]
    fn f64_payloads_round_trip_bit_for_bit() {
        let v = [0.0, -0.0, 1.0 / 3.0, f64::MIN_POSITIVE, -1e300, f64::NAN];
        let back = bytes_to_f64s(&f64s_to_bytes(v)).unwrap();
        for (a, b) in v.iter().zip(&back) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
        assert!(bytes_to_f64s(&[0u8; 7]).is_none());
    }

    /// Catches a trim that removes the newest entries, or leaves the cache over its bound.
    #[test]
    fn trim_removes_the_oldest_first() {
        let dir = std::env::temp_dir().join(format!("raildyn-cache-trim-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        let base = SystemTime::now();
        for k in 0..4u64 {
            let p = dir.join(format!("t-{k}.{EXT}"));
            fs::write(&p, vec![0u8; 100]).unwrap();
            let f = fs::File::options().write(true).open(&p).unwrap();
            f.set_modified(base - std::time::Duration::from_secs(100 - k))
                .unwrap();
        }
        fs::write(dir.join("other.txt"), b"not an entry").unwrap();
        trim(&dir, 250);
        let left: Vec<String> = entries(&dir)
            .iter()
            .map(|e| e.path.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(left, ["t-2.rdc", "t-3.rdc"]);
        assert_eq!(clear(&dir).unwrap(), (2, 200));
        assert!(dir.join("other.txt").exists(), "clear removes only entries");
        fs::remove_dir_all(&dir).unwrap();
    }
}
