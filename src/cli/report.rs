//! The report `softvision reproduce` writes: `report.md` beside its figures, and a self-contained
//! `report.html` with every figure embedded, from one list of sections.
//!
//! A section is one of the paper's results: what the paper claims (quoted, with its numbers),
//! our table in Markdown with the paper's figures in their own column, the figures, and one line
//! per difference saying why. The Markdown is the source; the HTML is rendered from it with
//! pulldown-cmark, image links replaced by `data:` URIs so the file can be mailed alone.

use anyhow::Context;
use base64::Engine as _;
use pulldown_cmark::{html, CowStr, Event, Options, Parser, Tag};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One figure of a section: a PNG (or GIF) written under the report's directory.
#[derive(Debug, Clone)]
pub(crate) struct Figure {
    /// Path relative to the report's directory.
    pub(crate) path: PathBuf,
    /// One sentence under the figure.
    pub(crate) caption: String,
}

/// One result of the paper, ours beside theirs.
#[derive(Debug, Clone, Default)]
pub(crate) struct Section {
    /// The paper's name for it ("Table 1", "Fig. 6 and Fig. 7"), then a few words.
    pub(crate) heading: String,
    /// What the paper says, quoted or restated with its numbers.
    pub(crate) paper: String,
    /// Markdown: our tables (with the paper's column where it has numbers) and prose.
    pub(crate) body: String,
    /// Figures, in order.
    pub(crate) figures: Vec<Figure>,
    /// One line per difference from the paper, with its reason.
    pub(crate) differences: Vec<String>,
    /// A one-line verdict for stdout's summary ("mean 0.57 px, max 2.3 px: paper's bound holds").
    pub(crate) summary: String,
}

/// The whole report.
#[derive(Debug, Clone, Default)]
pub(crate) struct Report {
    /// Shown first: how it was made (command, seed, quick or full).
    pub(crate) preamble: String,
    /// Sections in the paper's order.
    pub(crate) sections: Vec<Section>,
}

impl Report {
    /// The Markdown text, figures linked relative to the report's directory.
    pub(crate) fn markdown(&self) -> String {
        let mut md = String::from("# softvision: the paper reproduced\n\n");
        md.push_str(&self.preamble);
        md.push_str("\n\n## Contents\n\n");
        for (i, s) in self.sections.iter().enumerate() {
            let _ = writeln!(md, "{}. [{}](#{})", i + 1, s.heading, anchor(&s.heading));
        }
        for s in &self.sections {
            let _ = write!(md, "\n## {}\n\n", s.heading);
            if !s.paper.is_empty() {
                md.push_str("**The paper:** ");
                md.push_str(s.paper.trim());
                md.push_str("\n\n");
            }
            md.push_str(s.body.trim_end());
            md.push_str("\n\n");
            for f in &s.figures {
                let _ = write!(
                    md,
                    "![{}]({})\n\n*{}*\n\n",
                    f.caption,
                    f.path.display(),
                    f.caption
                );
            }
            if !s.differences.is_empty() {
                md.push_str("**Where we differ from the paper, and why:**\n\n");
                for d in &s.differences {
                    let _ = writeln!(md, "- {d}");
                }
                md.push('\n');
            }
        }
        md
    }

    /// A self-contained HTML page: the Markdown rendered, each image embedded as a data URI.
    pub(crate) fn html(&self, dir: &Path) -> anyhow::Result<String> {
        let md = self.markdown();
        let mut options = Options::empty();
        options.insert(Options::ENABLE_TABLES);
        let mut failure = None;
        let events = Parser::new_ext(&md, options).map(|event| match event {
            Event::Start(Tag::Image {
                link_type,
                dest_url,
                title,
                id,
            }) => {
                let dest_url = match embed(&dir.join(dest_url.as_ref())) {
                    Ok(uri) => CowStr::from(uri),
                    Err(e) => {
                        failure.get_or_insert(e);
                        dest_url
                    }
                };
                Event::Start(Tag::Image {
                    link_type,
                    dest_url,
                    title,
                    id,
                })
            }
            other => other,
        });
        let mut body = String::new();
        html::push_html(&mut body, events);
        if let Some(e) = failure {
            return Err(e);
        }
        // Headings get the anchors the contents list links to.
        for s in &self.sections {
            let plain = html_escape(&s.heading);
            body = body.replacen(
                &format!("<h2>{plain}</h2>"),
                &format!("<h2 id=\"{}\">{plain}</h2>", anchor(&s.heading)),
                1,
            );
        }
        Ok(format!(
            "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
             <title>softvision: the paper reproduced</title><style>{STYLE}</style></head>\
             <body>\n{body}</body></html>\n"
        ))
    }

    /// Writes `report.md` and `report.html` into `dir`; returns the HTML's path.
    pub(crate) fn write(&self, dir: &Path) -> anyhow::Result<PathBuf> {
        let md_path = dir.join("report.md");
        std::fs::write(&md_path, self.markdown())
            .with_context(|| format!("cannot write {}", md_path.display()))?;
        let html_path = dir.join("report.html");
        std::fs::write(&html_path, self.html(dir)?)
            .with_context(|| format!("cannot write {}", html_path.display()))?;
        Ok(html_path)
    }
}

/// A GitHub-style anchor: lower case, spaces to dashes, only alphanumerics and dashes kept.
fn anchor(heading: &str) -> String {
    heading
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' => Some(c.to_ascii_lowercase()),
            _ => None,
        })
        .collect()
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn embed(path: &Path) -> anyhow::Result<String> {
    let bytes =
        std::fs::read(path).with_context(|| format!("report figure {} missing", path.display()))?;
    let mime = match path.extension().and_then(|e| e.to_str()) {
        Some("gif") => "image/gif",
        Some("jpg" | "jpeg") => "image/jpeg",
        Some("svg") => "image/svg+xml",
        _ => "image/png",
    };
    Ok(format!(
        "data:{mime};base64,{}",
        base64::engine::general_purpose::STANDARD.encode(bytes)
    ))
}

const STYLE: &str = "body{font-family:system-ui,sans-serif;max-width:60em;margin:2em auto;\
padding:0 1em;line-height:1.45;color:#222}table{border-collapse:collapse;margin:1em 0}\
th,td{border:1px solid #bbb;padding:.25em .6em;text-align:right}th{background:#f0f0f0}\
td:first-child,th:first-child{text-align:left}img{max-width:100%;border:1px solid #ddd}\
h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}code{background:#f4f4f4}";

#[cfg(test)]
mod tests {
    use super::*;

    fn tiny_png(path: &Path) {
        image::RgbImage::from_pixel(2, 2, image::Rgb([255, 0, 0]))
            .save(path)
            .unwrap();
    }

    #[test]
    fn html_embeds_figures_and_links_headings() {
        let dir = std::env::temp_dir().join(format!("sv-report-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        tiny_png(&dir.join("f.png"));
        let report = Report {
            preamble: "made by a test".into(),
            sections: vec![Section {
                heading: "Table 1. Circles".into(),
                paper: "below 0.194 px".into(),
                body: "| a | b |\n|---|---|\n| 1 | 2 |".into(),
                figures: vec![Figure {
                    path: "f.png".into(),
                    caption: "a red square".into(),
                }],
                differences: vec!["none".into()],
                summary: String::new(),
            }],
        };
        let md = report.markdown();
        assert!(md.contains("![a red square](f.png)") && md.contains("](#table-1-circles)"));
        let html = report.html(&dir).unwrap();
        assert!(html.contains("src=\"data:image/png;base64,"));
        assert!(html.contains("<h2 id=\"table-1-circles\">"));
        assert!(html.contains("<table>"));
        std::fs::write(dir.join("f.png"), b"").unwrap();
        std::fs::remove_file(dir.join("f.png")).unwrap();
        let err = report.html(&dir).unwrap_err().to_string();
        assert!(err.contains("f.png"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
