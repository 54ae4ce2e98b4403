//! The measurement geometry of the perfect dataset, precomputed once so that each Monte Carlo
//! trial only adds errors: every reading's tracker-frame position and beam, and, for points
//! the machine's strut errors move, their displacement per millimetre of strut length.

use hexcal_core::calibration::{
    DefaultCalibrationInput, HomeMeasurement, MAX_STATIONS, Measured, SpindleCircle, SweepPose,
};
use nalgebra::{Isometry3, Matrix3, Point3, Vector3};

use crate::procedure::budget::{Beam, Clock, Draw, Phase};
use crate::procedure::physical::{PhysicalProcedure, ProcedureError};
use crate::procedure::strut_state::{JointAxes, StrutAt};
use crate::procedure::time;

/// A tracker station as a rotation and translation: p_meas = R⁻¹·(p_M − t).
#[derive(Clone, Debug, PartialEq)]
struct Station {
    r_inv: Matrix3<f64>,
    t: Vector3<f64>,
}

impl Station {
    fn new(m_t_meas: &Isometry3<f64>) -> Self {
        Self { r_inv: m_t_meas.rotation.to_rotation_matrix().into_inner().transpose(), t: m_t_meas.translation.vector }
    }

    fn to_meas(&self, p_m: &Point3<f64>) -> Vector3<f64> {
        self.r_inv * (p_m.coords - self.t)
    }

    /// A direction (or displacement) of M in the station's frame.
    fn rotate(&self, v: &Vector3<f64>) -> Vector3<f64> {
        self.r_inv * v
    }
}

/// A reading of a point that does not move: its perfect position, beam and station.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Fixed {
    meas: Vector3<f64>,
    beam: Beam,
    station: usize,
}

impl Fixed {
    fn new(stations: &[Station], station: usize, p_m: &Point3<f64>) -> Self {
        let meas = stations[station].to_meas(p_m);
        Self { meas, beam: Beam::to(&meas), station }
    }

    #[inline(always)] // the trials' hot loop (see `Sampler`'s draws)
    fn read(&self, scales: &Scales, draw: &mut impl Draw) -> Point3<f64> {
        reading(self.station, self.meas, &self.beam, scales, draw)
    }
}

/// The reading of station `station` of a point at `meas` in its frame (perfect, or moved by
/// the machine's errors) along `beam`: the station's scale applied, the tracker's error added.
#[inline(always)] // the trials' hot loop (see `Sampler`'s draws)
fn reading(station: usize, meas: Vector3<f64>, beam: &Beam, scales: &Scales, draw: &mut impl Draw) -> Point3<f64> {
    Point3::from(scales.apply(station, meas) + draw.tracker_at(beam, station))
}

/// Each station's distance scale for one fill (`Draw::station_scale`), read once: the
/// readings of a station without a scale error are left as they are, not multiplied by 1.
struct Scales([f64; MAX_STATIONS]);

impl Scales {
    fn of(draw: &mut impl Draw) -> Self {
        Self(core::array::from_fn(|k| draw.station_scale(k)))
    }

    #[inline]
    fn apply(&self, station: usize, meas: Vector3<f64>) -> Vector3<f64> {
        match self.0.get(station) {
            Some(s) if *s != 0.0 => meas * (1.0 + s),
            _ => meas,
        }
    }
}

/// The calibration measurement's clock (`procedure::time`): seconds from the start of the
/// sweeps at sweep pose `k` of strut `strut` (a move and five readings a pose), and at home
/// repeat `k` after the sweeps and the spindle.
fn sweep_clock_s(strut: usize, k: usize, poses: usize) -> f64 {
    let per_pose = time::default_seconds(1, time::SWEEP_POSE_POINTS);
    (strut * poses + k) as f64 * per_pose
}

/// One sweep pause in the sweep's station frame (the readings' frame): the swept strut's
/// base joint, the vector from it to the platform joint and the platform gauge points, with
/// their motion per mm of the strut's length, so that a trial only adds its errors.
#[derive(Clone, Debug, PartialEq)]
struct Pause {
    base: Vector3<f64>,
    strut: Vector3<f64>,
    strut_per_mm: Vector3<f64>,
    gauge: [Vector3<f64>; 3],
    gauge_per_mm: [Vector3<f64>; 3],
    strut_beams: [Beam; 2],
    gauge_beams: [Beam; 3],
    /// The swept strut there, for the physical model's repeatable errors.
    at: StrutAt,
}

/// One strut's sweep: its station, M's vertical in that station's frame (the strut gauge
/// points' offset is horizontal in M), and its pauses.
#[derive(Clone, Debug, PartialEq)]
struct Sweep {
    station: u8,
    up: Vector3<f64>,
    pauses: Vec<Pause>,
}

/// The home measurement in station 0's frame: the platform gauge points and their motion per
/// mm of each strut.
#[derive(Clone, Debug, PartialEq)]
struct Home {
    gauge: [Vector3<f64>; 3],
    gauge_per_mm: [[Vector3<f64>; 6]; 3],
    beams: [Beam; 3],
    /// The six struts at home.
    struts: [StrutAt; 6],
}

/// The precomputed measurement geometry of a [`PhysicalProcedure`].
#[derive(Clone, Debug, PartialEq)]
pub struct Measurements {
    r_points: Vec<[Fixed; 3]>,
    table: Vec<Fixed>,
    x_axis: Vec<Fixed>,
    origin: Fixed,
    sweeps: Vec<Sweep>,
    spindle: Vec<Fixed>,
    spindle_platform: [Fixed; 3],
    home: Home,
    home_repeats: usize,
    fixture_mm: f64,
    offset_mm: f64,
    fixture_offset_mm: f64,
}

impl Measurements {
    /// Precomputes the geometry of `data`, after checking that every list fits the
    /// calibration input and every station named exists.
    ///
    /// # Errors
    /// [`ProcedureError::Capacity`] for a list longer than the calibration input holds, or
    /// no station at all, or a sweep naming a station that is not there.
    pub fn new(data: &PhysicalProcedure) -> Result<Self, ProcedureError> {
        check_capacities(data)?;
        let stations: Vec<Station> = data.stations.iter().map(Station::new).collect();
        let axes = JointAxes::of(&data.truth);
        let sweeps = data
            .sweeps
            .iter()
            .enumerate()
            .map(|(strut, samples)| {
                let station = &stations[data.sweep_station[strut]];
                Sweep {
                    station: data.sweep_station[strut] as u8,
                    up: station.rotate(&Vector3::z()),
                    pauses: samples.iter().map(|s| pause(data, &axes, station, strut, s)).collect(),
                }
            })
            .collect();
        let home_gauge = data.truth.platform_gauge_s.map(|g| data.home.transform_point(&g));
        Ok(Self {
            r_points: (0..stations.len()).map(|s| data.r_points_m.map(|p| Fixed::new(&stations, s, &p))).collect(),
            table: data.table_m.iter().map(|p| Fixed::new(&stations, 0, p)).collect(),
            x_axis: data.x_axis_m.iter().map(|p| Fixed::new(&stations, 0, p)).collect(),
            origin: Fixed::new(&stations, 0, &data.origin_m),
            sweeps,
            spindle: data.spindle_s.iter().map(|p| Fixed::new(&stations, 0, &data.home.transform_point(p))).collect(),
            spindle_platform: home_gauge.map(|g| Fixed::new(&stations, 0, &g)),
            home: home(data, &axes, &stations[0]),
            home_repeats: data.home_repeats,
            fixture_mm: data.gauge_fixture_mm,
            offset_mm: data.strut_gauge_offset_mm,
            fixture_offset_mm: data.fixture_offset_mm,
        })
    }

    /// Seconds from the start of the sweeps to the last home repeat's end on the measurement
    /// clock: where the acceptance tests' clock starts ([`Clock::Tests`]).
    #[must_use]
    pub fn duration_s(&self) -> f64 {
        let poses = self.sweeps.iter().map(|s| s.pauses.len()).max().unwrap_or(0);
        let per_repeat = time::default_seconds(time::HOME_REPEAT_MOVES, time::HOME_REPEAT_POINTS);
        self.home_start_s(poses) + self.home_repeats as f64 * per_repeat
    }

    /// When the home repeats start: after the sweeps of `poses` poses and the spindle.
    fn home_start_s(&self, poses: usize) -> f64 {
        sweep_clock_s(6, 0, poses) + time::default_seconds(0, self.spindle.len() + 3)
    }

    /// Every strut state the calibration's readings are taken at (the sweeps' swept struts
    /// and the six at home), for checking them against the working cone.
    pub fn strut_states(&self) -> impl Iterator<Item = &StrutAt> {
        self.sweeps.iter().flat_map(|s| s.pauses.iter().map(|p| &p.at)).chain(&self.home.struts)
    }

    /// Fills `input` with one set of readings, the errors drawn from `draw` in a fixed order:
    /// the frames, the sweeps, the spindle, the home repeats, each step announced to `draw`
    /// ([`Draw::phase`]) before its readings.
    pub fn fill(&self, input: &mut DefaultCalibrationInput<f64>, draw: &mut impl Draw) {
        let scales = Scales::of(draw);
        self.fill_frames(input, &scales, draw);
        let poses = self.sweeps.iter().map(|s| s.pauses.len()).max().unwrap_or(0);
        self.fill_sweeps(input, &scales, poses, draw);
        self.fill_spindle(input, &scales, draw);
        self.fill_home(input, &scales, poses, draw);
    }

    /// Step 1: the R gauge points from every station, the worktable, the X axis, the origin.
    fn fill_frames(&self, input: &mut DefaultCalibrationInput<f64>, sc: &Scales, draw: &mut impl Draw) {
        draw.set_clock(Clock::Calibration(0.0));
        input.stations.clear();
        for (station, pts) in self.r_points.iter().enumerate() {
            draw.phase(Phase::Frame { station });
            push(&mut input.stations, pts.map(|f| f.read(sc, draw)));
        }
        draw.phase(Phase::Worktable);
        input.table_points.clear();
        for f in &self.table {
            push(&mut input.table_points, Measured { station: 0, point: f.read(sc, draw) });
        }
        input.x_axis_points.clear();
        for f in &self.x_axis {
            push(&mut input.x_axis_points, Measured { station: 0, point: f.read(sc, draw) });
        }
        input.origin = Some(Measured { station: 0, point: self.origin.read(sc, draw) });
    }

    /// Step 2: every strut's sweep (`poses` the longest sweep's, for the drift's clock).
    fn fill_sweeps(&self, input: &mut DefaultCalibrationInput<f64>, sc: &Scales, poses: usize, draw: &mut impl Draw) {
        for (strut, (sweep, out)) in self.sweeps.iter().zip(input.sweeps.iter_mut()).enumerate() {
            out.clear();
            let s = usize::from(sweep.station);
            draw.phase(Phase::Sweep { strut, station: s });
            for (k, p) in sweep.pauses.iter().enumerate() {
                let clock = sweep_clock_s(strut, k, poses);
                draw.set_clock(Clock::Calibration(clock));
                let (db, dp) = draw.sweep_halves_mm(&p.at);
                let dl = db + dp + draw.drift_mm(clock);
                let strut_m = p.strut + p.strut_per_mm * dl;
                let [g0, g1] = strut_points_in(p.base, strut_m, &sweep.up, self.fixture_mm + db, self.offset_mm);
                let strut_points =
                    [reading(s, g0, &p.strut_beams[0], sc, draw), reading(s, g1, &p.strut_beams[1], sc, draw)];
                // Loops rather than `array::from_fn`, in the same order: the compiler left its
                // closure out of line, which cost a trial 5 % (callgrind).
                let mut platform_points = [Point3::origin(); 3];
                for (k, out) in platform_points.iter_mut().enumerate() {
                    *out = reading(s, p.gauge[k] + p.gauge_per_mm[k] * dl, &p.gauge_beams[k], sc, draw);
                }
                push(out, SweepPose { station: sweep.station, strut_points, platform_points });
            }
        }
    }

    /// Step 3: the spindle circle and the platform gauge points beside it.
    fn fill_spindle(&self, input: &mut DefaultCalibrationInput<f64>, sc: &Scales, draw: &mut impl Draw) {
        draw.phase(Phase::Spindle);
        let poses = self.sweeps.iter().map(|s| s.pauses.len()).max().unwrap_or(0);
        draw.set_clock(Clock::Calibration(sweep_clock_s(6, 0, poses)));
        // Filled in place: the circle's point list is refilled, not built and moved in.
        let spindle = input.spindle.get_or_insert_with(|| SpindleCircle {
            station: 0,
            platform_points: [Point3::origin(); 3],
            gauge_points: heapless::Vec::new(),
            fixture_offset_mm: self.fixture_offset_mm,
        });
        spindle.station = 0;
        spindle.fixture_offset_mm = self.fixture_offset_mm;
        spindle.gauge_points.clear();
        for f in &self.spindle {
            push(&mut spindle.gauge_points, f.read(sc, draw));
        }
        for (out, f) in spindle.platform_points.iter_mut().zip(&self.spindle_platform) {
            *out = f.read(sc, draw);
        }
    }

    /// Step 4: the home repeats (the drift's clock runs on from the sweeps of `poses` poses
    /// and the spindle).
    fn fill_home(&self, input: &mut DefaultCalibrationInput<f64>, sc: &Scales, poses: usize, draw: &mut impl Draw) {
        draw.phase(Phase::Home);
        input.home.clear();
        let home_start = self.home_start_s(poses);
        let per_repeat = time::default_seconds(time::HOME_REPEAT_MOVES, time::HOME_REPEAT_POINTS);
        for repeat in 0..self.home_repeats {
            let clock = home_start + repeat as f64 * per_repeat;
            draw.set_clock(Clock::Calibration(clock));
            let drift = draw.drift_mm(clock);
            let mut dl = [0.0; 6];
            for (l, at) in dl.iter_mut().zip(&self.home.struts) {
                *l = draw.measured_strut_mm(at) + drift;
            }
            let mut platform_points = [Point3::origin(); 3];
            for (k, out) in platform_points.iter_mut().enumerate() {
                let moved = self.home.gauge_per_mm[k].iter().zip(&dl).fold(self.home.gauge[k], |a, (d, l)| a + d * *l);
                *out = reading(0, moved, &self.home.beams[k], sc, draw);
            }
            push(&mut input.home, HomeMeasurement { station: 0, platform_points });
        }
    }
}

/// Pushes `item` onto `list`. [`Measurements::new`] has checked every list against its
/// capacity, so the push cannot fail and nothing is dropped.
fn push<T, const N: usize>(list: &mut heapless::Vec<T, N>, item: T) {
    let pushed = list.push(item);
    debug_assert!(pushed.is_ok(), "capacity checked in Measurements::new");
}

/// The two strut gauge points: `fixture_mm` from the base joint along the strut towards the
/// platform joint, ± `offset_mm` across it (horizontally, n × z).
pub(crate) fn strut_points(
    base_m: Point3<f64>,
    joint_m: Point3<f64>,
    fixture_mm: f64,
    offset_mm: f64,
) -> [Point3<f64>; 2] {
    let n = (joint_m - base_m).normalize();
    let across = n.cross(&Vector3::z()).normalize() * offset_mm;
    let along = base_m + n * fixture_mm;
    [along + across, along - across]
}

/// [`strut_points`] in a station's frame: from the base joint at `base` along `strut` (base
/// joint to platform joint), across it horizontally (`up` M's vertical in that frame). A
/// rotation keeps lengths and cross products, so these are the points of [`strut_points`]
/// rotated into the frame.
#[inline(always)] // the trials' hot loop
fn strut_points_in(
    base: Vector3<f64>,
    strut: Vector3<f64>,
    up: &Vector3<f64>,
    fixture_mm: f64,
    offset_mm: f64,
) -> [Vector3<f64>; 2] {
    let n = strut.normalize();
    let across = n.cross(up).normalize() * offset_mm;
    let along = base + n * fixture_mm;
    [along + across, along - across]
}

mod build;
use build::{check_capacities, home, pause};

#[cfg(test)]
mod effect_tests;
