//! Versioned, self-checking byte format for FMU states (get/set and serialisation share it).
//!
//! ```text
//! magic "RLVFMI2S" | format u32 | guid (u32 len + bytes) | payload (u64 len + bytes) | FNV-1a 64 of all before
//! ```
//! Values, never pointers, so a state restores in another process (FMPy#811). Foreign, truncated or
//! corrupted bytes are refused with a reason before anything is changed.

pub const MAGIC: &[u8; 8] = b"RLVFMI2S";
pub const FORMAT_VERSION: u32 = 1;

/// Why a state was refused.
#[derive(Debug, Clone, PartialEq)]
pub struct StateError(pub String);

impl std::fmt::Display for StateError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

fn fnv64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    for b in bytes {
        h ^= *b as u64;
        h = h.wrapping_mul(0x100000001b3);
    }
    h
}

/// Appends little-endian values to a payload.
#[derive(Debug, Default)]
pub struct StateWriter {
    buf: Vec<u8>,
}

impl StateWriter {
    pub fn new() -> Self {
        Self::default()
    }
    pub fn f64(&mut self, v: f64) {
        self.buf.extend_from_slice(&v.to_bits().to_le_bytes());
    }
    pub fn u64(&mut self, v: u64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub fn u32(&mut self, v: u32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub fn i32(&mut self, v: i32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub fn bool(&mut self, v: bool) {
        self.buf.push(v as u8);
    }
    pub fn bytes(&mut self, v: &[u8]) {
        self.u64(v.len() as u64);
        self.buf.extend_from_slice(v);
    }
    pub fn str(&mut self, v: &str) {
        self.bytes(v.as_bytes());
    }
    pub fn f64s(&mut self, v: &[f64]) {
        self.u64(v.len() as u64);
        v.iter().for_each(|x| self.f64(*x));
    }
    pub fn into_payload(self) -> Vec<u8> {
        self.buf
    }
}

/// Reads a payload back, refusing truncation.
#[derive(Debug)]
pub struct StateReader<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl<'a> StateReader<'a> {
    pub fn new(buf: &'a [u8]) -> Self {
        StateReader { buf, pos: 0 }
    }
    fn take(&mut self, n: usize) -> Result<&'a [u8], StateError> {
        let end = self.pos.checked_add(n).filter(|e| *e <= self.buf.len());
        let end = end.ok_or_else(|| StateError(format!("state payload truncated at byte {}", self.pos)))?;
        let s = &self.buf[self.pos..end];
        self.pos = end;
        Ok(s)
    }
    pub fn f64(&mut self) -> Result<f64, StateError> {
        Ok(f64::from_bits(u64::from_le_bytes(self.take(8)?.try_into().unwrap())))
    }
    pub fn u64(&mut self) -> Result<u64, StateError> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    pub fn u32(&mut self) -> Result<u32, StateError> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().unwrap()))
    }
    pub fn i32(&mut self) -> Result<i32, StateError> {
        Ok(i32::from_le_bytes(self.take(4)?.try_into().unwrap()))
    }
    pub fn bool(&mut self) -> Result<bool, StateError> {
        match self.take(1)?[0] {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(StateError(format!("invalid boolean byte {b} in state"))),
        }
    }
    pub fn bytes(&mut self) -> Result<&'a [u8], StateError> {
        let n = self.u64()?;
        let n = usize::try_from(n).map_err(|_| StateError("state length field too large".into()))?;
        self.take(n)
    }
    pub fn str(&mut self) -> Result<String, StateError> {
        String::from_utf8(self.bytes()?.to_vec()).map_err(|_| StateError("state string is not UTF-8".into()))
    }
    /// A vector of exactly `expected` f64 values.
    pub fn f64s_exact(&mut self, expected: usize) -> Result<Vec<f64>, StateError> {
        let n = self.u64()?;
        if n != expected as u64 {
            return Err(StateError(format!("state holds {n} values where {expected} are expected")));
        }
        (0..expected).map(|_| self.f64()).collect()
    }
    pub fn finish(&self) -> Result<(), StateError> {
        if self.pos == self.buf.len() {
            Ok(())
        } else {
            Err(StateError(format!("{} unexpected trailing bytes in state", self.buf.len() - self.pos)))
        }
    }
}

/// Wrap a payload with magic, version, GUID and checksum.
pub fn seal(guid: &str, payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(payload.len() + guid.len() + 40);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(guid.len() as u32).to_le_bytes());
    out.extend_from_slice(guid.as_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(payload);
    let sum = fnv64(&out);
    out.extend_from_slice(&sum.to_le_bytes());
    out
}

/// Check magic, version, GUID and checksum; return the payload.
pub fn unseal<'a>(guid: &str, bytes: &'a [u8]) -> Result<&'a [u8], StateError> {
    if bytes.len() < MAGIC.len() + 4 + 4 + 8 + 8 || &bytes[..8] != MAGIC {
        return Err(StateError("not an FMU state of this adapter (bad magic or too short)".into()));
    }
    let (body, sum) = bytes.split_at(bytes.len() - 8);
    if fnv64(body) != u64::from_le_bytes(sum.try_into().unwrap()) {
        return Err(StateError("FMU state checksum mismatch (corrupted or truncated bytes)".into()));
    }
    let mut r = StateReader::new(&body[8..]);
    let version = r.u32()?;
    if version != FORMAT_VERSION {
        return Err(StateError(format!("FMU state format {version}, this binary reads {FORMAT_VERSION}")));
    }
    let n = r.u32()? as usize;
    let g = r.take(n)?;
    if g != guid.as_bytes() {
        return Err(StateError(format!(
            "FMU state belongs to GUID {}, this FMU is {guid}",
            String::from_utf8_lossy(g)
        )));
    }
    let payload = r.bytes()?;
    r.finish()?;
    Ok(payload)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_refusals() {
        let mut w = StateWriter::new();
        w.f64(1.5);
        w.str("x%#");
        w.bool(true);
        let sealed = seal("{g}", &w.into_payload());
        let p = unseal("{g}", &sealed).unwrap();
        let mut r = StateReader::new(p);
        assert_eq!(r.f64().unwrap(), 1.5);
        assert_eq!(r.str().unwrap(), "x%#");
        assert!(r.bool().unwrap());
        r.finish().unwrap();
        assert!(unseal("{other}", &sealed).is_err());
        assert!(unseal("{g}", &sealed[..sealed.len() - 1]).is_err());
        let mut bad = sealed.clone();
        bad[20] ^= 1;
        assert!(unseal("{g}", &bad).is_err());
        assert!(unseal("{g}", b"garbage").is_err());
    }
}
