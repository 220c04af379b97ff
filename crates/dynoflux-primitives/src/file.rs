//! The `.dfp` file format (version 1): a self-describing JSON header and
//! little-endian binary content, both checksummed.
//!
//! Layout (all integers little-endian):
//!
//! | offset | size | content |
//! |---|---|---|
//! | 0 | 8 | magic `DFXPRIM\n` |
//! | 8 | 4 | format version, `u32` (1) |
//! | 12 | 4 | header length `H` in bytes, `u32` |
//! | 16 | `H` | header, UTF-8 JSON ([`Header`]) |
//! | 16 + `H` | 8 | [`fnv1a64`] of bytes `0 .. 16 + H`, `u64` |
//! | 24 + `H` | `header.body_bytes` | the primitives, in set order |
//!
//! Each primitive record is `n_steps: u32`, `origin.draw: u32`,
//! `origin.piece: u32`, then `(n + 1) * nx` states and `n * nu` controls as
//! `f64`. `header.content_hash` is `fnv1a64w:` and [`fnv1a64`] of the body in
//! 16 hex digits. The file ends exactly after the body.
//!
//! Loading checks, in this order: magic, version, header length, header
//! checksum, JSON, model (id known, `nx`, `nu`, `dt` as the model's), body
//! length (truncation or trailing bytes), content checksum, record structure
//! and finiteness. Any failure is a [`PrimitiveError`] naming the file.

use std::fs;
use std::path::Path;

use dynoflux_dynamics::{Dynamics, RobotKind};

use crate::error::PrimitiveError;
use crate::primitive::Primitive;
use crate::set::{FORMAT_VERSION, Header, Origin, PrimitiveSet};

/// The eight magic bytes that open every primitive file.
pub const MAGIC: [u8; 8] = *b"DFXPRIM\n";

/// Bytes before the JSON header: magic, version, header length.
const PREAMBLE: usize = 16;
/// Bytes of a record's fixed part: `n_steps`, `origin.draw`, `origin.piece`.
const RECORD_HEAD: usize = 12;
/// The longest primitive a file may declare (guards allocations on crafted files).
const MAX_STEPS: usize = 1 << 20;

/// FNV-1a, 64 bit, over `bytes` read as little-endian 64-bit words (the
/// last `len % 8` bytes one by one): the word variant of
/// `dynoflux_records::fnv`, which holds both variants and their tests.
pub use dynoflux_records::fnv::fnv1a64_words as fnv1a64;

/// The `content_hash` string of a body.
pub(crate) fn content_hash_string(body: &[u8]) -> String {
    format!("fnv1a64w:{:016x}", fnv1a64(body))
}

/// Encodes the primitives (in order) as the file body.
pub(crate) fn encode_body(primitives: &[Primitive], origins: &[Origin]) -> Vec<u8> {
    let size: usize = primitives.iter().map(|p| RECORD_HEAD + 8 * (p.states().len() + p.controls().len())).sum();
    let mut body = Vec::with_capacity(size);
    for (p, o) in primitives.iter().zip(origins) {
        body.extend_from_slice(&(p.n_steps() as u32).to_le_bytes());
        body.extend_from_slice(&o.draw.to_le_bytes());
        body.extend_from_slice(&o.piece.to_le_bytes());
        for v in p.states().iter().chain(p.controls()) {
            body.extend_from_slice(&v.to_le_bytes());
        }
    }
    body
}

/// Encodes a whole file. The header's `count`, `total_steps`, `body_bytes` and
/// `content_hash` are recomputed from the data.
pub(crate) fn encode(set: &PrimitiveSet) -> Vec<u8> {
    let body = encode_body(&set.primitives, &set.origins);
    let mut header = set.header.clone();
    header.format_version = FORMAT_VERSION;
    header.count = set.primitives.len();
    header.total_steps = set.primitives.iter().map(|p| p.n_steps() as u64).sum();
    header.body_bytes = body.len() as u64;
    header.content_hash = content_hash_string(&body);
    // Serialising a plain struct of numbers and strings cannot fail.
    let json = serde_json::to_vec(&header).unwrap_or_default();
    let mut out = Vec::with_capacity(PREAMBLE + json.len() + 8 + body.len());
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(&json);
    let checksum = fnv1a64(&out);
    out.extend_from_slice(&checksum.to_le_bytes());
    out.extend_from_slice(&body);
    out
}

/// Writes `bytes` to `path` atomically (`dynoflux_records::write_atomic`: a
/// temporary file in the same folder, synced, then renamed over `path`),
/// creating the folder. An interrupted write leaves at most a stray
/// temporary file, never a half-written `path`.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), PrimitiveError> {
    let io = |e| PrimitiveError::Io { path: path.to_owned(), source: e };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        fs::create_dir_all(dir).map_err(io)?;
    }
    dynoflux_records::write_atomic(path, bytes).map_err(io)
}

fn truncated(path: &Path, what: &'static str, offset: usize, needed: usize, len: usize) -> PrimitiveError {
    PrimitiveError::Truncated { path: path.to_owned(), what, offset, needed, available: len.saturating_sub(offset) }
}

fn invalid(path: &Path, reason: String) -> PrimitiveError {
    PrimitiveError::InvalidContent { path: path.to_owned(), reason }
}

fn u32_at(bytes: &[u8], at: usize) -> u32 {
    let mut b = [0u8; 4];
    b.copy_from_slice(&bytes[at..at + 4]);
    u32::from_le_bytes(b)
}

/// Decodes and checks a whole file (`path` only names it in errors). With
/// `expected`, the file must be for that model.
pub(crate) fn decode(
    bytes: &[u8],
    path: &Path,
    expected: Option<&dyn Dynamics>,
) -> Result<PrimitiveSet, PrimitiveError> {
    let len = bytes.len();
    let head = len.min(MAGIC.len());
    if bytes[..head] != MAGIC[..head] {
        return Err(PrimitiveError::NotAPrimitiveFile { path: path.to_owned() });
    }
    if len < PREAMBLE {
        return Err(truncated(path, "preamble", 0, PREAMBLE, len));
    }
    let version = u32_at(bytes, 8);
    if version != FORMAT_VERSION {
        return Err(PrimitiveError::UnsupportedVersion {
            path: path.to_owned(),
            found: version,
            supported: FORMAT_VERSION,
        });
    }
    let header_len = u32_at(bytes, 12) as usize;
    let header_end = PREAMBLE + header_len;
    if len < header_end + 8 {
        return Err(truncated(path, "header", PREAMBLE, header_len + 8, len));
    }
    let mut stored = [0u8; 8];
    stored.copy_from_slice(&bytes[header_end..header_end + 8]);
    let stored = u64::from_le_bytes(stored);
    let computed = fnv1a64(&bytes[..header_end]);
    if stored != computed {
        return Err(PrimitiveError::ChecksumMismatch { path: path.to_owned(), what: "header", stored, computed });
    }
    let header: Header = serde_json::from_slice(&bytes[PREAMBLE..header_end])
        .map_err(|e| PrimitiveError::Header { path: path.to_owned(), source: e })?;
    if header.format_version != version {
        return Err(invalid(path, format!("header says version {}, preamble {version}", header.format_version)));
    }
    let model = check_model(&header, path, expected)?;

    let body_start = header_end + 8;
    let body_len = usize::try_from(header.body_bytes).unwrap_or(usize::MAX);
    let available = len - body_start;
    if available < body_len {
        return Err(truncated(path, "body", body_start, body_len, len));
    }
    if available > body_len {
        return Err(invalid(path, format!("{} trailing bytes after the body", available - body_len)));
    }
    let body = &bytes[body_start..];
    let hash = content_hash_string(body);
    if hash != header.content_hash {
        let parse = |s: &str| s.strip_prefix("fnv1a64w:").and_then(|h| u64::from_str_radix(h, 16).ok()).unwrap_or(0);
        return Err(PrimitiveError::ChecksumMismatch {
            path: path.to_owned(),
            what: "content",
            stored: parse(&header.content_hash),
            computed: fnv1a64(body),
        });
    }
    let (primitives, origins) = decode_body(body, &header, model.as_ref(), path)?;
    Ok(PrimitiveSet { header, primitives, origins })
}

/// Checks the header against the model it names (and the caller's model).
fn check_model(
    header: &Header,
    path: &Path,
    expected: Option<&dyn Dynamics>,
) -> Result<Box<dyn Dynamics>, PrimitiveError> {
    let kind = RobotKind::from_dynobench_id(&header.model_id)
        .map_err(|_| PrimitiveError::UnknownModel { path: path.to_owned(), model_id: header.model_id.clone() })?;
    if let Some(m) = expected
        && m.id() != header.model_id
    {
        return Err(PrimitiveError::WrongModel {
            path: path.to_owned(),
            expected: m.id().to_owned(),
            found: header.model_id.clone(),
        });
    }
    let model = kind.model();
    if header.robot != kind.name() {
        return Err(invalid(path, format!("robot `{}` does not match model `{}`", header.robot, header.model_id)));
    }
    let (nx, nu, dt) = (model.nx(), model.nu(), model.dt());
    if header.nx != nx || header.nu != nu || header.dt != dt {
        return Err(invalid(
            path,
            format!(
                "header has nx = {}, nu = {}, dt = {}; model `{}` has nx = {nx}, nu = {nu}, dt = {dt}",
                header.nx, header.nu, header.dt, header.model_id
            ),
        ));
    }
    Ok(model)
}

fn decode_body(
    body: &[u8],
    header: &Header,
    model: &dyn Dynamics,
    path: &Path,
) -> Result<(Vec<Primitive>, Vec<Origin>), PrimitiveError> {
    let (nx, nu) = (model.nx(), model.nu());
    let mut primitives = Vec::with_capacity(header.count.min(body.len() / RECORD_HEAD));
    let mut origins = Vec::with_capacity(primitives.capacity());
    let mut at = 0;
    let mut total_steps = 0u64;
    for i in 0..header.count {
        if body.len() - at < RECORD_HEAD {
            return Err(invalid(path, format!("record {i} starts past the end of the body")));
        }
        let n = u32_at(body, at) as usize;
        let origin = Origin { draw: u32_at(body, at + 4), piece: u32_at(body, at + 8) };
        at += RECORD_HEAD;
        if n == 0 || n > MAX_STEPS {
            return Err(invalid(path, format!("record {i} has {n} steps (allowed 1..={MAX_STEPS})")));
        }
        let values = (n + 1) * nx + n * nu;
        if (body.len() - at) / 8 < values {
            return Err(invalid(path, format!("record {i} ({n} steps) runs past the end of the body")));
        }
        let (chunks, _) = body[at..at + 8 * values].as_chunks::<8>();
        let floats: Vec<f64> = chunks.iter().map(|c| f64::from_le_bytes(*c)).collect();
        at += 8 * values;
        if let Some(j) = floats.iter().position(|v| !v.is_finite()) {
            return Err(invalid(path, format!("record {i} holds a non-finite value at position {j}")));
        }
        let mut states = floats;
        let controls = states.split_off((n + 1) * nx);
        let p = Primitive::new(nx, nu, states, controls).map_err(|e| invalid(path, format!("record {i}: {e}")))?;
        total_steps += n as u64;
        primitives.push(p);
        origins.push(origin);
    }
    if at != body.len() {
        return Err(invalid(path, format!("{} bytes after the last of {} records", body.len() - at, header.count)));
    }
    if total_steps != header.total_steps {
        return Err(invalid(path, format!("header total_steps {} but records hold {total_steps}", header.total_steps)));
    }
    Ok((primitives, origins))
}
