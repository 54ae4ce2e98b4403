//! The calibration input built from the matched points, step by step, each group complete or
//! absent.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use hexcal_core::calibration::{DefaultCalibrationInput, HomeMeasurement, Measured, SpindleCircle, SweepPose};

use super::{IntakeError, Kept, UsedPoint};
use crate::program::{Program, Role};

/// The calibration input being built from the matched points.
pub(super) struct InputBuilder<'a> {
    pub(super) path: &'a Path,
    pub(super) program: &'a Program,
    pub(super) points: &'a BTreeMap<Role, UsedPoint>,
    /// The points and groups `--exclude` removed (already noted in `left_out`).
    pub(super) excluded: &'a BTreeSet<Role>,
    pub(super) input: DefaultCalibrationInput<f64>,
    pub(super) kept: Kept,
    pub(super) left_out: Vec<String>,
}

/// Capacity errors cannot happen: the program's lists are the plan's, which validation keeps
/// within the input's capacities.
fn push<T, const N: usize>(
    path: &Path,
    list: &mut heapless::Vec<T, N>,
    item: T,
    what: &str,
) -> Result<(), IntakeError> {
    list.push(item).map_err(|_| IntakeError::TooFew {
        path: path.into(),
        step: format!("{what}: more than {N} entries"),
        found: N + 1,
        needed: N,
    })
}

impl InputBuilder<'_> {
    fn roles(&self, f: impl Fn(&Role) -> bool) -> Vec<Role> {
        self.program.points().map(|(_, p)| p.role).filter(|r| f(r)).collect()
    }

    /// The points of a group that must be complete: all of `roles`, or an error naming the
    /// missing ones. `None` when none of them was measured.
    fn group(&self, what: &str, roles: &[Role]) -> Result<Option<Vec<&UsedPoint>>, IntakeError> {
        let found: Vec<Option<&UsedPoint>> = roles.iter().map(|r| self.points.get(r)).collect();
        if found.iter().all(Option::is_none) {
            return Ok(None);
        }
        let missing: Vec<String> =
            roles.iter().zip(&found).filter(|(_, p)| p.is_none()).map(|(r, _)| r.name()).collect();
        if missing.is_empty() {
            Ok(Some(found.into_iter().flatten().collect()))
        } else {
            Err(IntakeError::Incomplete { path: self.path.into(), what: what.into(), missing })
        }
    }

    fn too_few(&self, step: &str, found: usize, needed: usize) -> Result<(), IntakeError> {
        if found >= needed {
            Ok(())
        } else {
            Err(IntakeError::TooFew { path: self.path.into(), step: step.into(), found, needed })
        }
    }

    pub(super) fn build(&mut self, fixture_offset_mm: f64) -> Result<(), IntakeError> {
        self.stations()?;
        self.step_one()?;
        self.sweeps()?;
        self.spindle(fixture_offset_mm)?;
        self.home()
    }

    fn stations(&mut self) -> Result<(), IntakeError> {
        let count = self.roles(|r| matches!(r, Role::RGauge { point: 0, .. })).len();
        for station in 0..count {
            let roles: Vec<Role> = (0..3).map(|point| Role::RGauge { station, point }).collect();
            let what = format!("station {station}'s R gauge points");
            let Some(pts) = self.group(&what, &roles)? else {
                let missing = roles.iter().map(Role::name).collect();
                return Err(IntakeError::Incomplete { path: self.path.into(), what, missing });
            };
            let r = [pts[0].point, pts[1].point, pts[2].point];
            push(self.path, &mut self.input.stations, r, "stations")?;
        }
        Ok(())
    }

    fn listed(&mut self, role: fn(usize) -> Role, count: usize) -> (Vec<Measured<f64>>, Vec<usize>) {
        let mut out = Vec::new();
        let mut kept = Vec::new();
        for i in 0..count {
            match self.points.get(&role(i)) {
                Some(p) => {
                    out.push(Measured { station: p.station as u8, point: p.point });
                    kept.push(i);
                }
                None if self.excluded.contains(&role(i)) => {}
                None => self.left_out.push(format!("{}: not measured", role(i).name())),
            }
        }
        (out, kept)
    }

    fn step_one(&mut self) -> Result<(), IntakeError> {
        let n_table = self.roles(|r| matches!(r, Role::Table(_))).len();
        let n_axis = self.roles(|r| matches!(r, Role::XAxis(_))).len();
        let (table, kept) = self.listed(Role::Table, n_table);
        self.too_few("worktable plane", table.len(), 3)?;
        for m in table {
            push(self.path, &mut self.input.table_points, m, "worktable")?;
        }
        self.kept.table = kept;
        let (axis, kept) = self.listed(Role::XAxis, n_axis);
        self.too_few("X axis", axis.len(), 2)?;
        for m in axis {
            push(self.path, &mut self.input.x_axis_points, m, "X axis")?;
        }
        self.kept.x_axis = kept;
        let origin = self.points.get(&Role::Origin).ok_or_else(|| IntakeError::Incomplete {
            path: self.path.into(),
            what: "the machine origin".into(),
            missing: vec![Role::Origin.name()],
        })?;
        self.input.origin = Some(Measured { station: origin.station as u8, point: origin.point });
        Ok(())
    }

    fn sweeps(&mut self) -> Result<(), IntakeError> {
        for strut in 0..6 {
            let poses =
                self.roles(|r| matches!(r, Role::SweepPlatform { strut: s, point: 0, .. } if *s == strut)).len();
            let mut kept = Vec::new();
            for pose in 0..poses {
                let mut roles: Vec<Role> = (0..2).map(|gauge| Role::StrutGauge { strut, pose, gauge }).collect();
                roles.extend((0..3).map(|point| Role::SweepPlatform { strut, pose, point }));
                let what = format!("sweep of strut {strut}, pose {}", pose + 1);
                match self.group(&what, &roles)? {
                    Some(p) => {
                        let sweep = SweepPose {
                            station: p[0].station as u8,
                            strut_points: [p[0].point, p[1].point],
                            platform_points: [p[2].point, p[3].point, p[4].point],
                        };
                        push(self.path, &mut self.input.sweeps[strut], sweep, "sweep")?;
                        kept.push(pose);
                    }
                    None if self.excluded.contains(&Role::SweepPlatform { strut, pose, point: 0 }) => {}
                    None => self.left_out.push(format!("{what}: not measured")),
                }
            }
            // A program without sweeps (the simultaneous identification's) needs none.
            if poses > 0 {
                self.too_few(&format!("sweep of strut {strut} (poses)"), kept.len(), 4)?;
            }
            self.kept.sweeps[strut] = kept;
        }
        Ok(())
    }

    fn spindle(&mut self, fixture_offset_mm: f64) -> Result<(), IntakeError> {
        let roles: Vec<Role> = (0..3).map(Role::SpindlePlatform).collect();
        let what = "the spindle's platform gauge points";
        let Some(pr) = self.group(what, &roles)? else {
            let missing = roles.iter().map(Role::name).collect();
            return Err(IntakeError::Incomplete { path: self.path.into(), what: what.into(), missing });
        };
        let (station, platform_points) = (pr[0].station as u8, [pr[0].point, pr[1].point, pr[2].point]);
        let n = self.roles(|r| matches!(r, Role::Spindle(_))).len();
        let (stops, kept) = self.listed(Role::Spindle, n);
        self.too_few("spindle circle", stops.len(), 3)?;
        let mut gauge_points = heapless::Vec::new();
        for m in stops {
            push(self.path, &mut gauge_points, m.point, "spindle")?;
        }
        self.input.spindle = Some(SpindleCircle { station, platform_points, gauge_points, fixture_offset_mm });
        self.kept.spindle = kept;
        Ok(())
    }

    fn home(&mut self) -> Result<(), IntakeError> {
        let repeats = self.roles(|r| matches!(r, Role::Home { point: 0, .. })).len();
        for repeat in 0..repeats {
            let roles: Vec<Role> = (0..3).map(|point| Role::Home { repeat, point }).collect();
            let what = format!("home repeat {}", repeat + 1);
            match self.group(&what, &roles)? {
                Some(p) => {
                    let h = HomeMeasurement {
                        station: p[0].station as u8,
                        platform_points: [p[0].point, p[1].point, p[2].point],
                    };
                    push(self.path, &mut self.input.home, h, "home")?;
                    self.kept.home.push(repeat);
                }
                None if self.excluded.contains(&Role::Home { repeat, point: 0 }) => {}
                None => self.left_out.push(format!("{what}: not measured")),
            }
        }
        if repeats == 0 {
            return Ok(());
        }
        self.too_few("home repeats", self.kept.home.len(), 1)
    }
}
