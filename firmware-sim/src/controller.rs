//! The servo loop.

use core::cmp::Ordering;
use core::fmt;

use heapless::Deque;
use hexcal_core::Pose;
use hexcal_core::correction::{CorrectionError, StrutCommand};
use hexcal_core::kinematics::{FkError, PoseTracker, TrackOptions};

use crate::block::{BlockError, ParameterBlock};

/// Servo rate, ticks per second.
pub const SERVO_RATE_HZ: u32 = 1000;

/// Ticks over which the acceleration check takes each speed: the acceleration is
/// (s_k − 2·s_{k−m} + s_{k−2m}) / (m/rate)² with m this many ticks. In f32 the second
/// difference of one tick is rounding noise of up to about 600 mm/s² at 1 m strut lengths;
/// over 8 ticks it is 64 times smaller (docs/FIRMWARE.md).
pub const ACCELERATION_BASELINE_TICKS: usize = 8;

/// The sensor commands the checks keep: the last 2m (a power of two, indexed by a mask).
const KEPT: usize = 2 * ACCELERATION_BASELINE_TICKS;
const _: () = assert!(KEPT.is_power_of_two());

/// Why the controller stopped moving. It holds its last command until [`Controller::reset`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Fault {
    /// A target needs a strut beyond its stroke, or IK failed, or a reading was non-finite.
    Correction(CorrectionError<f32>),
    /// The sensor readings could not be turned into a pose.
    Kinematics(FkError<f32>),
    /// A tick was asked for before any parameter block was loaded.
    NoParameters,
    /// A strut's commanded sensor value would change faster than the configured limit.
    SpeedExceeded {
        /// The strut (0–5).
        strut: usize,
        /// The speed the command asked for, mm/s.
        mm_per_s: f32,
    },
    /// A strut's commanded speed would change faster than the configured limit.
    AccelerationExceeded {
        /// The strut (0–5).
        strut: usize,
        /// The acceleration the command asked for, mm/s².
        mm_per_s2: f32,
    },
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Correction(e) => write!(f, "fault: {e}"),
            Self::Kinematics(e) => write!(f, "fault: {e}"),
            Self::NoParameters => write!(f, "fault: no parameter block loaded"),
            Self::SpeedExceeded { strut, mm_per_s } => {
                write!(f, "fault: strut {strut} commanded at {mm_per_s} mm/s, above its speed limit")
            }
            Self::AccelerationExceeded { strut, mm_per_s2 } => {
                write!(f, "fault: strut {strut} commanded at {mm_per_s2} mm/s², above its acceleration limit")
            }
        }
    }
}

impl core::error::Error for Fault {}

/// The controller's state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum State {
    /// No parameter block yet.
    Unconfigured,
    /// Running.
    Ready,
    /// Stopped by a fault; motion is held.
    Faulted(Fault),
}

/// What one servo tick did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tick {
    /// Tick count since start.
    pub index: u64,
    /// The target pose this tick.
    pub target: Pose<f32>,
    /// The strut command sent to the servos.
    pub command: StrutCommand<f32>,
    /// The pose computed from this tick's sensor readings (forward kinematics, warm-started
    /// from the previous tick's).
    pub measured: Pose<f32>,
    /// Forward-kinematics steps this tick took: chord steps of the pose tracker
    /// (`hexcal_core::kinematics::PoseTracker`), or the full solve's iterations on the first
    /// tick after a parameter load or a reset.
    pub fk_iterations: u32,
}

/// A hexapod controller with a command queue of `Q` target poses.
#[derive(Clone, Debug)]
pub struct Controller<const Q: usize> {
    params: Option<ParameterBlock>,
    queue: Deque<Pose<f32>, Q>,
    state: State,
    target: Pose<f32>,
    measured: Pose<f32>,
    /// Forward kinematics' state between ticks; started afresh after a load or a reset.
    tracker: Option<PoseTracker<f32>>,
    last_command: Option<StrutCommand<f32>>,
    /// The sensor commands of the last [`KEPT`] ticks, a ring whose newest is at `newest`;
    /// started (`history_started`) on the first tick from the command at the held target
    /// (at rest).
    history: [[f32; 6]; KEPT],
    history_started: bool,
    newest: usize,
    ticks: u64,
    max_strut_speed_mm_s: Option<f32>,
    max_strut_acceleration_mm_s2: Option<f32>,
}

impl<const Q: usize> Controller<Q> {
    /// A controller at rest at `home`, without parameters.
    #[must_use]
    pub fn new(home: Pose<f32>) -> Self {
        Self {
            params: None,
            queue: Deque::new(),
            state: State::Unconfigured,
            target: home,
            measured: home,
            tracker: None,
            last_command: None,
            history: [[0.0; 6]; KEPT],
            history_started: false,
            newest: 0,
            ticks: 0,
            max_strut_speed_mm_s: None,
            max_strut_acceleration_mm_s2: None,
        }
    }

    /// Limits every strut's commanded speed (sensor mm per second at [`SERVO_RATE_HZ`]); a
    /// command beyond it faults. `None` (the default) checks nothing.
    pub fn set_max_strut_speed(&mut self, mm_per_s: Option<f32>) {
        self.max_strut_speed_mm_s = mm_per_s;
    }

    /// Limits every strut's commanded acceleration (the change of its speed from tick to
    /// tick, sensor mm/s²); a command beyond it faults. `None` (the default) checks nothing.
    pub fn set_max_strut_acceleration(&mut self, mm_per_s2: Option<f32>) {
        self.max_strut_acceleration_mm_s2 = mm_per_s2;
    }

    /// Loads a parameter block. A block that is refused leaves the controller with its last
    /// good parameters and state.
    ///
    /// # Errors
    /// [`BlockError`] from [`ParameterBlock::decode`].
    pub fn load_parameters(&mut self, bytes: &[u8]) -> Result<(), BlockError> {
        let block = ParameterBlock::decode(bytes)?;
        self.params = Some(block);
        self.tracker = None;
        self.history_started = false;
        if self.state == State::Unconfigured {
            self.state = State::Ready;
        }
        Ok(())
    }

    /// The loaded parameters.
    #[must_use]
    pub fn parameters(&self) -> Option<&ParameterBlock> {
        self.params.as_ref()
    }

    /// Queues a target pose.
    ///
    /// # Errors
    /// Hands the pose back when the queue is full.
    pub fn enqueue(&mut self, pose: Pose<f32>) -> Result<(), Pose<f32>> {
        self.queue.push_back(pose)
    }

    /// Free places in the queue.
    #[must_use]
    pub fn queue_space(&self) -> usize {
        Q - self.queue.len()
    }

    /// The state.
    #[must_use]
    pub fn state(&self) -> State {
        self.state
    }

    /// The command last sent (held while faulted).
    #[must_use]
    pub fn last_command(&self) -> Option<&StrutCommand<f32>> {
        self.last_command.as_ref()
    }

    /// Clears a fault and the queue; the controller holds position (at rest at its last
    /// command).
    pub fn reset(&mut self) {
        self.queue.clear();
        self.tracker = None;
        if let Some(c) = self.last_command {
            self.history = [c.sensor_mm; KEPT];
        }
        self.state = if self.params.is_some() { State::Ready } else { State::Unconfigured };
    }

    /// The strut command for the next target (the queue's head, or the last target held),
    /// checked against the speed and acceleration limits from the last two commands (the
    /// first tick's from the command at the held target, at rest).
    ///
    /// # Errors
    /// The fault, which also stops the controller.
    pub fn command(&mut self, temperatures_c: &[f32; 6]) -> Result<StrutCommand<f32>, Fault> {
        if !self.history_started {
            self.start_history(temperatures_c)?;
        }
        let params = self.ready()?;
        let target = self.queue.front().copied().unwrap_or(self.target);
        match params.correction.command(&params.hexapod, &target, temperatures_c) {
            Ok(cmd) => {
                if let Some(fault) = self.limit_fault(&cmd) {
                    return Err(self.fault(fault));
                }
                self.queue.pop_front();
                self.target = target;
                self.last_command = Some(cmd);
                self.newest = (self.newest + 1) & (KEPT - 1);
                if let Some(slot) = self.history.get_mut(self.newest) {
                    *slot = cmd.sensor_mm;
                }
                Ok(cmd)
            }
            Err(e) => Err(self.fault(Fault::Correction(e))),
        }
    }

    /// One servo tick: the command for the next target, then the pose from `sensor_mm`, the
    /// readings the servos report at the end of the tick.
    ///
    /// # Errors
    /// The fault, which also stops the controller.
    #[inline] // one call site, the servo loop: inlined, the tick saves its result's copy
    pub fn tick(
        &mut self,
        temperatures_c: &[f32; 6],
        sensor_mm: impl FnOnce(&StrutCommand<f32>) -> [f32; 6],
    ) -> Result<Tick, Fault> {
        let command = self.command(temperatures_c)?;
        let readings = sensor_mm(&command);
        let params = self.ready()?;
        let lengths = params
            .correction
            .lengths_from_readings(&params.hexapod, &readings, temperatures_c)
            .map_err(|e| self.fault(Fault::Correction(e)))?;
        let params = self.params.as_ref().ok_or(Fault::NoParameters)?;
        let tracked = track(&mut self.tracker, params, &self.measured, &lengths);
        let (pose, fk_iterations) = tracked.map_err(|e| self.fault(Fault::Kinematics(e)))?;
        self.measured = pose;
        self.ticks += 1;
        Ok(Tick { index: self.ticks, target: self.target, command, measured: pose, fk_iterations })
    }

    /// Starts the checks' history at rest at the held target. Kept out of line: once after
    /// a start or a load.
    #[inline(never)]
    fn start_history(&mut self, temperatures_c: &[f32; 6]) -> Result<(), Fault> {
        let params = self.ready()?;
        match params.correction.command(&params.hexapod, &self.target, temperatures_c) {
            Ok(held) => {
                self.history = [held.sensor_mm; KEPT];
                self.history_started = true;
                Ok(())
            }
            Err(e) => Err(self.fault(Fault::Correction(e))),
        }
    }

    /// The first strut whose command moves faster than the speed limit from the last
    /// command, or whose speed over [`ACCELERATION_BASELINE_TICKS`] changes faster than the
    /// acceleration limit (from the commands m and 2m ticks before).
    fn limit_fault(&self, cmd: &StrutCommand<f32>) -> Option<Fault> {
        const M: usize = ACCELERATION_BASELINE_TICKS;
        let back = |ticks: usize| self.history.get((self.newest + KEPT - ticks) & (KEPT - 1));
        let (last, mid, first) = (back(0)?, back(M - 1)?, back(2 * M - 1)?);
        let rate = SERVO_RATE_HZ as f32;
        let per_baseline = rate * rate / (M * M) as f32;
        let speed = self.max_strut_speed_mm_s.unwrap_or(f32::INFINITY);
        let acceleration = self.max_strut_acceleration_mm_s2.unwrap_or(f32::INFINITY);
        for (strut, (((now, l), m), f)) in cmd.sensor_mm.iter().zip(last).zip(mid).zip(first).enumerate() {
            let mm_per_s = (now - l).abs() * rate;
            if !matches!(mm_per_s.partial_cmp(&speed), Some(Ordering::Less | Ordering::Equal)) {
                return Some(Fault::SpeedExceeded { strut, mm_per_s });
            }
            let mm_per_s2 = ((now - m) - (m - f)).abs() * per_baseline;
            if !matches!(mm_per_s2.partial_cmp(&acceleration), Some(Ordering::Less | Ordering::Equal)) {
                return Some(Fault::AccelerationExceeded { strut, mm_per_s2 });
            }
        }
        None
    }

    fn ready(&self) -> Result<&ParameterBlock, Fault> {
        match (self.state, self.params.as_ref()) {
            (State::Faulted(f), _) => Err(f),
            (_, Some(p)) => Ok(p),
            (_, None) => Err(Fault::NoParameters),
        }
    }

    fn fault(&mut self, f: Fault) -> Fault {
        self.state = State::Faulted(f);
        f
    }
}

/// The pose of `lengths_mm` and the steps it took: one tick of `tracker`, or the full solve
/// from `measured` (the last measured pose) that starts it.
fn track(
    tracker: &mut Option<PoseTracker<f32>>,
    params: &ParameterBlock,
    measured: &Pose<f32>,
    lengths_mm: &[f32; 6],
) -> Result<(Pose<f32>, u32), FkError<f32>> {
    if let Some(t) = tracker.as_mut() {
        let tracked = t.track(&params.hexapod, lengths_mm)?;
        return Ok((tracked.pose, tracked.steps));
    }
    let (started, solution) = PoseTracker::start(&params.hexapod, lengths_mm, measured, &TrackOptions::default())?;
    *tracker = Some(started);
    Ok((solution.pose, solution.iterations))
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use hexcal_core::correction::StrutCorrection;
    use hexcal_core::nominal;

    fn controller() -> Controller<8> {
        let mut c = Controller::new(nominal::home_pose());
        let block = ParameterBlock {
            hexapod: nominal::hexapod::<f32>(),
            correction: StrutCorrection::ideal(nominal::stroke()).unwrap(),
        };
        c.load_parameters(&block.encode()).unwrap();
        c
    }

    #[test]
    fn ticks_follow_the_queue_and_hold_the_last_target() {
        let mut c = controller();
        let a = Pose::from_xyz_abc_deg(10.0, 0.0, 400.0, 0.0, 0.0, 0.0).unwrap();
        c.enqueue(a).unwrap();
        let t = c.tick(&[20.0; 6], |cmd| cmd.sensor_mm).unwrap();
        assert!(t.measured.distance_to(&a).0 < 1e-2);
        let t2 = c.tick(&[20.0; 6], |cmd| cmd.sensor_mm).unwrap();
        assert_eq!(t2.target, a);
    }

    #[test]
    fn a_full_queue_hands_the_pose_back() {
        let mut c = controller();
        let p = nominal::home_pose::<f32>();
        for _ in 0..8 {
            c.enqueue(p).unwrap();
        }
        assert_eq!(c.enqueue(p), Err(p));
    }

    #[test]
    fn stroke_fault_stops_and_holds_until_reset() {
        let mut c = controller();
        let ok = c.tick(&[20.0; 6], |cmd| cmd.sensor_mm).unwrap();
        c.enqueue(Pose::from_xyz_abc_deg(0.0, 0.0, 1000.0, 0.0, 0.0, 0.0).unwrap()).unwrap();
        let err = c.tick(&[20.0; 6], |cmd| cmd.sensor_mm).unwrap_err();
        assert!(matches!(err, Fault::Correction(CorrectionError::StrokeExceeded { .. })));
        assert_eq!(c.state(), State::Faulted(err));
        assert_eq!(c.last_command(), Some(&ok.command));
        assert_eq!(c.tick(&[20.0; 6], |cmd| cmd.sensor_mm).unwrap_err(), err);
        c.reset();
        assert!(c.tick(&[20.0; 6], |cmd| cmd.sensor_mm).is_ok());
    }

    #[test]
    fn a_corrupt_block_keeps_the_last_good_parameters() {
        let mut c = controller();
        let before = *c.parameters().unwrap();
        let mut bytes = before.encode();
        bytes[100] ^= 1;
        assert!(matches!(c.load_parameters(&bytes), Err(BlockError::Checksum { .. })));
        assert_eq!(c.parameters(), Some(&before));
        assert_eq!(c.state(), State::Ready);
    }

    #[test]
    fn a_command_faster_than_the_limit_faults() {
        let mut c = controller();
        c.set_max_strut_speed(Some(100.0));
        c.tick(&[20.0; 6], |cmd| cmd.sensor_mm).unwrap();
        // 1 mm in one 1 ms tick is 1000 mm/s.
        c.enqueue(Pose::from_xyz_abc_deg(0.0, 0.0, 401.0, 0.0, 0.0, 0.0).unwrap()).unwrap();
        let err = c.tick(&[20.0; 6], |cmd| cmd.sensor_mm).unwrap_err();
        assert!(matches!(err, Fault::SpeedExceeded { mm_per_s, .. } if mm_per_s > 500.0), "{err:?}");
        assert_eq!(c.state(), State::Faulted(err));
    }

    #[test]
    fn the_first_tick_is_checked_from_the_held_target() {
        // No tick before: 1 mm in the very first tick is still 1000 mm/s.
        let mut c = controller();
        c.set_max_strut_speed(Some(100.0));
        c.enqueue(Pose::from_xyz_abc_deg(0.0, 0.0, 401.0, 0.0, 0.0, 0.0).unwrap()).unwrap();
        let err = c.tick(&[20.0; 6], |cmd| cmd.sensor_mm).unwrap_err();
        assert!(matches!(err, Fault::SpeedExceeded { mm_per_s, .. } if mm_per_s > 500.0), "{err:?}");
    }

    #[test]
    fn a_speed_change_faster_than_the_limit_faults() {
        let mut c = controller();
        c.set_max_strut_acceleration(Some(1000.0));
        // 20 µm a tick from rest: 20 mm/s reached in one tick. Over the 8-tick baseline the
        // speed change shows as (s_k − 2·s_(k−8) + s_(k−16)) · 1e6 / 64, which reaches the
        // limit within the first 8 ticks (the struts take 0.5–0.9 of the Z travel).
        let mut fault = None;
        for k in 1..=16 {
            let z = 400.0 + 0.02 * k as f32;
            c.enqueue(Pose::from_xyz_abc_deg(0.0, 0.0, z, 0.0, 0.0, 0.0).unwrap()).unwrap();
            if let Err(e) = c.tick(&[20.0; 6], |cmd| cmd.sensor_mm) {
                fault = Some((k, e));
                break;
            }
        }
        let (k, e) = fault.expect("the acceleration check never faulted");
        assert!(matches!(e, Fault::AccelerationExceeded { mm_per_s2, .. } if mm_per_s2 > 1000.0), "{e:?}");
        assert!(k <= 8, "{k}");
        // A ramp within the limit runs: 500 mm/s² from rest for 100 ticks.
        let mut c = controller();
        c.set_max_strut_acceleration(Some(1000.0));
        for k in 1..=100u32 {
            let t = k as f32 / 1000.0;
            let z = 400.0 + 0.5 * 500.0 * t * t;
            c.enqueue(Pose::from_xyz_abc_deg(0.0, 0.0, z, 0.0, 0.0, 0.0).unwrap()).unwrap();
            c.tick(&[20.0; 6], |cmd| cmd.sensor_mm).unwrap();
        }
    }

    #[test]
    fn no_parameters_is_a_fault() {
        let mut c: Controller<4> = Controller::new(nominal::home_pose());
        assert_eq!(c.tick(&[20.0; 6], |cmd| cmd.sensor_mm).unwrap_err(), Fault::NoParameters);
    }
}
