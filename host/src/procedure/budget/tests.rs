//! The budget's sampling: bounds, variances and the sources' switches.
use super::*;
use crate::config::Budget;

#[test]
fn paper_tables_come_out_as_printed() {
    let b = Budget::default();
    assert_eq!(format!("{:.3}", rss_mm(&b.base_half)), "0.016");
    assert_eq!(format!("{:.3}", rss_mm(&b.platform_half)), "0.015");
    // sqrt(0.013² + 0.003² + 0.007² + 0.005² + 0.001²) = sqrt(253e-6)
    assert!((rss_mm(&b.base_half) - 253e-6_f64.sqrt()).abs() < 1e-15);
    assert!((rss_mm(&b.platform_half) - 227e-6_f64.sqrt()).abs() < 1e-15);
    let text = render(&b);
    assert!(text.contains("RSS                               0.016"), "{text}");
    assert!(text.contains("RSS                               0.015"), "{text}");
}

#[test]
fn whole_strut_draws_have_the_budgets_variance() {
    let b = Budget::default();
    let model = ErrorModel::new(&b, Sources::All);
    let mut rng = rand_pcg::Pcg64::new(7, 7);
    let bound: f64 = b.base_half.iter().chain(&b.platform_half).map(|c| c.bound_mm).sum();
    let draws: Vec<f64> = (0..200_000).map(|_| model.strut_mm(&mut rng)).collect();
    assert!(draws.iter().all(|d| d.abs() <= bound));
    let (mean, std) = crate::propagation::stats::mean_std(&draws);
    // Σ b²/3 over both halves: (253 + 227)e-6 / 3 mm².
    let expected = (480e-6_f64 / 3.0).sqrt();
    assert!(mean.abs() < 1e-4, "{mean}");
    assert!((std / expected - 1.0).abs() < 0.01, "{std} vs {expected}");
    assert_eq!(ErrorModel::new(&b, Sources::InstrumentOnly).strut_mm(&mut rng), 0.0);
}

#[test]
fn samples_stay_within_bounds_and_sources_switch() {
    let b = Budget::default();
    let mut rng = rand_pcg::Pcg64::new(1, 1);
    let all = ErrorModel::new(&b, Sources::All);
    let total: f64 = b.base_half.iter().map(|c| c.bound_mm).sum();
    for _ in 0..1000 {
        assert!(all.base_half_mm(&mut rng).abs() <= total);
    }
    let inst = ErrorModel::new(&b, Sources::InstrumentOnly);
    assert_eq!(inst.base_half_mm(&mut rng), 0.0);
    let p = Vector3::new(2000.0, 500.0, 300.0);
    assert_ne!(Sampler { model: &inst, rng: &mut rng }.tracker(&Beam::to(&p)), Vector3::zeros());
    let mach = ErrorModel::new(&b, Sources::MachineOnly);
    assert_eq!(Sampler { model: &mach, rng: &mut rng }.tracker(&Beam::to(&p)), Vector3::zeros());
    let one = ErrorModel::new(&b, Sources::BaseComponent(0));
    for _ in 0..100 {
        assert!(one.base_half_mm(&mut rng).abs() <= 0.013);
        assert_eq!(one.platform_half_mm(&mut rng), 0.0);
    }
}
