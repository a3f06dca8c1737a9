//! One HTML page of a report: the head every report page shares (doctype, language,
//! charset, title, the report's own style sheet), then the report's markup, and the pieces
//! both reports write the same way: escaped lists and table rows.

use std::fmt::Write as _;

use crate::html_escape;

/// A report page being written; [`Page::finish`] closes it.
#[derive(Debug)]
pub struct Page {
    html: String,
}

impl Page {
    /// A page titled `title` (escaped) with the style sheet `css` (as given).
    pub fn new(title: &str, css: &str) -> Page {
        Page {
            html: format!(
                "<!doctype html><html lang=en><meta charset=utf-8><title>{}</title>\
                 <style>{css}</style>",
                html_escape(title)
            ),
        }
    }

    /// Appends markup as it is (the caller escapes any text in it).
    pub fn push(&mut self, markup: &str) {
        self.html.push_str(markup);
    }

    /// Appends formatted markup (`page.write(format_args!(...))`), as [`Page::push`].
    pub fn write(&mut self, markup: std::fmt::Arguments<'_>) {
        let _ = self.html.write_fmt(markup);
    }

    /// The finished page.
    pub fn finish(mut self) -> String {
        self.html.push_str("</html>\n");
        self.html
    }
}

/// A list of `items`, each escaped, as a `<ul>` of `class` if given.
pub fn list<T: AsRef<str>>(class: Option<&str>, items: impl IntoIterator<Item = T>) -> String {
    let mut list = match class {
        Some(c) => format!("<ul class={c}>"),
        None => String::from("<ul>"),
    };
    for item in items {
        let _ = write!(list, "<li>{}</li>", html_escape(item.as_ref()));
    }
    list.push_str("</ul>");
    list
}

/// A table's header row of `headers` (markup, so entities such as `&Delta;` stay).
pub fn header_row(headers: &[&str]) -> String {
    let mut row = String::from("<tr>");
    for h in headers {
        let _ = write!(row, "<th>{h}</th>");
    }
    row.push_str("</tr>");
    row
}

/// A table row of `cells` (markup: escape text with [`html_escape`] first), of `class`
/// if given.
pub fn row<T: AsRef<str>>(class: Option<&str>, cells: impl IntoIterator<Item = T>) -> String {
    let mut row = match class {
        Some(c) => format!("<tr class={c}>"),
        None => String::from("<tr>"),
    };
    for cell in cells {
        let _ = write!(row, "<td>{}</td>", cell.as_ref());
    }
    row.push_str("</tr>");
    row
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_wrap_cells_and_carry_their_class() {
        assert_eq!(
            row(None, ["a", "<b>1</b>"]),
            "<tr><td>a</td><td><b>1</b></td></tr>"
        );
        assert_eq!(row(Some("bad"), ["x"]), "<tr class=bad><td>x</td></tr>");
        assert_eq!(
            header_row(&["t", "&Delta;"]),
            "<tr><th>t</th><th>&Delta;</th></tr>"
        );
    }

    #[test]
    fn list_items_and_title_are_escaped_and_the_style_is_not() {
        let mut p = Page::new("<t>", "a>b{c:d}");
        p.push(&list(None, ["<li>"]));
        let html = p.finish();
        assert!(
            html.contains("<title>&lt;t&gt;</title><style>a>b{c:d}</style>"),
            "{html}"
        );
        assert!(
            html.contains("<ul><li>&lt;li&gt;</li></ul></html>\n"),
            "{html}"
        );
    }
}
