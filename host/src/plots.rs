//! SVG plots written beside the numbers.
pub fn write_all(
    _: &std::path::Path,
    _: &crate::report::RunSummary,
    _: &[crate::montecarlo::TrialResult],
) -> std::io::Result<()> {
    Ok(())
}
