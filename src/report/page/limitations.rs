//! The page's "Assumptions and limitations": the list of docs/limitations.md, included in the
//! binary and rendered here, so that the page and the docs are one text.

use crate::report::html::esc;

/// docs/limitations.md.
const SOURCE: &str = include_str!("../../../docs/limitations.md");

/// The section: its heading and the list of docs/limitations.md.
pub(super) fn section() -> String {
    format!(
        "<h2 id=\"assumptions\">Assumptions and limitations</h2>\n<p>What the numbers of this \
         page rest on (docs/limitations.md):</p>\n{}",
        list(SOURCE)
    )
}

/// The bullet list of `md` as an HTML list: an item starts with `- ` and runs on over the
/// following non-blank lines; headings and paragraphs are left out (the page has its own).
fn list(md: &str) -> String {
    let mut items: Vec<String> = Vec::new();
    let mut in_item = false;
    for line in md.lines() {
        let t = line.trim();
        if let Some(head) = t.strip_prefix("- ") {
            items.push(head.to_string());
            in_item = true;
        } else if t.is_empty() || !in_item {
            in_item = false;
        } else if let Some(item) = items.last_mut() {
            item.push(' ');
            item.push_str(t);
        }
    }
    let mut h = String::from("<ul class=\"limitations\">\n");
    for i in &items {
        h.push_str(&format!("<li>{}</li>\n", inline(i)));
    }
    h.push_str("</ul>\n");
    h
}

/// Markdown's inline `code` and **bold** as HTML, the rest escaped; a link `[text](target)`
/// becomes its text (its target is a file of the docs, not of the results folder).
fn inline(s: &str) -> String {
    let plain = unlinked(s);
    let mut out = String::new();
    for (n, part) in plain.split('`').enumerate() {
        if n % 2 == 1 {
            out.push_str(&format!("<code>{}</code>", esc(part)));
            continue;
        }
        for (m, p) in part.split("**").enumerate() {
            if m % 2 == 1 {
                out.push_str(&format!("<strong>{}</strong>", esc(p)));
            } else {
                out.push_str(&esc(p));
            }
        }
    }
    out
}

/// `s` with every `[text](target)` replaced by `text`.
fn unlinked(s: &str) -> String {
    let mut out = String::new();
    let mut rest = s;
    while let Some(i) = rest.find('[') {
        let link = rest[i..].find("](").and_then(|j| {
            let k = rest[i + j..].find(')')?;
            Some((j, j + k))
        });
        match link {
            Some((j, end)) => {
                out.push_str(&rest[..i]);
                out.push_str(&rest[i + 1..i + j]);
                rest = &rest[i + end + 1..];
            }
            None => {
                out.push_str(&rest[..=i]);
                rest = &rest[i + 1..];
            }
        }
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn items_code_bold_and_links() {
        let md = "# Title\n\nIntro [model](model.md) text.\n\n- **One.** a `x < y`\n  and on.\n\
                  - Two [see](a.md) & more.\n\nAfter.\n";
        assert_eq!(
            list(md),
            "<ul class=\"limitations\">\n<li><strong>One.</strong> a <code>x &lt; y</code> and \
             on.</li>\n<li>Two see &amp; more.</li>\n</ul>\n"
        );
    }

    #[test]
    fn the_docs_file_has_six_to_ten_items() {
        let n = list(SOURCE).matches("<li>").count();
        assert!((6..=10).contains(&n), "{n} items");
        assert!(!list(SOURCE).contains("](") && !list(SOURCE).contains("**"));
    }
}
