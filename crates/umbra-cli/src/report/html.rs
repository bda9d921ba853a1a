//! Self-contained HTML pages: figures as data URIs, tables, and (for runs) the 3-D view with
//! three.js inlined. Nothing on the page refers to the network.

use base64::Engine as _;
use base64::engine::general_purpose::STANDARD;
use pulldown_cmark::{CowStr, Event, HeadingLevel, Options, Parser, Tag, TagEnd};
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

    /// Appends Markdown ([`markdown_to_html`]).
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

/// Converts the Markdown Umbra writes (compare.md, sweep.md, reproduce.md) to HTML:
/// CommonMark with pipe tables. The text holds scenario names and other input, so raw HTML
/// in it is escaped, never passed through, and a link keeps its target only for http, https,
/// mailto or a relative path. Headings are `<h2>` to `<h4>` (the page's title is the `<h1>`),
/// and an image shows only its alt text (the page embeds the figures itself).
pub fn markdown_to_html(md: &str) -> String {
    let heading = |level: HeadingLevel| match level {
        HeadingLevel::H1 | HeadingLevel::H2 => HeadingLevel::H2,
        HeadingLevel::H3 => HeadingLevel::H3,
        _ => HeadingLevel::H4,
    };
    // Whether each open link was kept, so that its end matches.
    let mut links: Vec<bool> = Vec::new();
    let mut events = Vec::new();
    for event in Parser::new_ext(md, Options::ENABLE_TABLES) {
        events.push(match event {
            Event::Html(text) | Event::InlineHtml(text) => Event::Text(text),
            Event::Start(Tag::HtmlBlock) => Event::Start(Tag::Paragraph),
            Event::End(TagEnd::HtmlBlock) => Event::End(TagEnd::Paragraph),
            Event::Start(Tag::Heading { level, id, classes, attrs }) => {
                Event::Start(Tag::Heading { level: heading(level), id, classes, attrs })
            }
            Event::End(TagEnd::Heading(level)) => Event::End(TagEnd::Heading(heading(level))),
            Event::Start(Tag::Image { .. }) => Event::Html(CowStr::Borrowed("<span class=\"muted\">")),
            Event::End(TagEnd::Image) => Event::Html(CowStr::Borrowed("</span>")),
            Event::Start(Tag::Link { link_type, dest_url, title, id }) => {
                let keep = safe_url(&dest_url);
                links.push(keep);
                if !keep {
                    continue;
                }
                Event::Start(Tag::Link { link_type, dest_url, title, id })
            }
            Event::End(TagEnd::Link) => {
                if !links.pop().unwrap_or(false) {
                    continue;
                }
                Event::End(TagEnd::Link)
            }
            e => e,
        });
    }
    let mut out = String::new();
    pulldown_cmark::html::push_html(&mut out, events.into_iter());
    out
}

/// Whether a link target is safe to keep: http, https, mailto, or no scheme (a relative path
/// or a fragment).
fn safe_url(url: &str) -> bool {
    let url = url.trim();
    match url.find(':') {
        None => true,
        Some(colon) => {
            let scheme = &url[..colon];
            // A colon after a path, query or fragment start is not a scheme's.
            scheme.contains(['/', '?', '#'])
                || ["http", "https", "mailto"].iter().any(|s| scheme.eq_ignore_ascii_case(s))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_renders_headings_tables_lists_and_inline() {
        let html = markdown_to_html(
            "# T\n\nsome `code` and **bold**\ntext\n\n| a | b |\n|---|---|\n| 1 | x<y |\n\n- one\n- two\n\n##### five\n",
        );
        assert!(html.contains("<h2>T</h2>"), "{html}");
        assert!(html.contains("<code>code</code>") && html.contains("<strong>bold</strong>"), "{html}");
        assert!(html.contains("<th>a</th>") && html.contains("<th>b</th>"), "{html}");
        assert!(html.contains("<td>1</td>") && html.contains("<td>x&lt;y</td>"), "{html}");
        assert!(html.contains("<li>one</li>") && html.contains("<li>two</li>"), "{html}");
        assert!(html.contains("<h4>five</h4>"), "{html}");
        assert_eq!(script_json(&serde_json::json!({"n": "</script>"})), "{\"n\":\"\\u003c/script>\"}");
    }

    #[test]
    fn raw_html_in_markdown_is_escaped() {
        let md = "# case <script>alert(1)</script>\n\n| scenario | E |\n|---|---|\n| <script>alert(1)</script> | 0.5 |\n\n\
                  run of <b onclick=\"f()\">bold</b>\n\n<div>\n<script>alert(1)</script>\n</div>\n\n\
                  ![alt <i>](figures/a.svg)\n\n[ok](figures/a.svg) [web](https://x.org/a?b=c) \
                  [bad](javascript:alert(1)) [bad2](JavaScript:alert(1)) <javascript:alert(2)>\n";
        let html = markdown_to_html(md);
        assert!(!html.contains("<script"), "{html}");
        assert!(!html.contains("<b "), "{html}");
        assert!(!html.contains("<div"), "{html}");
        assert!(!html.contains("<i>"), "{html}");
        assert!(!html.to_ascii_lowercase().contains("javascript:alert(1)\""), "{html}");
        assert!(!html.to_ascii_lowercase().contains("href=\"javascript"), "{html}");
        assert!(html.contains("&lt;script&gt;alert(1)&lt;/script&gt;"), "{html}");
        assert!(html.contains("<h2>case &lt;script&gt;"), "{html}");
        assert!(
            html.contains("<table>") && html.contains("<th>scenario</th>") && html.contains("<td>0.5</td>"),
            "{html}"
        );
        assert!(html.contains("<a href=\"figures/a.svg\">ok</a>"), "{html}");
        assert!(html.contains("<a href=\"https://x.org/a?b=c\">web</a>"), "{html}");
        assert!(html.contains("bad") && html.contains("bad2"), "{html}");
        assert!(html.contains("<span class=\"muted\">alt &lt;i&gt;</span>"), "{html}");
    }

    #[test]
    fn only_safe_link_targets_are_kept() {
        for ok in ["figures/a.svg", "#fig-a", "https://x.org", "HTTP://x.org", "mailto:a@b.c", "a/b:c", "?q=a:b"] {
            assert!(safe_url(ok), "{ok}");
        }
        for bad in ["javascript:alert(1)", " JavaScript:x", "data:text/html,x", "vbscript:x", "file:///etc"] {
            assert!(!safe_url(bad), "{bad}");
        }
    }
}
