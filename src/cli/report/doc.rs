//! A tiny document builder that writes the same content as Markdown and as
//! HTML (headings, paragraphs, tables, images), so `index.md` and
//! `index.html` never disagree.

/// Markdown and HTML, built side by side.
#[derive(Default)]
pub struct Doc {
    md: String,
    html: String,
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

impl Doc {
    /// A heading of `level` (1-3).
    pub fn heading(&mut self, level: usize, text: &str) {
        self.md += &format!("{} {text}\n\n", "#".repeat(level));
        self.html += &format!("<h{level}>{}</h{level}>\n", esc(text));
    }

    /// A paragraph of plain text.
    pub fn para(&mut self, text: &str) {
        self.md += &format!("{text}\n\n");
        self.html += &format!("<p>{}</p>\n", esc(text));
    }

    /// A table with a header row.
    pub fn table(&mut self, header: &[&str], rows: &[Vec<String>]) {
        self.md += &format!("| {} |\n", header.join(" | "));
        self.md += &format!("|{}\n", "---|".repeat(header.len()));
        for r in rows {
            self.md += &format!("| {} |\n", r.join(" | "));
        }
        self.md += "\n";
        self.html += "<table>\n<tr>";
        for h in header {
            self.html += &format!("<th>{}</th>", esc(h));
        }
        self.html += "</tr>\n";
        for r in rows {
            self.html += "<tr>";
            for c in r {
                self.html += &format!("<td>{}</td>", esc(c));
            }
            self.html += "</tr>\n";
        }
        self.html += "</table>\n";
    }

    /// An image (path relative to the document) with a caption.
    pub fn image(&mut self, file: &str, caption: &str) {
        self.md += &format!("![{caption}]({file})\n\n*{caption}*\n\n");
        self.html += &format!(
            "<figure><img src=\"{file}\" alt=\"{0}\"><figcaption>{0}</figcaption></figure>\n",
            esc(caption)
        );
    }

    /// The Markdown text.
    pub fn markdown(&self) -> &str {
        &self.md
    }

    /// A whole HTML page.
    pub fn html_page(&self, title: &str) -> String {
        format!(
            "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title>\n<style>\
             body{{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}}\
             table{{border-collapse:collapse;margin:1em 0;font-size:14px}}\
             td,th{{border:1px solid #ccc;padding:3px 8px;text-align:right}}\
             th{{background:#f0f0f0}} td:first-child,td:last-child{{text-align:left}} img{{max-width:100%}} figure{{margin:1em 0}}\
             figcaption{{color:#555;font-size:14px}}</style></head><body>\n{}</body></html>\n",
            esc(title),
            self.html
        )
    }
}
