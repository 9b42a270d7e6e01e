//! The `json` format: the report model (the README's "Report model") serialised with serde,
//! pretty-printed, ending in a newline; and the reader that parses it back.

use super::{Format, Report, ReportError, REPORT_FORMAT, REPORT_VERSION};

/// Renders `report` as pretty JSON followed by a newline.
pub(super) fn render(report: &Report) -> Result<Vec<u8>, ReportError> {
    let mut bytes = serde_json::to_vec_pretty(report).map_err(|e| ReportError::Encoding {
        format: Format::Json,
        problem: e.to_string(),
    })?;
    bytes.push(b'\n');
    Ok(bytes)
}

/// Parses a `json` report (what [`super::render`] writes for [`Format::Json`]).
///
/// Returns the report without images (they are not part of the JSON model). A `value` the
/// writer stored as `null` (it was NaN or infinite) reads back as `None`.
///
/// Errors: [`ReportError::Encoding`] when the bytes are not JSON of the report model, or its
/// `format` is not `"npar-report"` or its `version` is not `1`.
pub fn parse_json(bytes: &[u8]) -> Result<Report, ReportError> {
    let problem = |problem: String| ReportError::Encoding {
        format: Format::Json,
        problem,
    };
    let report: Report = serde_json::from_slice(bytes).map_err(|e| problem(e.to_string()))?;
    if report.format != REPORT_FORMAT {
        return Err(problem(format!(
            "\"format\" is \"{}\", expected \"{REPORT_FORMAT}\"",
            report.format
        )));
    }
    if report.version != REPORT_VERSION {
        return Err(problem(format!(
            "\"version\" is {}, expected {REPORT_VERSION}",
            report.version
        )));
    }
    Ok(report)
}
