//! The report of a written calibration (docs/REPORT.md): the calibration's section, the
//! Monte Carlo around the measured machine, the certificate page when one is given, and with
//! `--method both` the two methods side by side; delivered all or nothing.

use super::{CalibrateError, CalibrateRequest, Written};
use crate::config::MachineConfig;
use crate::config::certificate::Certificate;
use crate::operations::Progress;
use crate::operations::calibrate::certificate::CertificateInputs;
use crate::output::html::agreement::MethodsCompared;
use crate::output::html::certificate::{CertificatePage, largest_correlations};

/// Correlations the certificate page lists.
const CERTIFICATE_CORRELATIONS: usize = 5;

/// Warns of the fields ISO/IEC 17025 §7.8 requires that `certificate` lacks.
fn warn_missing(certificate: &Certificate, progress: &dyn Progress) {
    let missing = certificate.missing(&certificate.environment);
    if !missing.is_empty() {
        progress.warn(&format!(
            "warning: the certificate lacks {} field(s) ISO/IEC 17025 §7.8 requires (listed on its page): {}",
            missing.len(),
            missing.join(", ")
        ));
    }
}

/// Writes the report of the calibration `written` (of the machine file `config`) where the
/// request asks for it, opening with `certificate`'s page when one is given and showing
/// `methods` when both methods ran. All or nothing: a PDF that cannot be printed leaves no
/// report (of a calibration that is then removed), and an earlier file at `--report` as it
/// was.
///
/// # Errors
/// [`CalibrateError::Report`], [`CalibrateError::Output`] for the correlations of the
/// certificate page, [`CalibrateError::Usage`] for a verification of another prediction.
pub(super) fn deliver(
    request: &CalibrateRequest,
    config: &MachineConfig,
    written: &Written,
    certificate: Option<&CertificateInputs>,
    methods: Option<&MethodsCompared<'_>>,
    progress: &dyn Progress,
) -> Result<(), CalibrateError> {
    let plots = request.out.join("montecarlo");
    let summary = written.summary.as_ref();
    let correlations = match summary {
        Some(_) if certificate.is_some() => {
            largest_correlations(&plots.join("correlation.csv"), CERTIFICATE_CORRELATIONS)?
        }
        _ => Vec::new(),
    };
    if let Some(inputs) = certificate {
        warn_missing(&inputs.certificate, progress);
        for expired in inputs.certificate.expired() {
            progress.warn(&format!("warning: {expired} (stated on the certificate page)"));
        }
        if let (Some(v), Some(s)) = (&inputs.verification, summary) {
            crate::operations::calibrate::certificate::check_prediction(v, s)?;
        }
    }
    let page = certificate.map(|inputs| CertificatePage {
        certificate: &inputs.certificate,
        environment: &inputs.certificate.environment,
        from: &inputs.from,
        verification: inputs.verification.as_ref().zip(inputs.verification_file.as_deref()),
        calibration: &written.result,
        summary,
        correlations: &correlations,
        machine_name: &config.name,
    });
    let report = crate::output::html::Report {
        certificate: page.as_ref(),
        config: &written.measured,
        summary,
        calibration: Some(&written.result),
        plots_dir: Some(&plots),
        command: &written.result.command,
        verification: None,
        methods,
    };
    for line in crate::output::html::staged::deliver_all_or_nothing(&request.report, &report)? {
        progress.note(&line);
    }
    Ok(())
}
