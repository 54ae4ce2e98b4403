//! Every fit on arbitrary points: an error, or a finite feature — never a panic, a hang or a
//! non-finite result reported as success.
#![no_main]

use hexcal_core::fit::{fit_circle, fit_concentric_spheres, fit_line, fit_plane, fit_sphere};
use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    let pts = common::points(data);
    if let Ok((s, st)) = fit_sphere(&pts) {
        assert!(s.centre.iter().all(|v| v.is_finite()) && s.radius_mm.is_finite() && st.rms_mm.is_finite());
    }
    let half = pts.len() / 2;
    if let Ok((s, _)) = fit_concentric_spheres(&[&pts[..half], &pts[half..]]) {
        assert!(s.centre.iter().all(|v| v.is_finite()) && s.radii_mm.iter().all(|r| r.is_finite()));
    }
    if let Ok((p, _)) = fit_plane(&pts) {
        assert!(p.point.iter().all(|v| v.is_finite()) && p.normal.iter().all(|v| v.is_finite()));
    }
    if let Ok((c, _)) = fit_circle(&pts) {
        assert!(c.centre.iter().all(|v| v.is_finite()) && c.radius_mm.is_finite());
    }
    if let Ok((l, _)) = fit_line(&pts) {
        assert!(l.direction.iter().all(|v| v.is_finite()));
    }
});
