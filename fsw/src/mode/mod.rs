//! Flight modes and fault detection, isolation and recovery (FDIR).
//!
//! - [`decide`] is the whole mode machine as one pure function: the current mode and an
//!   [`ModeEvent`] give a [`Decision`] (go to a mode, stay, or refuse with a
//!   [`NackReason`]). The flight software applies a decision in exactly one place
//!   (`FlightSoftware::transition`), which also emits the `Event::ModeChange` frame.
//! - Guards (`descent_ready`, `terminal_reached`, `touchdown_sensed`, ...) are pure
//!   functions of the estimate and the configuration, tested one by one.
//! - [`Fault`] lists every fault with its bit in `Telemetry::faults` and its code in
//!   `Event::Fault`; [`FaultSet`] holds the active ones. `docs/fdir.md` is the table of
//!   detection, response and recovery.

use crate::bus::msg::FlightMode;

/// Every mode, for exhaustive tests.
pub const MODES: [FlightMode; 7] = [
    FlightMode::Boot,
    FlightMode::Configured,
    FlightMode::Armed,
    FlightMode::Descent,
    FlightMode::Terminal,
    FlightMode::Touchdown,
    FlightMode::Safe,
];

/// What can make the mode change.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModeEvent {
    /// A configuration was validated and applied.
    ConfigAccepted,
    /// `Command::Arm`.
    Arm,
    /// `Command::Abort`.
    Abort,
    /// `Command::SetMode`.
    SetMode(FlightMode),
    /// Fresh state and a trajectory are on board (guard [`descent_ready`]).
    DescentReady,
    /// Below the terminal altitude (guard [`terminal_reached`]).
    TerminalReached,
    /// Touchdown sensed (guard [`touchdown_sensed`]).
    TouchdownSensed,
    /// A fault whose response is Safe.
    FatalFault(Fault),
}

/// Why a command was refused (`Nack::reason`, `docs/icd.md`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u16)]
pub enum NackReason {
    /// The command is not allowed in the current mode.
    NotAllowedInMode = 1,
    /// Arming needs a valid configuration.
    NoValidConfig = 2,
    /// A configuration chunk is malformed.
    BadChunk = 3,
    /// The commit names another upload, or chunks are missing.
    ConfigIncomplete = 4,
    /// The CRC-32C over the uploaded entries does not match the commit.
    ConfigHashMismatch = 5,
    /// A field is invalid (`Nack::field` and `Nack::index` name it).
    ConfigInvalid = 6,
    /// Arming needs a fresh, valid state estimate.
    NoState = 7,
    /// A `Hello` announced another ICD version.
    IcdVersion = 8,
}

/// Result of [`decide`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Decision {
    /// Change to this mode.
    To(FlightMode),
    /// Nothing to do (the event does not apply in this mode).
    Stay,
    /// Refuse the command.
    Refuse(NackReason),
}

/// Mode-change reason codes (`Event::ModeChange::reason`).
pub const fn reason_code(event: ModeEvent) -> u16 {
    match event {
        ModeEvent::ConfigAccepted => 1,
        ModeEvent::Arm => 2,
        ModeEvent::Abort => 3,
        ModeEvent::SetMode(_) => 4,
        ModeEvent::DescentReady => 5,
        ModeEvent::TerminalReached => 6,
        ModeEvent::TouchdownSensed => 7,
        ModeEvent::FatalFault(f) => 100 + f as u16,
    }
}

/// The mode machine. `config_valid` tells whether a valid configuration is held;
/// `state_ready` whether a fresh state estimate is (for arming).
pub const fn decide(
    mode: FlightMode,
    event: ModeEvent,
    config_valid: bool,
    state_ready: bool,
) -> Decision {
    use Decision::*;
    use FlightMode as M;
    match (mode, event) {
        // Safe and Touchdown are final.
        (M::Safe | M::Touchdown, ModeEvent::Arm | ModeEvent::Abort | ModeEvent::SetMode(_)) => {
            Refuse(NackReason::NotAllowedInMode)
        }
        (M::Safe | M::Touchdown, _) => Stay,
        (_, ModeEvent::Abort) => To(M::Safe),
        (_, ModeEvent::SetMode(M::Safe)) => To(M::Safe),
        (_, ModeEvent::FatalFault(_)) => To(M::Safe),
        (M::Boot, ModeEvent::ConfigAccepted) => To(M::Configured),
        (M::Configured, ModeEvent::ConfigAccepted) => Stay,
        (_, ModeEvent::ConfigAccepted) => Stay,
        (M::Boot, ModeEvent::Arm | ModeEvent::SetMode(M::Armed)) => {
            Refuse(NackReason::NoValidConfig)
        }
        (M::Configured, ModeEvent::Arm | ModeEvent::SetMode(M::Armed)) => {
            if !config_valid {
                Refuse(NackReason::NoValidConfig)
            } else if !state_ready {
                Refuse(NackReason::NoState)
            } else {
                To(M::Armed)
            }
        }
        (M::Armed, ModeEvent::SetMode(M::Configured)) => To(M::Configured),
        (M::Armed, ModeEvent::DescentReady) => To(M::Descent),
        (M::Descent, ModeEvent::TerminalReached) => To(M::Terminal),
        (M::Descent | M::Terminal, ModeEvent::TouchdownSensed) => To(M::Touchdown),
        (_, ModeEvent::Arm | ModeEvent::SetMode(_)) => Refuse(NackReason::NotAllowedInMode),
        _ => Stay,
    }
}

/// Faults, with their bit in `Telemetry::faults` (`1 << fault as u32`) and their
/// `Event::Fault::code` (`fault as u16`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Fault {
    /// No valid configuration held.
    ConfigMissing = 0,
    /// The last configuration commit was refused.
    ConfigInvalid = 1,
    /// The state estimate is older than the stale limit.
    SensorStale = 2,
    /// Consecutive sensor frames were refused.
    SensorInvalid = 3,
    /// CRC errors within one health period reached the burst threshold.
    CrcBurst = 4,
    /// Consecutive guidance failures reached the limit.
    GuidanceFailure = 5,
    /// A guidance solve took longer than the latency budget.
    GuidanceOverrun = 6,
    /// A gimbal stayed saturated longer than the time limit.
    ActuatorSaturation = 7,
    /// Propellant below the reserve.
    PropellantLow = 8,
    /// Propellant exhausted (mass at dry mass).
    PropellantExhausted = 9,
    /// The state estimate is older than the lost limit (navigation lost).
    SensorLost = 10,
}

/// Every fault, for exhaustive tests and documentation.
pub const FAULTS: [Fault; 11] = [
    Fault::ConfigMissing,
    Fault::ConfigInvalid,
    Fault::SensorStale,
    Fault::SensorInvalid,
    Fault::CrcBurst,
    Fault::GuidanceFailure,
    Fault::GuidanceOverrun,
    Fault::ActuatorSaturation,
    Fault::PropellantLow,
    Fault::PropellantExhausted,
    Fault::SensorLost,
];

impl Fault {
    /// The fault whose `Event::Fault::code` is `code`, or `None` for a code no fault has.
    pub fn from_code(code: u16) -> Option<Fault> {
        FAULTS.iter().copied().find(|&f| f as u16 == code)
    }
}

/// The active faults, one bit each.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FaultSet(pub u32);

impl FaultSet {
    /// `true` when `fault` is active.
    pub const fn has(self, fault: Fault) -> bool {
        self.0 & (1 << fault as u32) != 0
    }
    /// Sets `fault` to `active`; returns `true` when that changed the set.
    pub fn set(&mut self, fault: Fault, active: bool) -> bool {
        let before = self.0;
        if active {
            self.0 |= 1 << fault as u32;
        } else {
            self.0 &= !(1 << fault as u32);
        }
        before != self.0
    }
}

/// Guard Armed → Descent: a state estimate no older than the stale limit and a trajectory.
pub const fn descent_ready(estimate_fresh: bool, has_trajectory: bool) -> bool {
    estimate_fresh && has_trajectory
}

/// Guard Descent → Terminal: altitude at or below the terminal altitude.
pub fn terminal_reached(alt_m: f64, terminal_alt_m: f64) -> bool {
    alt_m <= terminal_alt_m
}

/// Guard → Touchdown: the vehicle has stopped (vertical speed within the threshold) at or
/// below the touchdown altitude, or the estimate is a whole touchdown altitude below the
/// ground whatever the speed (the engine must stop either way). The touchdown altitude is
/// a band, wider than the altitude error of the estimate: a vehicle still sinking at the
/// landing rate inside it is not down yet, so an altitude reading a few metres low does not
/// cut the engine above the pad.
pub fn touchdown_sensed(
    alt_m: f64,
    v_up_mps: f64,
    touchdown_alt_m: f64,
    touchdown_speed_mps: f64,
) -> bool {
    (alt_m <= touchdown_alt_m && v_up_mps.abs() <= touchdown_speed_mps) || alt_m <= -touchdown_alt_m
}

/// Guard for [`Fault::PropellantLow`].
pub fn propellant_low(mass_kg: f64, dry_mass_kg: f64, reserve_kg: f64) -> bool {
    mass_kg - dry_mass_kg < reserve_kg
}

/// Guard for [`Fault::PropellantExhausted`].
pub fn propellant_exhausted(mass_kg: f64, dry_mass_kg: f64) -> bool {
    mass_kg <= dry_mass_kg
}

#[cfg(test)]
mod tests {
    use super::*;
    use FlightMode as M;

    #[test]
    fn every_fault_code_maps_back_to_its_fault_and_no_other_code_does() {
        for (i, &f) in FAULTS.iter().enumerate() {
            assert_eq!(f as usize, i, "FAULTS is in code order");
            assert_eq!(Fault::from_code(f as u16), Some(f));
        }
        for code in [FAULTS.len() as u16, 31, 32, u16::MAX] {
            assert_eq!(Fault::from_code(code), None, "code {code}");
        }
    }

    fn events() -> [ModeEvent; 15] {
        [
            ModeEvent::ConfigAccepted,
            ModeEvent::Arm,
            ModeEvent::Abort,
            ModeEvent::SetMode(M::Boot),
            ModeEvent::SetMode(M::Configured),
            ModeEvent::SetMode(M::Armed),
            ModeEvent::SetMode(M::Descent),
            ModeEvent::SetMode(M::Terminal),
            ModeEvent::SetMode(M::Touchdown),
            ModeEvent::SetMode(M::Safe),
            ModeEvent::DescentReady,
            ModeEvent::TerminalReached,
            ModeEvent::TouchdownSensed,
            ModeEvent::FatalFault(Fault::SensorLost),
            ModeEvent::FatalFault(Fault::PropellantExhausted),
        ]
    }

    /// The expected transition table, written out by hand (rows: modes, columns:
    /// [`events`]). `S` stay, `R` refuse (NotAllowedInMode), `N` refuse (NoValidConfig),
    /// else the target mode.
    #[test]
    fn transition_table_every_mode_every_event() {
        use Decision::{Refuse, Stay, To};
        let r = Refuse(NackReason::NotAllowedInMode);
        let n = Refuse(NackReason::NoValidConfig);
        let safe = To(M::Safe);
        let table: [(M, [Decision; 15]); 7] = [
            (
                M::Boot,
                [
                    To(M::Configured),
                    n,
                    safe,
                    r,
                    r,
                    n,
                    r,
                    r,
                    r,
                    safe,
                    Stay,
                    Stay,
                    Stay,
                    safe,
                    safe,
                ],
            ),
            (
                M::Configured,
                [
                    Stay,
                    To(M::Armed),
                    safe,
                    r,
                    r,
                    To(M::Armed),
                    r,
                    r,
                    r,
                    safe,
                    Stay,
                    Stay,
                    Stay,
                    safe,
                    safe,
                ],
            ),
            (
                M::Armed,
                [
                    Stay,
                    r,
                    safe,
                    r,
                    To(M::Configured),
                    r,
                    r,
                    r,
                    r,
                    safe,
                    To(M::Descent),
                    Stay,
                    Stay,
                    safe,
                    safe,
                ],
            ),
            (
                M::Descent,
                [
                    Stay,
                    r,
                    safe,
                    r,
                    r,
                    r,
                    r,
                    r,
                    r,
                    safe,
                    Stay,
                    To(M::Terminal),
                    To(M::Touchdown),
                    safe,
                    safe,
                ],
            ),
            (
                M::Terminal,
                [
                    Stay,
                    r,
                    safe,
                    r,
                    r,
                    r,
                    r,
                    r,
                    r,
                    safe,
                    Stay,
                    Stay,
                    To(M::Touchdown),
                    safe,
                    safe,
                ],
            ),
            (
                M::Touchdown,
                [
                    Stay, r, r, r, r, r, r, r, r, r, Stay, Stay, Stay, Stay, Stay,
                ],
            ),
            (
                M::Safe,
                [
                    Stay, r, r, r, r, r, r, r, r, r, Stay, Stay, Stay, Stay, Stay,
                ],
            ),
        ];
        for (mode, row) in table {
            for (event, expected) in events().into_iter().zip(row) {
                assert_eq!(
                    decide(mode, event, true, true),
                    expected,
                    "{mode:?} x {event:?}"
                );
            }
        }
        assert_eq!(MODES.len(), table.len());
    }

    #[test]
    fn arming_needs_config_and_state() {
        assert_eq!(
            decide(M::Configured, ModeEvent::Arm, false, true),
            Decision::Refuse(NackReason::NoValidConfig)
        );
        assert_eq!(
            decide(M::Configured, ModeEvent::Arm, true, false),
            Decision::Refuse(NackReason::NoState)
        );
    }

    #[test]
    fn guards() {
        assert!(
            descent_ready(true, true) && !descent_ready(false, true) && !descent_ready(true, false)
        );
        assert!(terminal_reached(500.0, 500.0) && !terminal_reached(500.1, 500.0));
        // Defaults: a 5 m band, stopped to within 1 m/s.
        assert!(touchdown_sensed(0.4, -0.5, 5.0, 1.0));
        assert!(
            touchdown_sensed(4.0, 0.2, 5.0, 1.0),
            "stopped, altitude reading high"
        );
        assert!(
            !touchdown_sensed(2.0, -5.0, 5.0, 1.0),
            "still sinking at the landing rate: an altitude reading low"
        );
        assert!(
            touchdown_sensed(-5.1, -15.0, 5.0, 1.0),
            "far below ground: always"
        );
        assert!(!touchdown_sensed(-1.0, -5.0, 5.0, 1.0));
        assert!(!touchdown_sensed(6.0, 0.0, 5.0, 1.0));
        assert!(propellant_low(2900.0, 2750.0, 200.0) && !propellant_low(3000.0, 2750.0, 200.0));
        assert!(propellant_exhausted(2750.0, 2750.0) && !propellant_exhausted(2751.0, 2750.0));
    }

    #[test]
    fn fault_set_reports_changes() {
        let mut f = FaultSet::default();
        assert!(f.set(Fault::CrcBurst, true));
        assert!(!f.set(Fault::CrcBurst, true));
        assert!(f.has(Fault::CrcBurst) && f.0 == 1 << 4);
        assert!(f.set(Fault::CrcBurst, false) && f.0 == 0);
    }
}
