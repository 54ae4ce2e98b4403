//! The measurement geometry of the perfect dataset, precomputed once so that each Monte Carlo
//! trial only adds errors: every reading's tracker-frame position and beam, and, for points
//! the machine's strut errors move, their displacement per millimetre of strut length.

use hexcal_core::calibration::{
    DEFAULT_CAPACITY, DefaultCalibrationInput, HomeMeasurement, MAX_STATIONS, Measured, SpindleCircle, SweepPose,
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
        Point3::from(scales.apply(self.station, self.meas) + draw.tracker_at(&self.beam, self.station))
    }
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

/// One sweep pause: the swept strut's joints and the platform gauge points in M, with their
/// motion per mm of the strut's length.
#[derive(Clone, Debug, PartialEq)]
struct Pause {
    base_m: Point3<f64>,
    joint_m: Point3<f64>,
    joint_per_mm: Vector3<f64>,
    gauge: [Point3<f64>; 3],
    gauge_per_mm: [Vector3<f64>; 3],
    strut_beams: [Beam; 2],
    gauge_beams: [Beam; 3],
    /// The swept strut there, for the physical model's repeatable errors.
    at: StrutAt,
}

/// The home measurement: the platform gauge points and their motion per mm of each strut.
#[derive(Clone, Debug, PartialEq)]
struct Home {
    gauge: [Point3<f64>; 3],
    gauge_per_mm: [[Vector3<f64>; 6]; 3],
    beams: [Beam; 3],
    /// The six struts at home.
    struts: [StrutAt; 6],
}

/// The precomputed measurement geometry of a [`PhysicalProcedure`].
#[derive(Clone, Debug, PartialEq)]
pub struct Measurements {
    stations: Vec<Station>,
    r_points: Vec<[Fixed; 3]>,
    table: Vec<Fixed>,
    x_axis: Vec<Fixed>,
    origin: Fixed,
    sweeps: Vec<(u8, Vec<Pause>)>,
    spindle: Vec<Fixed>,
    spindle_platform: [Fixed; 3],
    home: Home,
    home_repeats: usize,
    fixture_mm: f64,
    offset_mm: f64,
    fixture_offset_mm: f64,
}

fn point_motion(pose: &hexcal_core::Pose<f64>, p_s: &Point3<f64>, per_mm: &nalgebra::Vector6<f64>) -> Vector3<f64> {
    let rp = pose.rotation_matrix() * p_s.coords;
    Vector3::new(per_mm[0], per_mm[1], per_mm[2]) + Vector3::new(per_mm[3], per_mm[4], per_mm[5]).cross(&rp)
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
        let s0 = &stations[0];
        let hex = &data.truth.hexapod;
        let gauge_s = data.truth.platform_gauge_s;
        let axes = JointAxes::of(&data.truth);
        let sweeps = data
            .sweeps
            .iter()
            .enumerate()
            .map(|(strut, samples)| {
                let station = &stations[data.sweep_station[strut]];
                let pauses = samples
                    .iter()
                    .map(|s| {
                        let base_m = hex.base_joints_m()[strut];
                        let joint_m = s.pose.transform_point(&hex.platform_joints_s()[strut]);
                        let gauge = gauge_s.map(|g| s.pose.transform_point(&g));
                        let strut_beams =
                            strut_points(base_m, joint_m, data.gauge_fixture_mm, data.strut_gauge_offset_mm)
                                .map(|g| Beam::to(&station.to_meas(&g)));
                        Pause {
                            base_m,
                            joint_m,
                            joint_per_mm: point_motion(&s.pose, &hex.platform_joints_s()[strut], &s.pose_per_length),
                            gauge,
                            gauge_per_mm: gauge_s.map(|g| point_motion(&s.pose, &g, &s.pose_per_length)),
                            strut_beams,
                            gauge_beams: gauge.map(|g| Beam::to(&station.to_meas(&g))),
                            at: axes.at(hex, &s.pose, strut, -s.pose_per_length[2]),
                        }
                    })
                    .collect();
                (data.sweep_station[strut] as u8, pauses)
            })
            .collect();
        let home_gauge = gauge_s.map(|g| data.home.transform_point(&g));
        let home = Home {
            gauge: home_gauge,
            gauge_per_mm: gauge_s.map(|g| {
                core::array::from_fn(|i| {
                    point_motion(&data.home, &g, &data.home_pose_per_length.column(i).into_owned())
                })
            }),
            beams: home_gauge.map(|g| Beam::to(&s0.to_meas(&g))),
            struts: core::array::from_fn(|i| axes.at(hex, &data.home, i, -data.home_pose_per_length[(2, i)])),
        };
        Ok(Self {
            r_points: (0..stations.len()).map(|s| data.r_points_m.map(|p| Fixed::new(&stations, s, &p))).collect(),
            table: data.table_m.iter().map(|p| Fixed::new(&stations, 0, p)).collect(),
            x_axis: data.x_axis_m.iter().map(|p| Fixed::new(&stations, 0, p)).collect(),
            origin: Fixed::new(&stations, 0, &data.origin_m),
            sweeps,
            spindle: data.spindle_s.iter().map(|p| Fixed::new(&stations, 0, &data.home.transform_point(p))).collect(),
            spindle_platform: home_gauge.map(|g| Fixed::new(&stations, 0, &g)),
            home,
            home_repeats: data.home_repeats,
            fixture_mm: data.gauge_fixture_mm,
            offset_mm: data.strut_gauge_offset_mm,
            fixture_offset_mm: data.fixture_offset_mm,
            stations,
        })
    }

    #[inline(always)] // the trials' hot loop (see `Sampler`'s draws)
    fn read(
        &self,
        station: usize,
        p_m: &Point3<f64>,
        beam: &Beam,
        scales: &Scales,
        draw: &mut impl Draw,
    ) -> Point3<f64> {
        Point3::from(scales.apply(station, self.stations[station].to_meas(p_m)) + draw.tracker_at(beam, station))
    }

    /// Seconds from the start of the sweeps to the last home repeat's end on the measurement
    /// clock: where the acceptance tests' clock starts ([`Clock::Tests`]).
    #[must_use]
    pub fn duration_s(&self) -> f64 {
        let poses = self.sweeps.iter().map(|(_, p)| p.len()).max().unwrap_or(0);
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
        self.sweeps.iter().flat_map(|(_, p)| p.iter().map(|p| &p.at)).chain(&self.home.struts)
    }

    /// Fills `input` with one set of readings, the errors drawn from `draw` in a fixed order:
    /// the frames, the sweeps, the spindle, the home repeats, each step announced to `draw`
    /// ([`Draw::phase`]) before its readings.
    pub fn fill(&self, input: &mut DefaultCalibrationInput<f64>, draw: &mut impl Draw) {
        let scales = Scales::of(draw);
        self.fill_frames(input, &scales, draw);
        let poses = self.sweeps.iter().map(|(_, p)| p.len()).max().unwrap_or(0);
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
        for (strut, ((station, pauses), out)) in self.sweeps.iter().zip(input.sweeps.iter_mut()).enumerate() {
            out.clear();
            let s = usize::from(*station);
            draw.phase(Phase::Sweep { strut, station: s });
            for (k, p) in pauses.iter().enumerate() {
                let clock = sweep_clock_s(strut, k, poses);
                draw.set_clock(Clock::Calibration(clock));
                let (db, dp) = draw.sweep_halves_mm(&p.at);
                let dl = db + dp + draw.drift_mm(clock);
                let joint = p.joint_m + p.joint_per_mm * dl;
                let [g0, g1] = strut_points(p.base_m, joint, self.fixture_mm + db, self.offset_mm);
                let strut_points =
                    [self.read(s, &g0, &p.strut_beams[0], sc, draw), self.read(s, &g1, &p.strut_beams[1], sc, draw)];
                // Loops rather than `array::from_fn`, in the same order: the compiler left its
                // closure out of line, which cost a trial 5 % (callgrind).
                let mut platform_points = [Point3::origin(); 3];
                for (k, out) in platform_points.iter_mut().enumerate() {
                    *out = self.read(s, &(p.gauge[k] + p.gauge_per_mm[k] * dl), &p.gauge_beams[k], sc, draw);
                }
                push(out, SweepPose { station: *station, strut_points, platform_points });
            }
        }
    }

    /// Step 3: the spindle circle and the platform gauge points beside it.
    fn fill_spindle(&self, input: &mut DefaultCalibrationInput<f64>, sc: &Scales, draw: &mut impl Draw) {
        draw.phase(Phase::Spindle);
        let poses = self.sweeps.iter().map(|(_, p)| p.len()).max().unwrap_or(0);
        draw.set_clock(Clock::Calibration(sweep_clock_s(6, 0, poses)));
        let mut gauge = heapless::Vec::new();
        for f in &self.spindle {
            push(&mut gauge, f.read(sc, draw));
        }
        let platform_points = self.spindle_platform.map(|f| f.read(sc, draw));
        input.spindle = Some(SpindleCircle {
            station: 0,
            platform_points,
            gauge_points: gauge,
            fixture_offset_mm: self.fixture_offset_mm,
        });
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
                *out = self.read(0, &moved, &self.home.beams[k], sc, draw);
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

/// Every list of `data` within the calibration input's capacity, and every station named
/// present.
fn check_capacities(data: &PhysicalProcedure) -> Result<(), ProcedureError> {
    let capacity = |what: &'static str, count: usize, capacity: usize| {
        if count <= capacity { Ok(()) } else { Err(ProcedureError::Capacity { what, count, capacity }) }
    };
    capacity("tracker stations", data.stations.len(), MAX_STATIONS)?;
    if data.stations.is_empty() {
        return Err(ProcedureError::Capacity {
            what: "tracker stations (none given)",
            count: 0,
            capacity: MAX_STATIONS,
        });
    }
    if data.sweep_station.iter().any(|s| *s >= data.stations.len()) {
        return Err(ProcedureError::Capacity {
            what: "tracker stations named by plan.sweep_station",
            count: data.sweep_station.iter().max().map_or(0, |s| s + 1),
            capacity: data.stations.len(),
        });
    }
    capacity("worktable points", data.table_m.len(), DEFAULT_CAPACITY)?;
    capacity("X-axis points", data.x_axis_m.len(), DEFAULT_CAPACITY)?;
    for sweep in &data.sweeps {
        capacity("sweep poses", sweep.len(), DEFAULT_CAPACITY)?;
    }
    capacity("spindle stops", data.spindle_s.len(), DEFAULT_CAPACITY)?;
    capacity("home repeats", data.home_repeats, DEFAULT_CAPACITY)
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

#[cfg(test)]
mod effect_tests;
