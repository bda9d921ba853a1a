//! Self-contained HTML pages: figures as data URIs, tables, and (for runs) the 3-D view with
//! three.js inlined. Nothing on the page refers to the network.

use base64::Engine as _;
use base64::engine::general_purpose::STANDARD;
use std::fmt::Write as _;
use umbra_plot::Rendered;

/// three.js, bundled as one classic script (see assets/three/README.md).
pub const THREE_JS: &str = include_str!("../../assets/three/three.umbra.min.js");
/// The 3-D view.
pub const VIEW_JS: &str = include_str!("../../assets/view3d.js");
/// Error recording and the `#selftest` hook.
pub const SELFTEST_JS: &str = include_str!("../../assets/selftest.js");

const STYLE: &str = "
body { font-family: 'DejaVu Sans', system-ui, sans-serif; margin: 0 auto; max-width: 1180px; padding: 1em 1.5em 3em; color: #1d232a; line-height: 1.45; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; } h2 { margin-top: 1.6em; border-bottom: 1px solid #d8dde2; padding-bottom: 0.2em; }
table { border-collapse: collapse; margin: 0.6em 0; font-size: 0.92em; }
th, td { border: 1px solid #d0d6dc; padding: 0.25em 0.6em; text-align: left; vertical-align: top; }
th { background: #f0f3f6; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
figure { margin: 1.2em 0; } figure img { max-width: 100%; height: auto; border: 1px solid #e2e6ea; }
figcaption { font-size: 0.9em; color: #47515b; max-width: 60em; }
code, pre { font-family: 'DejaVu Sans Mono', monospace; font-size: 0.88em; } pre { background: #f5f7f9; padding: 0.7em; overflow-x: auto; }
#view3d { width: 100%; height: 560px; background: #f4f6f8; border: 1px solid #d0d6dc; }
.controls { display: flex; gap: 1em; align-items: center; margin: 0.5em 0; flex-wrap: wrap; } .controls input[type=range] { flex: 1; min-width: 240px; }
.swatch { display: inline-block; width: 0.9em; height: 0.9em; border-radius: 2px; margin-right: 0.3em; vertical-align: -0.1em; }
.muted { color: #5b6570; font-size: 0.9em; }
";

/// Escapes text for HTML.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// JSON safe to embed in a `<script>` element.
pub fn script_json(v: &serde_json::Value) -> String {
    v.to_string().replace('<', "\\u003c")
}

/// A page under construction.
pub struct Page {
    body: String,
    title: String,
    with_view: bool,
}

impl Page {
    /// A new page with a title (also the `<h1>`).
    pub fn new(title: &str) -> Self {
        Self { body: format!("<h1>{}</h1>\n", esc(title)), title: title.to_string(), with_view: false }
    }

    /// Appends raw HTML.
    pub fn raw(&mut self, html: &str) -> &mut Self {
        self.body.push_str(html);
        self.body.push('\n');
        self
    }

    /// Appends a heading.
    pub fn h2(&mut self, text: &str) -> &mut Self {
        let _ = writeln!(self.body, "<h2>{}</h2>", esc(text));
        self
    }

    /// Appends a paragraph of text.
    pub fn p(&mut self, text: &str) -> &mut Self {
        let _ = writeln!(self.body, "<p>{}</p>", esc(text));
        self
    }

    /// Appends a table; cells that parse as numbers are right-aligned.
    pub fn table(&mut self, head: &[&str], rows: &[Vec<String>]) -> &mut Self {
        self.body.push_str("<table><thead><tr>");
        for h in head {
            let _ = write!(self.body, "<th>{}</th>", esc(h));
        }
        self.body.push_str("</tr></thead><tbody>\n");
        for r in rows {
            self.body.push_str("<tr>");
            for c in r {
                let class = if c.trim().parse::<f64>().is_ok() { " class=\"num\"" } else { "" };
                let _ = write!(self.body, "<td{class}>{}</td>", esc(c));
            }
            self.body.push_str("</tr>\n");
        }
        self.body.push_str("</tbody></table>\n");
        self
    }

    /// Appends a figure: the SVG embedded as a data URI, links to the SVG and PNG files.
    pub fn figure(&mut self, fig: &Rendered) -> &mut Self {
        let data = STANDARD.encode(fig.svg.as_bytes());
        let _ = writeln!(
            self.body,
            "<figure id=\"fig-{name}\"><img alt=\"{name}\" src=\"data:image/svg+xml;base64,{data}\"><figcaption>{cap} \
             <span class=\"muted\">Files: <a href=\"figures/{name}.svg\">figures/{name}.svg</a>, <a href=\"figures/{name}.png\">figures/{name}.png</a>.</span></figcaption></figure>",
            name = esc(&fig.name),
            cap = esc(&fig.caption),
        );
        self
    }

    /// Appends the 3-D view with its data.
    pub fn view3d(&mut self, data: &serde_json::Value, legend_html: &str) -> &mut Self {
        self.with_view = true;
        let _ = writeln!(
            self.body,
            "<div id=\"view3d\"></div>\n<div class=\"controls\"><button id=\"view3d-play\" type=\"button\">Play</button>\
             <input id=\"view3d-step\" type=\"range\" min=\"0\" max=\"0\" value=\"0\" aria-label=\"time step\">\
             <span id=\"view3d-time\"></span></div>\n<p class=\"muted\">{legend_html}</p>\n\
             <script type=\"application/json\" id=\"umbra-data\">{}</script>",
            script_json(data)
        );
        self
    }

    /// Appends Markdown of the subset Umbra writes (headings, pipe tables, paragraphs).
    pub fn markdown(&mut self, md: &str) -> &mut Self {
        let html = markdown_to_html(md);
        self.body.push_str(&html);
        self
    }

    /// The whole document.
    pub fn finish(&self) -> String {
        let mut s = format!(
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
             <title>{}</title>\n<style>{STYLE}</style>\n<script>\n{SELFTEST_JS}</script>\n</head>\n<body>\n",
            esc(&self.title)
        );
        s.push_str(&self.body);
        if self.with_view {
            let _ = write!(s, "<script>\n{THREE_JS}\n</script>\n<script>\n{VIEW_JS}</script>\n");
        }
        s.push_str("</body>\n</html>\n");
        s
    }
}

fn inline(text: &str) -> String {
    // `code` and **bold**; everything else escaped.
    let mut out = String::new();
    for (k, part) in esc(text).split('`').enumerate() {
        if k % 2 == 1 {
            let _ = write!(out, "<code>{part}</code>");
        } else {
            let mut bold = false;
            for (b, seg) in part.split("**").enumerate() {
                if b > 0 {
                    out.push_str(if bold { "</strong>" } else { "<strong>" });
                    bold = !bold;
                }
                out.push_str(seg);
            }
            if bold {
                out.push_str("</strong>");
            }
        }
    }
    out
}

/// Converts the Markdown Umbra writes (compare.md, sweep.md, reproduce.md) to HTML:
/// `#` headings, pipe tables, `-` lists, paragraphs, inline code and bold.
pub fn markdown_to_html(md: &str) -> String {
    let mut out = String::new();
    let lines: Vec<&str> = md.lines().collect();
    let mut k = 0;
    let mut para: Vec<&str> = Vec::new();
    let flush = |para: &mut Vec<&str>, out: &mut String| {
        if !para.is_empty() {
            let _ = writeln!(out, "<p>{}</p>", inline(&para.join(" ")));
            para.clear();
        }
    };
    while k < lines.len() {
        let l = lines[k].trim_end();
        if l.starts_with('|') {
            flush(&mut para, &mut out);
            let cells =
                |l: &str| -> Vec<String> { l.trim().trim_matches('|').split('|').map(|c| inline(c.trim())).collect() };
            out.push_str("<table><thead><tr>");
            for c in cells(l) {
                let _ = write!(out, "<th>{c}</th>");
            }
            out.push_str("</tr></thead><tbody>\n");
            k += 1;
            if k < lines.len() && lines[k].trim_start().starts_with("|-") {
                k += 1;
            }
            while k < lines.len() && lines[k].trim_start().starts_with('|') {
                out.push_str("<tr>");
                for c in cells(lines[k]) {
                    let _ = write!(out, "<td>{c}</td>");
                }
                out.push_str("</tr>\n");
                k += 1;
            }
            out.push_str("</tbody></table>\n");
            continue;
        }
        if let Some(h) = l.strip_prefix('#') {
            flush(&mut para, &mut out);
            let level = 1 + h.chars().take_while(|&c| c == '#').count();
            let _ = writeln!(out, "<h{n}>{}</h{n}>", inline(h.trim_start_matches('#').trim()), n = level.clamp(2, 4));
        } else if let Some(item) = l.strip_prefix("- ") {
            flush(&mut para, &mut out);
            out.push_str("<ul>");
            let _ = write!(out, "<li>{}</li>", inline(item));
            while k + 1 < lines.len() && lines[k + 1].starts_with("- ") {
                k += 1;
                let _ = write!(out, "<li>{}</li>", inline(&lines[k][2..]));
            }
            out.push_str("</ul>\n");
        } else if let Some(img) = l.strip_prefix("![").and_then(|r| r.split_once("](")) {
            // Images are embedded by the caller; keep only their alt text here.
            flush(&mut para, &mut out);
            let _ = writeln!(out, "<p class=\"muted\">{}</p>", inline(img.0));
        } else if l.trim().is_empty() {
            flush(&mut para, &mut out);
        } else {
            para.push(l);
        }
        k += 1;
    }
    flush(&mut para, &mut out);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_subset() {
        let html = markdown_to_html(
            "# T\n\nsome `code` and **bold**\ntext\n\n| a | b |\n|---|---|\n| 1 | x<y |\n\n- one\n- two\n",
        );
        assert!(html.contains("<h2>T</h2>"));
        assert!(html.contains("<p>some <code>code</code> and <strong>bold</strong> text</p>"));
        assert!(html.contains("<th>a</th><th>b</th>"));
        assert!(html.contains("<td>1</td><td>x&lt;y</td>"));
        assert!(html.contains("<ul><li>one</li><li>two</li></ul>"));
        assert_eq!(script_json(&serde_json::json!({"n": "</script>"})), "{\"n\":\"\\u003c/script>\"}");
    }
}
