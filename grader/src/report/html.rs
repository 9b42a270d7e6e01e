//! The `html` format: one self-contained HTML page (no external files, no scripts): the
//! summary, a table of every check, and a section for each check that did not pass with its
//! score, measurement and message and, for an image check, its input photo, expected,
//! submitted and difference heat-map images side by side as `data:` URLs (RFC 2397). The heat map is the one of `images.rs`.

use std::fmt::Write as _;

use super::images::render_artifacts;
use super::prairielearn::data_url;
use super::{
    format_score, validate, ArtifactKind, Format, Report, ReportError, Status, WriteOptions,
};

/// An input photo to show beside the images of its checks.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InputPhoto {
    /// The check-id prefix of the checks on this photo: the id up to its last `/`
    /// (`camera` for `camera/gray`, `a1/camera` for `a1/camera/gray`).
    pub key: String,
    /// The photo's PNG file, as read.
    pub png: Vec<u8>,
}

/// `report` as one HTML page, showing each photo of `inputs` beside the images of the checks
/// on it ([`InputPhoto::key`]). Validated like [`super::render`] (finite scores, −0 as 0,
/// hidden checks' details withheld unless `opts.show_hidden`); byte-identical for equal input.
pub fn render_html(
    report: &Report,
    inputs: &[InputPhoto],
    opts: &WriteOptions,
) -> Result<Vec<u8>, ReportError> {
    validate(report, Format::Html)?;
    let mut model = report.clone();
    model.clear_negative_zeros();
    if !opts.show_hidden {
        model.withhold_hidden();
    }
    render(&model, inputs)
}

/// The page, for a validated report.
pub(super) fn render(report: &Report, inputs: &[InputPhoto]) -> Result<Vec<u8>, ReportError> {
    let mut pngs = render_artifacts(report)?;
    let mut page = String::new();
    let title = format!("npar-grade {}", report.assignment);
    let _ = write!(
        page,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>{}</h1>\n\
         <p class=\"summary\">{}</p>\n",
        escape(&title),
        escape(&title),
        escape(&report.summary())
    );
    page.push_str(
        "<table>\n<tr><th>status</th><th>check</th><th>points</th><th>message</th></tr>\n",
    );
    for check in &report.checks {
        let id = match check.status {
            Status::Passed => escape(&check.id),
            _ => format!(
                "<a href=\"#{}\">{}</a>",
                escape(&anchor(&check.id)),
                escape(&check.id)
            ),
        };
        let _ = writeln!(
            page,
            "<tr class=\"{status}\"><td>{status}</td><td>{id}</td><td>{} / {}</td><td>{}</td></tr>",
            format_score(check.score),
            format_score(check.max_score),
            escape(&check.message),
            status = check.status,
        );
    }
    page.push_str("</table>\n");
    for check in report.checks.iter().filter(|c| c.status != Status::Passed) {
        let mut figures = Vec::new();
        let key = check.id.rsplit_once('/').map_or("", |(k, _)| k);
        if let Some(photo) = inputs.iter().find(|p| p.key == key) {
            figures.push(("input".to_string(), data_url(&photo.png)));
        }
        let mut has_images = false;
        for kind in ArtifactKind::ALL {
            let name = kind.file_name(&check.id);
            if let Some(at) = pngs.iter().position(|(n, _)| *n == name) {
                let (_, png) = pngs.swap_remove(at);
                figures.push((kind.label().to_string(), data_url(&png)));
                has_images = true;
            }
        }
        let _ = write!(
            page,
            "<section id=\"{}\" class=\"{}\">\n<h2>{} <span>{}: {} / {} points</span></h2>\n",
            escape(&anchor(&check.id)),
            check.status,
            escape(&check.name),
            check.status,
            format_score(check.score),
            format_score(check.max_score)
        );
        if let Some(measurement) = check.measurement() {
            let _ = writeln!(page, "<p>{}</p>", escape(&measurement));
        }
        if !check.message.is_empty() {
            let _ = writeln!(page, "<pre>{}</pre>", escape(&check.message));
        }
        if has_images {
            page.push_str("<div class=\"images\">\n");
            for (label, url) in &figures {
                let _ = writeln!(
                    page,
                    "<figure><img src=\"{url}\" alt=\"{label} ({id})\"><figcaption>{label}</figcaption></figure>",
                    label = escape(label),
                    id = escape(&check.id)
                );
            }
            page.push_str("</div>\n");
        }
        page.push_str("</section>\n");
    }
    if report
        .checks
        .iter()
        .any(|c| c.status != Status::Passed && c.images.is_some())
    {
        page.push_str(
            "<p class=\"legend\">Difference heat map: dark blue where the images agree, \
             red, orange and yellow where they differ more and more.</p>\n",
        );
    }
    page.push_str("</body>\n</html>\n");
    Ok(page.into_bytes())
}

/// An HTML id for a check: the safe file stem of its id.
fn anchor(id: &str) -> String {
    super::safe_file_stem(id)
}

/// Text with `& < > " '` escaped for HTML element content and quoted attributes.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

const STYLE: &str = "body{font-family:system-ui,sans-serif;margin:2em;max-width:72em}\
table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:.2em .5em;text-align:left}\
tr.passed td:first-child{color:#060}tr.partial td:first-child{color:#a60}\
tr.failed td:first-child,tr.error td:first-child{color:#b00}\
section{border-top:1px solid #ccc;margin-top:1.5em}h2 span{font-weight:normal;font-size:.8em}\
pre{white-space:pre-wrap}.images{display:flex;flex-wrap:wrap;gap:1em}\
figure{margin:0}img{width:256px;image-rendering:pixelated;border:1px solid #ccc}";

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::prairielearn::sample;
    use base64::Engine;

    /// Every `src="..."` of the page.
    fn sources(page: &str) -> Vec<&str> {
        page.split("src=\"")
            .skip(1)
            .filter_map(|rest| rest.split('"').next())
            .collect()
    }

    #[test]
    fn page_is_self_contained_and_every_image_decodes() {
        let input = InputPhoto {
            key: "camera".to_string(),
            png: {
                let mut png = Vec::new();
                image::GrayImage::from_pixel(3, 2, image::Luma([9]))
                    .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
                    .unwrap();
                png
            },
        };
        let page =
            String::from_utf8(render_html(&sample(), &[input], &WriteOptions::default()).unwrap())
                .unwrap();
        assert!(page.starts_with("<!DOCTYPE html>"));
        assert!(page.ends_with("</html>\n"));
        assert!(!page.contains("<script"));
        // Messages are escaped, never markup.
        assert!(page.contains("message of camera/edges &lt;b&gt;"));
        assert!(!page.contains("<b>"));
        // Input, expected, submitted, difference of the one image check.
        let srcs = sources(&page);
        assert_eq!(srcs.len(), 4, "{srcs:?}");
        let sizes: Vec<(u32, u32)> = srcs
            .iter()
            .map(|src| {
                let b64 = src
                    .strip_prefix("data:image/png;base64,")
                    .expect("data URL");
                let png = base64::engine::general_purpose::STANDARD
                    .decode(b64)
                    .unwrap();
                let img = image::load_from_memory(&png).unwrap();
                (img.width(), img.height())
            })
            .collect();
        assert_eq!(sizes, [(3, 2), (2, 2), (2, 2), (2, 2)]);
        for label in ["input", "expected", "submitted", "difference"] {
            assert!(
                page.contains(&format!("<figcaption>{label}</figcaption>")),
                "{label}"
            );
        }
        assert_eq!(page.matches("<section").count(), 2);
    }

    #[test]
    fn escapes_markup() {
        assert_eq!(
            escape(r#"<a href="x">&'</a>"#),
            "&lt;a href=&quot;x&quot;&gt;&amp;&#39;&lt;/a&gt;"
        );
    }
}
