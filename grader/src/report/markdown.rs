//! The `markdown` format: a GitHub-flavoured Markdown page (a CI job summary, a PR comment, a
//! file beside the diff images) with a summary, a table of checks, and for every check that
//! carries images a row `| expected | submitted | difference |` of the PNGs written beside
//! the report (GFM tables: <https://github.github.com/gfm/#tables-extension->), then one line
//! saying how their colours read (`images.rs`'s `legend_text`).

use std::fmt::Write;

use super::images::legend_text;
use super::{format_score, format_value, ArtifactKind, Report};

/// Renders `report` as Markdown, ending in a newline. Image links use the names of
/// [`ArtifactKind::file_name`], relative to the report.
pub(super) fn render(report: &Report) -> Vec<u8> {
    let mut out = String::new();
    let _ = writeln!(out, "# Report for {}\n", escape(&report.assignment));
    let _ = writeln!(out, "{}.\n", escape(&report.summary()));
    if !report.checks.is_empty() {
        out.push_str("| Status | Check | Score | Measured | Message |\n");
        out.push_str("|---|---|--:|--:|---|\n");
        for check in &report.checks {
            let value = check.value.map(format_value).unwrap_or_default();
            let _ = writeln!(
                out,
                "| {} | {} | {} / {} | {value} | {} |",
                check.status,
                code(&check.id),
                format_score(check.score),
                format_score(check.max_score),
                escape(&check.message)
            );
        }
    }
    for check in &report.checks {
        if check.images.is_none() {
            continue;
        }
        let _ = writeln!(out, "\n## {}\n", code(&check.id));
        let heads: Vec<&str> = ArtifactKind::ALL.iter().map(|k| k.label()).collect();
        let _ = writeln!(out, "| {} |", heads.join(" | "));
        out.push_str("|:-:|:-:|:-:|\n");
        let cells: Vec<String> = ArtifactKind::ALL
            .iter()
            .map(|&kind| match kind.image(check) {
                Some(_) => format!("![{}]({})", kind.label(), kind.file_name(&check.id)),
                None => "(none)".to_owned(),
            })
            .collect();
        let _ = writeln!(out, "| {} |", cells.join(" | "));
        let mut legends: Vec<String> = Vec::new();
        for kind in ArtifactKind::ALL {
            if let Some(text) = kind.image(check).and_then(|p| legend_text(p.look)) {
                legends.push(format!("{}: {text}", kind.label()));
            }
        }
        if !legends.is_empty() {
            let _ = writeln!(out, "\nColours: {}.", escape(&legends.join("; ")));
        }
    }
    out.into_bytes()
}

/// `text` safe inside a table cell and as inline text: Markdown punctuation that would start
/// emphasis, links or HTML is backslash-escaped, `|` too, and line breaks become `<br>`.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for line_or_break in text.split_inclusive('\n') {
        for c in line_or_break.trim_end_matches(['\n', '\r']).chars() {
            if matches!(
                c,
                '\\' | '`' | '*' | '_' | '<' | '>' | '[' | ']' | '|' | '#'
            ) {
                out.push('\\');
            }
            out.push(c);
        }
        if line_or_break.ends_with('\n') {
            out.push_str("<br>");
        }
    }
    out
}

/// A check id as inline code; `|` is escaped, which GFM tables require even inside code.
/// An id holding a backtick is escaped as text instead.
fn code(id: &str) -> String {
    if id.contains('`') || id.contains('\n') {
        escape(id)
    } else {
        format!("`{}`", id.replace('|', "\\|"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_table_breaking_text() {
        assert_eq!(escape("a|b"), "a\\|b");
        assert_eq!(
            escape("edge_canny.png *bold*"),
            "edge\\_canny.png \\*bold\\*"
        );
        assert_eq!(escape("one\r\ntwo\n"), "one<br>two<br>");
        assert_eq!(code("astronaut/lines.ssim"), "`astronaut/lines.ssim`");
        assert_eq!(code("a`b"), "a\\`b");
    }
}
