//! Saved FMU states (fmi2GetFMUstate) and their serialized form.
//!
//! A saved state is a deep copy of the model and of the FMI layer's own
//! state, never a copy of raw memory: it owns everything it refers to, so it
//! outlives the instance it came from and restores into any instance of the
//! same FMU.
//!
//! Serialized form (all integers little-endian):
//!
//! | bytes | content |
//! |---|---|
//! | 8 | magic `ANKLEFMU` |
//! | 4 | format version |
//! | 4 + n | GUID length and GUID (UTF-8) |
//! | 1 | FMI state |
//! | 8 | last successful time (f64) |
//! | 1 + 8 | stop time defined (0 or 1) and stop time (f64) |
//! | 8 + m | model payload length and payload (the model's own encoding) |
//! | 4 | CRC-32 (IEEE) of everything before it |
//!
//! Bytes that fail any of these checks are refused. A state whose checksum
//! matches is still input from outside (it can be edited and re-checksummed),
//! so its contents are checked as strictly as the API checks the same values
//! (`Snapshot::check` here, [`FmuModel::deserialize`] for the model's):
//! times finite, the last successful time the model's own time, the stop
//! time not before it, and the FMI state one the model can be in.

use super::state::{State, ANY_BUT_FATAL};
use crate::fmu::interface::FmuModel;

/// The first bytes of every serialized state.
pub const MAGIC: &[u8; 8] = b"ANKLEFMU";
/// The version of the serialized form written by this build.
pub const FORMAT_VERSION: u32 = 3;
/// Marks a live `Snapshot` allocation, so a pointer that is not one is
/// refused rather than used (as far as a pointer can be checked at all).
const TAG: u64 = 0x414e_4b4c_4553_4e41;

/// A saved state: what fmi2FMUstate points to.
#[derive(Clone)]
pub struct Snapshot<M> {
    tag: u64,
    pub model: M,
    pub state: State,
    pub last_successful_time: f64,
    pub stop_time: Option<f64>,
}

impl<M> Snapshot<M> {
    pub fn new(model: M, state: State, last_successful_time: f64, stop_time: Option<f64>) -> Self {
        Snapshot {
            tag: TAG,
            model,
            state,
            last_successful_time,
            stop_time,
        }
    }

    /// Whether this looks like a live snapshot of this library.
    pub fn is_valid(&self) -> bool {
        self.tag == TAG
    }

    /// Marks the allocation dead before it is freed.
    pub fn invalidate(&mut self) {
        self.tag = 0;
    }
}

fn state_code(s: State) -> u8 {
    s as u8
}

/// The state with code `c`, if a state can be saved in it (any but fatal).
fn state_from_code(c: u8) -> Option<State> {
    State::ALL
        .into_iter()
        .find(|s| *s as u8 == c && ANY_BUT_FATAL.contains(*s))
}

impl<M: FmuModel> Snapshot<M> {
    /// The serialized form.
    pub fn serialize(&self) -> Result<Vec<u8>, String> {
        let payload = self.model.serialize()?;
        let guid = M::GUID.as_bytes();
        let mut out = Vec::with_capacity(payload.len() + guid.len() + 64);
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&(guid.len() as u32).to_le_bytes());
        out.extend_from_slice(guid);
        out.push(state_code(self.state));
        out.extend_from_slice(&self.last_successful_time.to_le_bytes());
        out.push(self.stop_time.is_some() as u8);
        out.extend_from_slice(&self.stop_time.unwrap_or(0.0).to_le_bytes());
        out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        out.extend_from_slice(&payload);
        let crc = crc32fast::hash(&out);
        out.extend_from_slice(&crc.to_le_bytes());
        Ok(out)
    }

    /// Parses and checks a serialized state.
    pub fn deserialize(bytes: &[u8]) -> Result<Self, String> {
        let mut r = Reader { bytes, at: 0 };
        if bytes.len() < MAGIC.len() + 4 || r.take(8)? != MAGIC {
            return Err("not a serialized ankle FMU state (magic tag missing)".into());
        }
        let version = u32::from_le_bytes(r.array()?);
        if version != FORMAT_VERSION {
            return Err(format!(
                "serialized state has format version {version}; this FMU reads version {FORMAT_VERSION}"
            ));
        }
        if bytes.len() < 4 {
            return Err("serialized state is truncated".into());
        }
        let (body, crc) = bytes.split_at(bytes.len() - 4);
        let crc = u32::from_le_bytes([crc[0], crc[1], crc[2], crc[3]]);
        if crc32fast::hash(body) != crc {
            return Err("serialized state is corrupt (checksum mismatch)".into());
        }
        let mut r = Reader {
            bytes: body,
            at: r.at,
        };
        let guid_len = u32::from_le_bytes(r.array()?) as usize;
        let guid = r.take(guid_len)?;
        if guid != M::GUID.as_bytes() {
            return Err(format!(
                "serialized state belongs to the FMU with GUID {}, not to this one ({})",
                String::from_utf8_lossy(guid),
                M::GUID
            ));
        }
        let state =
            state_from_code(r.take(1)?[0]).ok_or("serialized state has an invalid FMI state")?;
        let last_successful_time = f64::from_le_bytes(r.array()?);
        let stop_defined = r.take(1)?[0];
        let stop = f64::from_le_bytes(r.array()?);
        let stop_time = match stop_defined {
            0 => None,
            1 => Some(stop),
            _ => return Err("serialized state has an invalid stop-time flag".into()),
        };
        let len = u64::from_le_bytes(r.array()?) as usize;
        let payload = r.take(len)?;
        if r.at != body.len() {
            return Err("serialized state has trailing bytes".into());
        }
        let model = M::deserialize(payload)?;
        let snap = Snapshot::new(model, state, last_successful_time, stop_time);
        snap.check()?;
        Ok(snap)
    }

    /// Whether the FMI layer's part agrees with itself and with the model:
    /// what no sequence of API calls can produce is refused.
    fn check(&self) -> Result<(), String> {
        let t = self.model.time();
        if self.last_successful_time.to_bits() != t.to_bits() {
            return Err(format!(
                "serialized state is inconsistent: last successful time {} is not the model's time {t}",
                self.last_successful_time
            ));
        }
        if let Some(stop) = self.stop_time {
            if !(stop.is_finite() && stop >= t) {
                return Err(format!(
                    "serialized state is inconsistent: stop time {stop} is not finite or before the time {t}"
                ));
            }
        }
        let needs_initialized = matches!(
            self.state,
            State::StepComplete
                | State::StepFailed
                | State::EventMode
                | State::ContinuousTimeMode
                | State::Terminated
        );
        let configuring = matches!(self.state, State::Instantiated | State::InitializationMode);
        if (needs_initialized && !self.model.is_initialized())
            || (configuring && self.model.is_initialized())
        {
            return Err(format!(
                "serialized state is inconsistent: FMI state {} with a model that is {}initialized",
                self.state.name(),
                if self.model.is_initialized() {
                    ""
                } else {
                    "not "
                }
            ));
        }
        Ok(())
    }
}

/// A cursor over bytes that refuses to read past the end.
struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self.at.checked_add(n).filter(|e| *e <= self.bytes.len());
        match end {
            Some(end) => {
                let s = &self.bytes[self.at..end];
                self.at = end;
                Ok(s)
            }
            None => Err("serialized state is truncated".into()),
        }
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N], String> {
        let s = self.take(N)?;
        let mut a = [0u8; N];
        a.copy_from_slice(s);
        Ok(a)
    }
}
