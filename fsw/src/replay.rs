//! Bus traces: what the flight software received and emitted, step by step, and a replay
//! that checks a build produces the same bytes.
//!
//! A harness records a flight as a **trace**: a header (the planner's settings and the solver
//! backend, which are construction arguments, not bus traffic), then for every call of
//! [`FlightSoftware::step`] the time, the uplink bytes handed to
//! [`FlightSoftware::receive`] just before it, and every byte
//! [`FlightSoftware::drain_downlink`] gave after it. Everything else the flight software
//! knows (its configuration, the sensor data, commands) came through those bytes.
//!
//! [`replay`] feeds a trace's uplink bytes to a fresh flight software at the recorded times
//! and compares what it emits with the recorded downlink, byte by byte. Because the flight
//! software is deterministic and uses `libm` for every transcendental function, a trace
//! recorded on the host replays byte-identically on the flight targets: `xtarget/` runs it
//! on `thumbv7em-none-eabihf` and `riscv32imac-unknown-none-elf` under QEMU
//! (`docs/xtarget.md`). The same check on the host (`sil replay`) tells whether a change to
//! the flight code changed its output.
//!
//! Format (all integers little-endian):
//!
//! | bytes | content |
//! |---|---|
//! | 8 | [`MAGIC`] |
//! | 4 | [`VERSION`] |
//! | 1 | solver backend ([`TraceSolver`]) |
//! | 3 | zero |
//! | 4 | length `s` of the settings (at most [`MAX_SETTINGS_BYTES`]) |
//! | `s` | [`GuidanceSettings`], postcard |
//! | per step: 8 | time, µs (non-decreasing) |
//! | 4, 4 | uplink length `u`, downlink length `d` |
//! | `u`, `d` | the uplink bytes received before the step, the downlink bytes drained after it |

use crate::exec::CycleCounter;
use crate::fsw::FlightSoftware;
use crate::guidance::GuidanceSettings;
use crate::solver::ConicSolver;
use crate::traj::TrajectoryPlanner;

/// First bytes of a trace.
pub const MAGIC: [u8; 8] = *b"RLVTRACE";
/// Format version this build reads and writes.
pub const VERSION: u32 = 1;
/// Bytes before the settings.
pub const HEADER_BYTES: usize = 20;
/// Bytes of a step's header (time and the two lengths).
pub const STEP_HEADER_BYTES: usize = 16;
/// Largest encoded settings a trace may carry (the postcard encoding of the default
/// scenario's [`GuidanceSettings`] is 878 bytes).
pub const MAX_SETTINGS_BYTES: usize = 2048;

/// The solver backend a trace was flown with (its guidance output depends on it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TraceSolver {
    /// The embedded interior-point solver (`fsw::solver::IpmSolver`), the flight default.
    Embedded,
    /// Clarabel (host only).
    Clarabel,
}

impl TraceSolver {
    /// The code stored in the header (byte 12).
    fn code(self) -> u8 {
        match self {
            Self::Embedded => 0,
            Self::Clarabel => 1,
        }
    }

    /// The backend a header code names.
    fn from_code(code: u8) -> Option<Self> {
        [Self::Embedded, Self::Clarabel]
            .into_iter()
            .find(|s| s.code() == code)
    }
}

/// What is wrong with a trace; `offset` is the byte offset in the trace.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TraceError {
    /// The first eight bytes are not [`MAGIC`].
    Magic,
    /// A format version this build does not read.
    Version(u32),
    /// An unknown solver code.
    Solver(u8),
    /// The trace ends inside `what`.
    Truncated {
        /// Offset of the incomplete item.
        offset: usize,
        /// The item.
        what: &'static str,
    },
    /// The settings do not decode, or are longer than [`MAX_SETTINGS_BYTES`].
    Settings {
        /// Offset of the settings.
        offset: usize,
    },
    /// A step's time is earlier than the previous step's.
    TimeBackwards {
        /// Offset of the step.
        offset: usize,
        /// Its time, µs.
        now_us: u64,
    },
    /// The output buffer is too small for the header.
    BufferTooSmall,
}

impl core::fmt::Display for TraceError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Magic => write!(f, "not a bus trace (the first 8 bytes are not RLVTRACE)"),
            Self::Version(v) => write!(f, "trace format version {v}; this build reads {VERSION}"),
            Self::Solver(c) => write!(f, "unknown solver code {c} at byte 12"),
            Self::Truncated { offset, what } => {
                write!(f, "the trace ends inside the {what} at byte {offset}")
            }
            Self::Settings { offset } => {
                write!(f, "the guidance settings at byte {offset} do not decode")
            }
            Self::TimeBackwards { offset, now_us } => write!(
                f,
                "the step at byte {offset} goes back in time (t = {now_us} us)"
            ),
            Self::BufferTooSmall => write!(f, "the buffer is too small for the trace header"),
        }
    }
}

/// Writes a trace header (magic, version, solver, settings) into `out`; returns its length.
pub fn write_header(
    settings: &GuidanceSettings,
    solver: TraceSolver,
    out: &mut [u8],
) -> Result<usize, TraceError> {
    if out.len() < HEADER_BYTES {
        return Err(TraceError::BufferTooSmall);
    }
    let (head, rest) = out.split_at_mut(HEADER_BYTES);
    let rest_len = rest.len().min(MAX_SETTINGS_BYTES);
    let s = postcard::to_slice(settings, &mut rest[..rest_len])
        .map_err(|_| TraceError::BufferTooSmall)?
        .len();
    head[..8].copy_from_slice(&MAGIC);
    head[8..12].copy_from_slice(&VERSION.to_le_bytes());
    head[12..16].copy_from_slice(&[solver.code(), 0, 0, 0]);
    head[16..20].copy_from_slice(&(s as u32).to_le_bytes());
    Ok(HEADER_BYTES + s)
}

/// The header of one step: its time and the lengths of the bytes that follow.
pub fn step_header(now_us: u64, up_len: u32, down_len: u32) -> [u8; STEP_HEADER_BYTES] {
    let mut h = [0u8; STEP_HEADER_BYTES];
    h[..8].copy_from_slice(&now_us.to_le_bytes());
    h[8..12].copy_from_slice(&up_len.to_le_bytes());
    h[12..16].copy_from_slice(&down_len.to_le_bytes());
    h
}

fn le_u32(b: &[u8], at: usize) -> Option<u32> {
    let s = b.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
}

fn le_u64(b: &[u8], at: usize) -> Option<u64> {
    let s = b.get(at..at.checked_add(8)?)?;
    let mut a = [0u8; 8];
    a.copy_from_slice(s);
    Some(u64::from_le_bytes(a))
}

/// A parsed trace (borrowing its bytes).
#[derive(Clone, Copy, Debug)]
pub struct Trace<'a> {
    bytes: &'a [u8],
    settings: GuidanceSettings,
    solver: TraceSolver,
    first_step: usize,
}

impl<'a> Trace<'a> {
    /// Checks the header and decodes the settings (the steps are checked as they are read).
    pub fn parse(bytes: &'a [u8]) -> Result<Self, TraceError> {
        if bytes.len() < 8 || bytes[..8] != MAGIC {
            return Err(TraceError::Magic);
        }
        let header = TraceError::Truncated {
            offset: 0,
            what: "header",
        };
        let version = le_u32(bytes, 8).ok_or(header)?;
        if version != VERSION {
            return Err(TraceError::Version(version));
        }
        let code = *bytes.get(12).ok_or(header)?;
        let solver = TraceSolver::from_code(code).ok_or(TraceError::Solver(code))?;
        let s = le_u32(bytes, 16).ok_or(header)? as usize;
        if s > MAX_SETTINGS_BYTES {
            return Err(TraceError::Settings {
                offset: HEADER_BYTES,
            });
        }
        let raw = bytes
            .get(HEADER_BYTES..HEADER_BYTES + s)
            .ok_or(TraceError::Truncated {
                offset: HEADER_BYTES,
                what: "settings",
            })?;
        let settings: GuidanceSettings = match postcard::from_bytes(raw) {
            Ok(v) => v,
            Err(_) => {
                return Err(TraceError::Settings {
                    offset: HEADER_BYTES,
                });
            }
        };
        Ok(Self {
            bytes,
            settings,
            solver,
            first_step: HEADER_BYTES + s,
        })
    }

    /// The planner settings the flight was flown with (before any configuration upload).
    pub fn settings(&self) -> &GuidanceSettings {
        &self.settings
    }

    /// The solver backend the flight was flown with.
    pub fn solver(&self) -> TraceSolver {
        self.solver
    }

    /// The steps, in order; an item is an error where the trace is malformed (and the
    /// iteration ends there).
    pub fn steps(&self) -> Steps<'a> {
        Steps {
            bytes: self.bytes,
            at: self.first_step,
            last_us: 0,
            failed: false,
        }
    }
}

/// One step of a trace.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Step<'a> {
    /// The time passed to [`FlightSoftware::step`], µs.
    pub now_us: u64,
    /// Uplink bytes received before the step.
    pub up: &'a [u8],
    /// Downlink bytes drained after the step.
    pub down: &'a [u8],
    /// Byte offset of the step in the trace.
    pub offset: usize,
}

/// Iterator over the steps of a [`Trace`].
#[derive(Clone, Debug)]
pub struct Steps<'a> {
    bytes: &'a [u8],
    at: usize,
    last_us: u64,
    failed: bool,
}

impl<'a> Iterator for Steps<'a> {
    type Item = Result<Step<'a>, TraceError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.failed || self.at >= self.bytes.len() {
            return None;
        }
        let offset = self.at;
        let r = self.read(offset);
        match r {
            Ok((step, next)) => {
                self.at = next;
                self.last_us = step.now_us;
                Some(Ok(step))
            }
            Err(e) => {
                self.failed = true;
                Some(Err(e))
            }
        }
    }
}

impl<'a> Steps<'a> {
    fn read(&self, offset: usize) -> Result<(Step<'a>, usize), TraceError> {
        let b = self.bytes;
        let truncated = |what| TraceError::Truncated { offset, what };
        let now_us = le_u64(b, offset).ok_or(truncated("step header"))?;
        let up_len = le_u32(b, offset + 8).ok_or(truncated("step header"))? as usize;
        let down_len = le_u32(b, offset + 12).ok_or(truncated("step header"))? as usize;
        if now_us < self.last_us {
            return Err(TraceError::TimeBackwards { offset, now_us });
        }
        let up_at = offset + STEP_HEADER_BYTES;
        let down_at = up_at.checked_add(up_len).ok_or(truncated("uplink bytes"))?;
        let end = down_at
            .checked_add(down_len)
            .ok_or(truncated("downlink bytes"))?;
        let up = b.get(up_at..down_at).ok_or(truncated("uplink bytes"))?;
        let down = b.get(down_at..end).ok_or(truncated("downlink bytes"))?;
        Ok((
            Step {
                now_us,
                up,
                down,
                offset,
            },
            end,
        ))
    }
}

/// What a replay fed and compared.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ReplaySummary {
    /// Steps replayed.
    pub steps: u64,
    /// Uplink bytes fed.
    pub up_bytes: u64,
    /// Downlink bytes compared (all equal to the recording).
    pub down_bytes: u64,
    /// Time of the last step replayed, µs.
    pub last_us: u64,
    /// FNV-1a (64-bit) of all downlink bytes, in order.
    pub down_fnv: u64,
}

impl core::fmt::Display for ReplaySummary {
    /// The one-line form both the host (`sil bus replay`) and the target runner
    /// (`xtarget/`) print, so that their outputs compare as strings.
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "replay steps={} up_bytes={} down_bytes={} last_us={} down_fnv={:016x}",
            self.steps, self.up_bytes, self.down_bytes, self.last_us, self.down_fnv
        )
    }
}

/// Why a replay stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReplayError {
    /// The trace is malformed.
    Trace(TraceError),
    /// The flight software emitted something else than the recording.
    Mismatch {
        /// Step index (from 0).
        step: u64,
        /// Its time, µs.
        now_us: u64,
        /// Offset in that step's downlink bytes.
        offset: usize,
        /// The recorded byte (`None`: the recording ends there).
        expected: Option<u8>,
        /// The emitted byte (`None`: the flight software emitted no more).
        got: Option<u8>,
    },
}

impl core::fmt::Display for ReplayError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Trace(e) => write!(f, "{e}"),
            Self::Mismatch {
                step,
                now_us,
                offset,
                expected,
                got,
            } => {
                write!(
                    f,
                    "downlink differs at step {step} (t = {now_us} us), byte {offset}: recorded "
                )?;
                match expected {
                    Some(b) => write!(f, "{b:#04x}")?,
                    None => write!(f, "nothing")?,
                }
                write!(f, ", emitted ")?;
                match got {
                    Some(b) => write!(f, "{b:#04x}"),
                    None => write!(f, "nothing"),
                }
            }
        }
    }
}

/// Trace time between two progress reports of [`replay`], µs.
pub const PROGRESS_PERIOD_US: u64 = 10_000_000;

/// The FNV-1a (64-bit) offset basis: the hash of no bytes.
pub const FNV1A_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// FNV-1a (64-bit) of `bytes`, continuing from `h` ([`FNV1A_OFFSET`] to start). The
/// downlink fingerprint of [`ReplaySummary`]; also usable for any byte stream that host and
/// target must agree on.
pub fn fnv1a(mut h: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        h = (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Replays `trace` into `fsw` (freshly constructed with the trace's settings and solver),
/// up to and including the last step at or before `until_us` (all steps when `None`), and
/// compares every downlink byte with the recording. Stops at the first difference.
/// `progress` is called with the summary so far after the first step at or past each
/// multiple of [`PROGRESS_PERIOD_US`] of trace time (long replays, e.g. under an emulator).
pub fn replay<P: TrajectoryPlanner, S: ConicSolver, C: CycleCounter>(
    trace: &Trace<'_>,
    fsw: &mut FlightSoftware<P, S>,
    until_us: Option<u64>,
    counter: &mut C,
    progress: &mut dyn FnMut(&ReplaySummary),
) -> Result<ReplaySummary, ReplayError> {
    let mut next_progress_us = PROGRESS_PERIOD_US;
    let mut sum = ReplaySummary {
        steps: 0,
        up_bytes: 0,
        down_bytes: 0,
        last_us: 0,
        down_fnv: FNV1A_OFFSET,
    };
    let mut buf = [0u8; 1024];
    for step in trace.steps() {
        let step = step.map_err(ReplayError::Trace)?;
        if until_us.is_some_and(|t| step.now_us > t) {
            break;
        }
        fsw.receive(step.up);
        fsw.step(step.now_us, counter);
        let mut at = 0usize;
        loop {
            let n = fsw.drain_downlink(&mut buf).min(buf.len());
            if n == 0 {
                break;
            }
            let emitted = &buf[..n];
            let recorded = step.down.get(at..).unwrap_or(&[]);
            if let Some(i) = (0..n).find(|&i| recorded.get(i) != emitted.get(i)) {
                return Err(ReplayError::Mismatch {
                    step: sum.steps,
                    now_us: step.now_us,
                    offset: at + i,
                    expected: recorded.get(i).copied(),
                    got: emitted.get(i).copied(),
                });
            }
            sum.down_fnv = fnv1a(sum.down_fnv, emitted);
            at += n;
        }
        if at != step.down.len() {
            return Err(ReplayError::Mismatch {
                step: sum.steps,
                now_us: step.now_us,
                offset: at,
                expected: step.down.get(at).copied(),
                got: None,
            });
        }
        sum.steps += 1;
        sum.up_bytes += step.up.len() as u64;
        sum.down_bytes += at as u64;
        sum.last_us = step.now_us;
        if step.now_us >= next_progress_us {
            progress(&sum);
            next_progress_us = (step.now_us / PROGRESS_PERIOD_US + 1) * PROGRESS_PERIOD_US;
        }
    }
    Ok(sum)
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::vec::Vec;

    fn trace_of(steps: &[(u64, &[u8], &[u8])]) -> Vec<u8> {
        let mut out = std::vec![0u8; HEADER_BYTES + MAX_SETTINGS_BYTES];
        let n = write_header(
            &GuidanceSettings::default(),
            TraceSolver::Embedded,
            &mut out,
        )
        .unwrap_or(0);
        out.truncate(n);
        for (t, up, down) in steps {
            out.extend_from_slice(&step_header(*t, up.len() as u32, down.len() as u32));
            out.extend_from_slice(up);
            out.extend_from_slice(down);
        }
        out
    }

    #[test]
    fn header_and_steps_round_trip() {
        let s = GuidanceSettings {
            nodes: 41,
            aero_cone_deg_kpa: 85.5,
            ..GuidanceSettings::default()
        };
        let mut out = [0u8; HEADER_BYTES + MAX_SETTINGS_BYTES];
        let n = write_header(&s, TraceSolver::Clarabel, &mut out).unwrap_or(0);
        assert!(n > HEADER_BYTES && n < 1024, "{n}");
        let t = Trace::parse(&out[..n]).map_err(|e| std::format!("{e}"));
        let t = t.as_ref().ok();
        assert_eq!(t.map(|t| *t.settings()), Some(s));
        assert_eq!(t.map(|t| t.solver()), Some(TraceSolver::Clarabel));
        assert_eq!(t.map(|t| t.steps().count()), Some(0));
        let bytes = trace_of(&[(0, b"ab", b""), (10_000, b"", b"xyz")]);
        let t = Trace::parse(&bytes).ok();
        let steps: Vec<_> = t.iter().flat_map(|t| t.steps()).collect();
        assert_eq!(steps.len(), 2);
        assert_eq!(
            steps[1].map(|s| (s.now_us, s.up, s.down)),
            Ok((10_000, &b""[..], &b"xyz"[..]))
        );
    }

    #[test]
    fn malformed_traces_are_refused_with_the_place() {
        assert_eq!(Trace::parse(b"RLVTRACX").err(), Some(TraceError::Magic));
        let good = trace_of(&[(5, b"a", b"b"), (3, b"", b"")]);
        let mut bad = good.clone();
        bad[8] = 2;
        assert_eq!(Trace::parse(&bad).err(), Some(TraceError::Version(2)));
        let mut bad = good.clone();
        bad[12] = 9;
        assert_eq!(Trace::parse(&bad).err(), Some(TraceError::Solver(9)));
        let mut bad = good.clone();
        bad[16..20].copy_from_slice(&(4096u32).to_le_bytes());
        assert!(matches!(
            Trace::parse(&bad),
            Err(TraceError::Settings { .. })
        ));
        assert!(matches!(
            Trace::parse(&good[..HEADER_BYTES + 3]),
            Err(TraceError::Truncated {
                what: "settings",
                ..
            })
        ));
        // The second step goes back in time; a cut trace ends inside a step.
        let t = Trace::parse(&good).ok();
        let last = t.iter().flat_map(|t| t.steps()).last();
        assert!(matches!(
            last,
            Some(Err(TraceError::TimeBackwards { now_us: 3, .. }))
        ));
        let cut = &good[..good.len() - STEP_HEADER_BYTES - 1];
        let t = Trace::parse(cut).ok();
        let last = t.iter().flat_map(|t| t.steps()).last();
        assert!(matches!(
            last,
            Some(Err(TraceError::Truncated {
                what: "downlink bytes",
                ..
            }))
        ));
    }
}
