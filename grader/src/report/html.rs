//! The `html` format: one self-contained HTML page (no external files, no scripts): the
//! summary, a table of every check, and a section for each check that did not pass with its
//! score, measurement and message and, for a check with pictures, its input photo and its
//! expected, submitted and difference pictures side by side as `data:` URLs (RFC 2397), with
//! the legend of their colours right beside them (a colour bar with its end values, the
//! orientation wheel, or the ink colours). The colours are those of `images.rs`; the same
//! figures go into Gradescope's `html` output ([`figures`]). The page stays under
//! [`SIZE_BUDGET`] while it carries pictures ([`fit_pictures`]).

use std::fmt::Write as _;

use super::images::{
    colour_bar_png, fit_pictures, render_artifacts, wheel_png, INK_EXTRA, INK_MISSING,
};
use super::prairielearn::data_url;
use super::{
    format_score, format_value, validate, ArtifactKind, CheckResult, Format, Look, Picture, Report,
    ReportError, Status, WriteOptions,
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

/// The most bytes a page holds while it carries pictures: 4 MiB (an A1 report with 22 failed
/// checks on 2 photos was 9.4 MB), so it opens quickly and can be mailed or uploaded; the text
/// alone may exceed it.
pub const SIZE_BUDGET: usize = 4 << 20;

/// The page, for a validated report, at most [`SIZE_BUDGET`] bytes while pictures can be
/// shrunk or left out ([`fit_pictures`]; the summary says which).
pub(super) fn render(report: &Report, inputs: &[InputPhoto]) -> Result<Vec<u8>, ReportError> {
    fit_pictures(
        report,
        SIZE_BUDGET,
        "4 MiB",
        "`npar-grade --format json --out DIR/report.json` writes every picture beside the report.",
        &|model, note| render_page(model, inputs, note),
    )
}

/// The page for `report` as it is, with `note` after the summary.
fn render_page(
    report: &Report,
    inputs: &[InputPhoto],
    note: Option<String>,
) -> Result<Vec<u8>, ReportError> {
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
        escape(&format!(
            "{}.{}",
            report.summary(),
            note.unwrap_or_default()
        ))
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
        let key = check.id.rsplit_once('/').map_or("", |(k, _)| k);
        let photo = inputs
            .iter()
            .find(|p| p.key == key)
            .map(|p| p.png.as_slice());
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
        page.push_str(&figures(check, &mut pngs, photo));
        page.push_str("</section>\n");
    }
    page.push_str("</body>\n</html>\n");
    Ok(page.into_bytes())
}

/// The pictures of `check` as one row of HTML figures (empty when it has none): the input
/// photo (when given), then each picture whose PNG is in `pngs` (taken out of it, named by
/// [`ArtifactKind::file_name`]), then the legend of their colours. Inline styles only, so
/// the row survives pages that keep no `<style>` (Gradescope's).
pub(super) fn figures(
    check: &CheckResult,
    pngs: &mut Vec<(String, Vec<u8>)>,
    photo: Option<&[u8]>,
) -> String {
    let mut shown: Vec<(String, String)> = Vec::new();
    let mut looks: Vec<(&'static str, &Picture)> = Vec::new();
    for kind in ArtifactKind::ALL {
        let name = kind.file_name(&check.id);
        if let Some(at) = pngs.iter().position(|(n, _)| *n == name) {
            let (_, png) = pngs.swap_remove(at);
            shown.push((kind.label().to_string(), data_url(&png)));
            if let Some(picture) = kind.image(check) {
                looks.push((kind.label(), picture));
            }
        }
    }
    if shown.is_empty() {
        return String::new();
    }
    let mut out = String::from(
        "<div class=\"images\" style=\"display:flex;flex-wrap:wrap;gap:1em;align-items:flex-start\">\n",
    );
    if let Some(png) = photo {
        shown.insert(0, ("input".to_string(), data_url(png)));
    }
    for (label, url) in &shown {
        let _ = writeln!(
            out,
            "<figure style=\"margin:0\"><img src=\"{url}\" alt=\"{label} ({id})\" style=\"width:220px;image-rendering:pixelated;border:1px solid #ccc\"><figcaption>{label}</figcaption></figure>",
            label = escape(label),
            id = escape(&check.id)
        );
    }
    out.push_str(&legend(&looks));
    out.push_str("</div>\n");
    out
}

/// The legend of the colours of `pictures` (label, picture), one entry per distinct look, as
/// a figure to stand beside them; empty when every picture is plain gray or colour.
fn legend(pictures: &[(&str, &Picture)]) -> String {
    let mut entries: Vec<String> = Vec::new();
    let mut seen: Vec<Look> = Vec::new();
    for (_, picture) in pictures {
        if seen.contains(&picture.look) {
            continue;
        }
        seen.push(picture.look);
        let users: Vec<&str> = pictures
            .iter()
            .filter(|(_, p)| p.look == picture.look)
            .map(|(l, _)| *l)
            .collect();
        let users = escape(&users.join(" and "));
        let bar = |png: Option<Vec<u8>>, top: &str, bottom: &str, what: &str| -> String {
            let Some(png) = png else {
                return String::new();
            };
            format!(
                "<div class=\"bar\" style=\"display:flex;gap:.4em;align-items:stretch\"><img src=\"{}\" alt=\"colour bar of the {users}\" style=\"width:14px;height:128px;border:1px solid #ccc\"><div style=\"display:flex;flex-direction:column;justify-content:space-between;height:128px\"><span>{}</span><span>{}</span></div></div><p style=\"margin:.2em 0\">{users}: {}</p>",
                data_url(&png),
                escape(top),
                escape(bottom),
                escape(what)
            )
        };
        let swatch = |[r, g, b]: [u8; 3], text: &str| {
            format!(
                "<li><span style=\"display:inline-block;width:1em;height:1em;border:1px solid #999;background:rgb({r},{g},{b})\"></span> {}</li>",
                escape(text)
            )
        };
        let entry = match picture.look {
            Look::Gray | Look::Rgb => continue,
            Look::Similarity => bar(
                colour_bar_png(picture.look),
                "differ",
                "agree",
                "similarity, dark where the images agree",
            ),
            Look::Scalar { lo, hi } => {
                let range = crate::checks::finite_range(
                    pictures
                        .iter()
                        .filter(|(l, p)| p.look == picture.look && *l == "submitted")
                        .flat_map(|(_, p)| p.values.iter()),
                );
                let yours = range
                    .map(|(a, b)| {
                        format!(
                            "; your values run from {} to {}{}",
                            format_value(a),
                            format_value(b),
                            if a < lo || b > hi {
                                ", drawn at the scale's ends outside it"
                            } else {
                                ""
                            }
                        )
                    })
                    .unwrap_or_default();
                bar(
                    colour_bar_png(picture.look),
                    &format_value(hi),
                    &format_value(lo),
                    &format!("values on one scale, the expected range{yours}; gray: not a number, or not compared"),
                )
            }
            Look::Error { hi } => bar(
                colour_bar_png(picture.look),
                &format_value(hi),
                "0",
                "the size of the difference, black where there is none",
            ),
            Look::Orientation => format!(
                "<img src=\"{}\" alt=\"orientation wheel\" style=\"width:65px;height:65px\"><p style=\"margin:.2em 0\">{users}: colour = tangent direction (x right, y down; a tangent and its opposite share a colour), dark = short, black = zero</p>",
                data_url(&wheel_png())
            ),
            Look::Strokes => format!(
                "<ul style=\"list-style:none;padding:0;margin:0\">{}{}</ul><p style=\"margin:.2em 0\">{users}: the photo in light gray</p>",
                swatch(INK_EXTRA, "your strokes the check blames (or their part past the edge)"),
                swatch(INK_MISSING, "what the check expected there"),
            ),
            Look::Ink => {
                format!(
                    "<ul style=\"list-style:none;padding:0;margin:0\">{}{}{}{}</ul><p style=\"margin:.2em 0\">{users}</p>",
                    swatch(INK_MISSING, "missing: expected ink you do not have"),
                    swatch(INK_EXTRA, "extra: ink that is not expected"),
                    swatch([64, 64, 64], "ink in both"),
                    swatch([255, 255, 255], "ink in neither"),
                )
            }
        };
        entries.push(entry);
    }
    if entries.is_empty() {
        return String::new();
    }
    format!(
        "<figure class=\"legend\" style=\"margin:0;max-width:14em\">{}<figcaption>legend</figcaption></figure>\n",
        entries.join("")
    )
}

/// An HTML id for a check: the safe file stem of its id.
fn anchor(id: &str) -> String {
    super::safe_file_stem(id)
}

/// Text with `& < > " '` escaped for HTML element content and quoted attributes.
pub(super) fn escape(text: &str) -> String {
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

/// The page's style. Alignment and line breaking are `!important`: in Jupyter the page is
/// shown inside the notebook, whose own rules are more specific than the page's
/// (`.jp-RenderedHTMLCommon td, th {text-align: right}`, `word-break: break-all` on
/// outputs); without it the table is right-aligned and messages break mid-word there.
const STYLE: &str = "body{font-family:system-ui,sans-serif;margin:2em;max-width:80em}\
table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:.2em .5em;\
text-align:left!important;vertical-align:top;word-break:normal!important;overflow-wrap:break-word}\
tr.passed td:first-child{color:#060}tr.partial td:first-child{color:#a60}\
tr.failed td:first-child,tr.error td:first-child{color:#b00}\
section{border-top:1px solid #ccc;margin-top:1.5em}h2 span{font-weight:normal;font-size:.8em}\
pre{white-space:pre-wrap!important;word-break:normal!important;overflow-wrap:break-word}";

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
        // Input, expected, submitted, difference of the one image check, and the colour bar
        // of its similarity map.
        let srcs = sources(&page);
        assert_eq!(srcs.len(), 5, "{srcs:?}");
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
        assert_eq!(sizes, [(3, 2), (2, 2), (2, 2), (2, 2), (14, 128)]);
        for label in ["input", "expected", "submitted", "difference"] {
            assert!(
                page.contains(&format!("<figcaption>{label}</figcaption>")),
                "{label}"
            );
        }
        assert_eq!(page.matches("<section").count(), 2);
        // The legend stands in the row of the images, not at the bottom of the page.
        let row = page.split("<div class=\"images\"").nth(1).unwrap();
        let row = row.split("</div>\n</section>").next().unwrap();
        assert!(row.contains("<figure class=\"legend\""), "{row}");
        assert!(
            row.contains("<span>differ</span><span>agree</span>"),
            "{row}"
        );
    }

    #[test]
    fn the_legend_names_the_scale_the_ink_colours_and_the_wheel() {
        use crate::report::{CheckImages, Picture};
        let mut report = sample();
        let scalar = Look::Scalar { lo: -1.5, hi: 3.0 };
        let p = |look, values: Vec<f64>| Picture {
            width: 2,
            height: 1,
            look,
            values,
        };
        report.checks[1].images = Some(Box::new(CheckImages {
            expected: Some(p(scalar, vec![-1.5, 3.0])),
            submitted: Some(p(scalar, vec![0.25, 7.0])),
            difference: Some(p(Look::Ink, vec![1.0, 0.0, 0.0, 1.0])),
        }));
        report.checks[2].images = Some(Box::new(CheckImages {
            submitted: Some(p(Look::Orientation, vec![1.0, 0.0, 0.0, 1.0])),
            ..CheckImages::default()
        }));
        let page = String::from_utf8(render_html(&report, &[], &WriteOptions::default()).unwrap())
            .unwrap();
        assert!(page.contains("<span>3</span><span>-1.5</span>"), "{page}");
        assert!(page.contains("your values run from 0.25 to 7"));
        assert!(page.contains("background:rgb(0,114,178)\"></span> missing"));
        assert!(page.contains("background:rgb(213,94,0)\"></span> extra"));
        assert!(page.contains("alt=\"orientation wheel\""));
        // No legend paragraph at the bottom of the page any more.
        assert!(!page.contains("class=\"legend\">Difference heat map"));
    }

    #[test]
    fn escapes_markup() {
        assert_eq!(
            escape(r#"<a href="x">&'</a>"#),
            "&lt;a href=&quot;x&quot;&gt;&amp;&#39;&lt;/a&gt;"
        );
    }

    #[test]
    fn a_page_with_many_pictures_stays_under_the_cap_keeping_the_costliest_checks_pictures() {
        use crate::report::CheckImages;
        let mut report = sample();
        let template = report.checks[1].clone();
        let mut state = 12345u64;
        let mut noise = |side: usize| crate::report::prairielearn::noise_image(side, &mut state);
        // 40 checks × 3 pictures of 256² noise (about 14 MB of data URLs); check i lost i + 1
        // of its 50 points.
        report.checks = (0..40)
            .map(|i| {
                let mut c = template.clone();
                c.id = format!("photo/check{i}");
                c.max_score = 50.0;
                c.score = 49.0 - i as f64;
                c.images = Some(Box::new(CheckImages {
                    expected: Some(noise(256).into()),
                    submitted: Some(noise(256).into()),
                    difference: Some(noise(256).into()),
                }));
                c
            })
            .collect();
        let report = Report::new("a1", report.checks);
        let page = String::from_utf8(render(&report, &[]).unwrap()).unwrap();
        assert!(page.len() <= SIZE_BUDGET, "{}", page.len());
        let kept: Vec<usize> = (0..40)
            .filter(|i| page.contains(&format!("alt=\"expected (photo/check{i})\"")))
            .collect();
        assert!(!kept.is_empty() && kept.len() < 40, "{kept:?}");
        // The checks that lost most keep theirs: the last ones.
        assert_eq!(kept, ((40 - kept.len())..40).collect::<Vec<_>>());
        assert!(
            page.contains(&format!(
                "The pictures of the {} checks that lost the fewest points are left out to keep this result under 4 MiB.",
                40 - kept.len()
            )),
            "the summary says so"
        );
        // Every check is still in the table.
        assert_eq!(page.matches("<tr class=\"partial\">").count(), 40);
        // With the input photo beside each check's pictures (a quarter more per check): still
        // the costliest checks keep theirs, not none.
        let mut png = Vec::new();
        image::GrayImage::from_fn(256, 256, |x, y| {
            image::Luma([((x * 7919 + y * 104729) % 251) as u8])
        })
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
        let photo = InputPhoto {
            key: "photo".to_string(),
            png,
        };
        let page = String::from_utf8(render(&report, &[photo]).unwrap()).unwrap();
        assert!(page.len() <= SIZE_BUDGET, "{}", page.len());
        let with_photo: Vec<usize> = (0..40)
            .filter(|i| page.contains(&format!("alt=\"expected (photo/check{i})\"")))
            .collect();
        assert!(!with_photo.is_empty(), "every check lost its pictures");
        assert_eq!(
            with_photo,
            ((40 - with_photo.len())..40).collect::<Vec<_>>()
        );
    }
}
