//! The report page: one static HTML file, inline CSS, figures as relative links to the PNGs
//! beside it, every text escaped. No network, no external resource: readable offline.

use std::fmt::Write as _;

/// A figure: a PNG in the output directory and its caption.
#[derive(Clone)]
pub struct Figure {
    /// File name, relative to report.html.
    pub src: String,
    /// Natural width in pixels.
    pub width: u32,
    /// Natural height in pixels.
    pub height: u32,
    /// Alternative text.
    pub alt: String,
    /// Caption (plain text).
    pub caption: String,
}

/// One section of the report.
pub struct Section {
    /// The anchor.
    pub id: &'static str,
    /// The heading (plain text).
    pub title: String,
    /// The HTML body (already escaped).
    pub body: String,
    /// Figures shown again, small, in the overview at the top of the page (pictures first).
    pub highlights: Vec<Figure>,
}

impl Figure {
    /// The same picture with another caption (for the overview).
    pub fn titled(&self, caption: &str) -> Figure {
        Figure {
            caption: caption.to_string(),
            ..self.clone()
        }
    }
}

/// Escapes text for HTML element content and attribute values.
pub fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 8);
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

/// The report's number format, shared by every table: 4 decimals, whole numbers from 1000 up.
/// summary.json keeps full precision; the browser test looks for these strings.
pub fn num(x: f64) -> String {
    if !x.is_finite() {
        "–".to_string()
    } else if x.abs() >= 1000.0 {
        format!("{x:.0}")
    } else {
        format!("{x:.4}")
    }
}

/// An optional number: `none` when absent.
pub fn opt(x: Option<f64>, none: &str) -> String {
    x.map_or_else(|| none.to_string(), num)
}

/// A paragraph of plain text.
pub fn p(text: &str) -> String {
    format!("<p>{}</p>\n", esc(text))
}

/// The explanatory lead of a section, with its thesis reference.
pub fn lead(text: &str, reference: &str) -> String {
    format!(
        "<p class=\"lead\">{} <span class=\"ref\">{}</span></p>\n",
        esc(text),
        esc(reference)
    )
}

/// A figure element.
pub fn figure(f: &Figure) -> String {
    format!(
        "<figure><a href=\"{src}\"><img src=\"{src}\" width=\"{w}\" height=\"{h}\" alt=\"{alt}\"></a>\
         <figcaption>{cap}</figcaption></figure>\n",
        src = esc(&f.src),
        w = f.width,
        h = f.height,
        alt = esc(&f.alt),
        cap = esc(&f.caption)
    )
}

/// Figures in a grid of `columns` equal columns.
pub fn grid(figs: &[Figure], columns: usize) -> String {
    let mut s = format!("<div class=\"grid c{columns}\">\n");
    for f in figs {
        s.push_str(&figure(f));
    }
    s.push_str("</div>\n");
    s
}

/// A table of plain-text cells; the first column is left-aligned (names), the others are
/// right-aligned (numbers).
pub fn table(caption: &str, header: &[&str], rows: &[Vec<String>]) -> String {
    let mut s = String::from("<table>\n");
    if !caption.is_empty() {
        let _ = writeln!(s, "<caption>{}</caption>", esc(caption));
    }
    s.push_str("<thead><tr>");
    for h in header {
        let _ = write!(s, "<th>{}</th>", esc(h));
    }
    s.push_str("</tr></thead>\n<tbody>\n");
    for r in rows {
        s.push_str("<tr>");
        for c in r {
            let _ = write!(s, "<td>{}</td>", esc(c));
        }
        s.push_str("</tr>\n");
    }
    s.push_str("</tbody></table>\n");
    s
}

/// A labelled row of figures: `label` (HTML) in a narrow first column, then the figures.
pub fn labelled_row(label: &str, figs: &[Figure]) -> String {
    let mut s = format!("<div class=\"simrow\"><div>{label}</div>\n");
    for f in figs {
        s.push_str(&figure(f));
    }
    s.push_str("</div>\n");
    s
}

/// A figure with its table beside it (stacked on a narrow screen).
pub fn side_by_side(left: &str, right: &str) -> String {
    format!("<div class=\"row\"><div>{left}</div><div>{right}</div></div>\n")
}

const CSS: &str = r#"
:root { --fg: #1d2330; --muted: #5b6474; --line: #d9dde5; --accent: #1f5fae; --bg: #ffffff; --soft: #f4f6f9; }
* { box-sizing: border-box; }
body { margin: 0; font: 15px/1.5 system-ui, -apple-system, "Segoe UI", "DejaVu Sans", sans-serif; color: var(--fg); background: var(--bg); }
main, header, footer { max-width: 1240px; margin: 0 auto; padding: 0 24px; }
header { padding-top: 20px; padding-bottom: 8px; border-bottom: 1px solid var(--line); }
h1 { margin: 0 0 4px; font-size: 26px; }
h2 { margin: 28px 0 6px; font-size: 21px; border-bottom: 2px solid var(--accent); padding-bottom: 3px; }
h3 { margin: 18px 0 6px; font-size: 16px; }
nav a { margin-right: 14px; color: var(--accent); text-decoration: none; white-space: nowrap; }
.lead { color: var(--fg); max-width: 80ch; }
.ref { color: var(--muted); font-style: italic; }
.row { display: flex; flex-wrap: wrap; gap: 20px; align-items: flex-start; }
.row > div { flex: 1 1 420px; min-width: 0; overflow-x: auto; }
.row > div:first-child { flex: 0 1 auto; max-width: 640px; }
.simrow { display: grid; grid-template-columns: 200px repeat(3, minmax(0, 300px)); gap: 14px; align-items: start; margin: 14px 0; }
.simrow h3 { margin-top: 0; }
.simrow p { margin: 2px 0; font-size: 14px; font-variant-numeric: tabular-nums; }
.grid { display: grid; gap: 14px; }
.grid.c2 { grid-template-columns: repeat(2, minmax(0, 1fr)); }
.grid.c3 { grid-template-columns: repeat(3, minmax(0, 1fr)); }
.grid.c4 { grid-template-columns: repeat(4, minmax(0, 1fr)); }
@media (max-width: 800px) { .grid.c3, .grid.c4 { grid-template-columns: repeat(2, minmax(0, 1fr)); } }
figure { margin: 0; }
figure img { display: block; max-width: 100%; height: auto; border: 1px solid var(--line); background: #fff; image-rendering: auto; }
figcaption { font-size: 13px; color: var(--muted); margin-top: 3px; }
table { border-collapse: collapse; font-variant-numeric: tabular-nums; font-size: 14px; margin: 4px 0 10px; }
caption { text-align: left; font-weight: 600; padding-bottom: 4px; }
th, td { padding: 3px 10px; border-bottom: 1px solid var(--line); text-align: right; white-space: nowrap; }
th { background: var(--soft); font-weight: 600; }
th:first-child, td:first-child { text-align: left; }
footer { color: var(--muted); font-size: 13px; border-top: 1px solid var(--line); margin-top: 30px; padding-top: 10px; padding-bottom: 24px; }
.overview { margin-top: 16px; align-items: end; }
.overview figure img { max-height: 230px; width: auto; margin: 0 auto; }
.overview figcaption { text-align: center; }
#image-check.ok { color: #1b7a36; }
#image-check.bad { color: #b3261e; font-weight: 600; }
"#;

/// Counts the images that failed to load once the page has loaded, so a reader (or the
/// headless-browser test) sees a broken link at once.
const SCRIPT: &str = r#"
window.addEventListener('load', function () {
  var imgs = document.images, broken = 0;
  for (var i = 0; i < imgs.length; i++) {
    if (!imgs[i].complete || imgs[i].naturalWidth === 0) broken++;
  }
  var p = document.getElementById('image-check');
  p.setAttribute('data-broken', String(broken));
  p.setAttribute('data-total', String(imgs.length));
  p.className = broken === 0 ? 'ok' : 'bad';
  p.textContent = broken === 0
    ? 'All ' + imgs.length + ' figures loaded.'
    : broken + ' of ' + imgs.length + ' figures failed to load.';
});
"#;

/// The whole page.
pub fn page(sections: &[Section], quick: bool, seconds: f64) -> String {
    let mut s = String::with_capacity(64 * 1024);
    s.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    s.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    s.push_str("<title>photonlab demo report</title>\n<style>");
    s.push_str(CSS);
    s.push_str(
        "</style>\n</head>\n<body>\n<header>\n<h1>photonlab — what it does, on bundled data</h1>\n",
    );
    s.push_str(&p(
        "photonlab computes what a flutter-shutter (coded-exposure) camera gains over an ordinary \
         snapshot, designs codes for the velocities a camera will meet, simulates the camera photon \
         by photon, reads the velocity off a coded image, and removes the stripes of infrared \
         sensors. Every figure below was computed by this run from the files in assets/; the \
         numbers beside them are also in summary.json.",
    ));
    s.push_str("<nav>");
    for sec in sections {
        let _ = write!(s, "<a href=\"#{}\">{}</a>", sec.id, esc(&sec.title));
    }
    s.push_str("<a href=\"summary.json\">summary.json</a></nav>\n</header>\n<main>\n");
    s.push_str("<section id=\"overview\">\n<div class=\"grid c4 overview\">\n");
    for sec in sections {
        for f in &sec.highlights {
            let _ = writeln!(
                s,
                "<figure><a href=\"#{id}\"><img src=\"{src}\" width=\"{w}\" height=\"{h}\" alt=\"{alt}\"></a>\
                 <figcaption>{cap}</figcaption></figure>",
                id = sec.id,
                src = esc(&f.src),
                w = f.width,
                h = f.height,
                alt = esc(&f.alt),
                cap = esc(&f.caption)
            );
        }
    }
    s.push_str("</div>\n</section>\n");
    for sec in sections {
        let _ = write!(
            s,
            "<section id=\"{}\">\n<h2>{}</h2>\n{}</section>\n",
            sec.id,
            esc(&sec.title),
            sec.body
        );
    }
    let _ = write!(
        s,
        "</main>\n<footer>\n<p>Generated by photonlab {} (<code>photonlab demo{}</code>) in {:.1} s. \
         References are to Y. Tendero, <i>Mathematical theory of the flutter shutter</i> (thesis), \
         Part I chapters III–VIII and Part II (infrared). Click a figure to open it at full size.</p>\n\
         <p id=\"image-check\" data-broken=\"unknown\" data-total=\"unknown\">Figure check needs JavaScript.</p>\n\
         </footer>\n<script>{}</script>\n</body>\n</html>\n",
        env!("CARGO_PKG_VERSION"),
        if quick { " --quick" } else { "" },
        seconds,
        SCRIPT
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_and_formats() {
        assert_eq!(
            esc("<a href=\"x\">&'"),
            "&lt;a href=&quot;x&quot;&gt;&amp;&#39;"
        );
        assert_eq!(num(1.23456), "1.2346");
        assert_eq!(num(267998.4), "267998");
        assert_eq!(num(f64::NAN), "–");
        assert_eq!(opt(None, "n/a"), "n/a");
    }
}
