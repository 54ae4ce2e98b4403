//! The measurement geometry of the perfect dataset, precomputed once so that each Monte Carlo
//! trial only adds errors: every reading's tracker-frame position and beam, and, for points
//! the machine's strut errors move, their displacement per millimetre of strut length.

use hexcal_core::calibration::{
    DEFAULT_CAPACITY, DefaultCalibrationInput, HomeMeasurement, MAX_STATIONS, Measured, SpindleCircle, SweepPose,
};
use nalgebra::{Isometry3, Matrix3, Point3, Vector3};

use crate::procedure::budget::{Beam, Draw, Phase};
use crate::procedure::physical::{PhysicalProcedure, ProcedureError};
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
        Point3::from(scales.apply(self.station, self.meas) + draw.tracker(&self.beam))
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
}

/// The home measurement: the platform gauge points and their motion per mm of each strut.
#[derive(Clone, Debug, PartialEq)]
struct Home {
    gauge: [Point3<f64>; 3],
    gauge_per_mm: [[Vector3<f64>; 6]; 3],
    beams: [Beam; 3],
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
        Point3::from(scales.apply(station, self.stations[station].to_meas(p_m)) + draw.tracker(beam))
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
                let db = draw.base_half_mm();
                let dl = db + draw.platform_half_mm() + draw.drift_mm(sweep_clock_s(strut, k, poses));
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
        let spindle_s = time::default_seconds(0, self.spindle.len() + 3);
        let home_start = sweep_clock_s(6, 0, poses) + spindle_s;
        let per_repeat = time::default_seconds(time::HOME_REPEAT_MOVES, time::HOME_REPEAT_POINTS);
        for repeat in 0..self.home_repeats {
            let drift = draw.drift_mm(home_start + repeat as f64 * per_repeat);
            let mut dl = [0.0; 6];
            for l in &mut dl {
                *l = draw.base_half_mm() + draw.platform_half_mm() + drift;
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
mod effect_tests {
    use super::*;
    use crate::config::MachineConfig;
    use crate::procedure::dataset::PerfectDataset;
    use hexcal_core::calibration::calibrate;

    /// No random error; every strut grows at `rate` mm/s, station 1 reads `scale` long.
    struct EffectsOnly {
        rate: f64,
        scale: f64,
    }

    impl Draw for EffectsOnly {
        fn tracker(&mut self, _: &Beam) -> Vector3<f64> {
            Vector3::zeros()
        }
        fn base_half_mm(&mut self) -> f64 {
            0.0
        }
        fn platform_half_mm(&mut self) -> f64 {
            0.0
        }
        fn drift_mm(&mut self, elapsed_s: f64) -> f64 {
            self.rate * elapsed_s
        }
        fn station_scale(&mut self, station: usize) -> f64 {
            if station == 1 { self.scale } else { 0.0 }
        }
    }

    #[test]
    fn a_strut_drift_reaches_the_home_lengths_at_the_home_measurements_time() {
        let data = PerfectDataset::build(&MachineConfig::default()).unwrap();
        let rate = 0.1 / 3600.0; // 100 µm/h
        let cal = calibrate(&data.input(&mut EffectsOnly { rate, scale: 0.0 })).unwrap();
        let truth = data.procedure.truth.hexapod.initial_lengths_mm();
        // Home repeats start after 144 sweep poses of 35 s and the spindle's 15 readings,
        // 35 s apart: their mean time is 5,040 + 75 + 4.5 · 35 s.
        let mean_s = 144.0 * 35.0 + 75.0 + 4.5 * 35.0;
        let errors: Vec<f64> = cal.hexapod.initial_lengths_mm().iter().zip(truth).map(|(a, b)| a - b).collect();
        println!(
            "100 µm/h drift: L0 errors {:?} µm, drift at the home time {:.1} µm",
            errors.iter().map(|e| (e * 1e3).round()).collect::<Vec<_>>(),
            rate * mean_s * 1e3
        );
        // The home lengths see the drift; the joint fits' own biases move them too, so only
        // the sign and order of magnitude are fixed.
        assert!(errors.iter().all(|e| *e > 0.3 * rate * mean_s && *e < 3.0 * rate * mean_s), "{errors:?}");
    }

    #[test]
    fn a_scale_error_of_station_1_reaches_only_the_struts_it_measures() {
        let data = PerfectDataset::build(&MachineConfig::default()).unwrap();
        let cal = calibrate(&data.input(&mut EffectsOnly { rate: 0.0, scale: 20e-6 })).unwrap();
        let got = cal.hexapod.to_parameters();
        let want = data.procedure.truth.hexapod.to_parameters();
        let base = |i: usize| (0..3).map(|k| (got[3 * i + k] - want[3 * i + k]).abs()).fold(0.0, f64::max);
        println!(
            "20 ppm on station 1: base-joint errors {:?} µm",
            (0..6).map(|i| (base(i) * 1e3).round()).collect::<Vec<_>>()
        );
        // Struts 0–2 are swept from station 0: untouched to rounding; 3–5 from station 1.
        assert!((0..3).all(|i| base(i) < 1e-9) && (3..6).all(|i| base(i) > 1e-3));
    }
}
