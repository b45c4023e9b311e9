//! The element tree of an XML document, with the position of every element and attribute, read by quick-xml
//! (ADR 0014).
//!
//! quick-xml tokenises the text (tags, quoted attributes, comments, CDATA sections, processing instructions,
//! DOCTYPE declarations) and decodes entity references; this module checks the rest of well-formedness
//! (XML 1.0 without external entities): matched tags, names, no duplicate attribute, no `<` in attribute
//! values, known entity references, a single root element, no text outside it. Text content is checked and
//! then dropped: URDF carries no information in text nodes. The tree is built without recursion and its
//! nesting depth is bounded, so that any input, however malformed, gives either a tree or an error with a line
//! and column.

use quick_xml::escape::EscapeError;
use quick_xml::events::attributes::AttrError;
use quick_xml::events::{BytesStart, Event};

/// Deepest element nesting accepted (URDF documents are about six levels deep).
const MAX_DEPTH: usize = 256;

/// A position in the text: 1-based line and column (the column counts characters, not bytes).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Pos {
    pub line: u32,
    pub column: u32,
}

/// A well-formedness error at a position.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct XmlError {
    pub pos: Pos,
    pub message: String,
}

/// An attribute with its decoded value and the position of its name.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Attr {
    pub name: String,
    pub value: String,
    pub pos: Pos,
}

/// An element, the position of its `<`, its attributes in document order and its child elements.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Element {
    pub name: String,
    pub pos: Pos,
    pub attrs: Vec<Attr>,
    pub children: Vec<Element>,
}

impl Element {
    /// The decoded value of an attribute.
    pub fn attr(&self, name: &str) -> Option<&Attr> {
        self.attrs.iter().find(|a| a.name == name)
    }
}

/// Maps byte offsets to line and column.
struct Lines<'a> {
    text: &'a str,
    starts: Vec<usize>,
}

impl<'a> Lines<'a> {
    fn new(text: &'a str) -> Self {
        let mut starts = vec![0];
        starts.extend(
            text.bytes()
                .enumerate()
                .filter(|&(_, b)| b == b'\n')
                .map(|(i, _)| i + 1),
        );
        Lines { text, starts }
    }
    fn pos(&self, offset: usize) -> Pos {
        let offset = offset.min(self.text.len());
        let line = match self.starts.binary_search(&offset) {
            Ok(i) => i,
            Err(i) => i.saturating_sub(1),
        };
        let start = self.starts.get(line).copied().unwrap_or(0);
        let column = self
            .text
            .as_bytes()
            .get(start..offset)
            .map_or(0, |s| s.iter().filter(|&&b| (b & 0xC0) != 0x80).count());
        Pos {
            line: u32::try_from(line + 1).unwrap_or(u32::MAX),
            column: u32::try_from(column + 1).unwrap_or(u32::MAX),
        }
    }
}

fn is_space(c: u8) -> bool {
    matches!(c, b' ' | b'\t' | b'\n' | b'\r')
}

fn is_name_start(c: u8) -> bool {
    c.is_ascii_alphabetic() || c == b'_' || c == b':' || c >= 0x80
}

fn is_name_char(c: u8) -> bool {
    is_name_start(c) || c.is_ascii_digit() || c == b'-' || c == b'.'
}

/// Whether `name` is an XML name (ASCII rules; any non-ASCII character is accepted as a name character).
fn is_name(name: &[u8]) -> bool {
    name.first().is_some_and(|&c| is_name_start(c)) && name.iter().all(|&c| is_name_char(c))
}

/// The byte offset of `inner` in `outer`, when `inner` is a slice of it.
fn offset_in(outer: &str, inner: &[u8]) -> Option<usize> {
    let d = (inner.as_ptr() as usize).checked_sub(outer.as_ptr() as usize)?;
    (d + inner.len() <= outer.len()).then_some(d)
}

struct Builder<'a> {
    text: &'a str,
    lines: Lines<'a>,
}

impl<'a> Builder<'a> {
    fn err<T>(&self, at: usize, message: impl Into<String>) -> Result<T, XmlError> {
        Err(XmlError {
            pos: self.lines.pos(at),
            message: message.into(),
        })
    }

    /// The element of a start or empty tag whose `<` is at `start`.
    fn element(&self, start: usize, tag: &BytesStart<'_>) -> Result<Element, XmlError> {
        let raw_name = tag.name();
        let raw_name = raw_name.as_ref();
        let name_at = start + 1;
        if !is_name(raw_name) {
            return match raw_name.first() {
                Some(&c) if c.is_ascii_graphic() => {
                    self.err(name_at, format!("expected a name, found `{}`", c as char))
                }
                _ => self.err(name_at, "expected a name after `<`"),
            };
        }
        let name = String::from_utf8_lossy(raw_name).into_owned();
        // quick-xml ends a tag at the first `>` outside quotes; a `<` before it (in a value or not) means a tag
        // left open by a missing `>` or unbalanced quotes: point at the tag.
        if let Some(k) = tag.iter().position(|&c| c == b'<') {
            let p = self.lines.pos(name_at + k);
            return self.err(
                start,
                format!(
                    "start tag <{name}> is not closed before the `<` at line {}, column {} \
                     (a missing `>` or unbalanced quotes?)",
                    p.line, p.column
                ),
            );
        }
        let mut el = Element {
            name,
            pos: self.lines.pos(start),
            attrs: Vec::new(),
            children: Vec::new(),
        };
        // Attribute errors are positioned relative to the tag's content, which starts after `<`.
        for attr in tag.attributes() {
            let attr = match attr {
                Ok(a) => a,
                Err(e) => {
                    let (at, what) = match e {
                        AttrError::ExpectedEq(p) => (p, "expected `=` after the attribute name".to_string()),
                        AttrError::ExpectedValue(p) => (p, "expected a value after `=`".to_string()),
                        AttrError::UnquotedValue(p) => (p, "attribute value must be quoted".to_string()),
                        AttrError::ExpectedQuote(p, q) => {
                            (p, format!("attribute value has no closing `{}`", q as char))
                        }
                        AttrError::Duplicated(p, _) => (p, "duplicate attribute".to_string()),
                    };
                    return self.err(name_at + at, format!("{what} in start tag <{}>", el.name));
                }
            };
            let key = attr.key.as_ref();
            let key_at = offset_in(self.text, key).unwrap_or(start);
            if !is_name(key) {
                return self.err(
                    key_at,
                    format!("invalid attribute name in start tag <{}>", el.name),
                );
            }
            let key = String::from_utf8_lossy(key).into_owned();
            let spaced = key_at
                .checked_sub(1)
                .and_then(|k| self.text.as_bytes().get(k))
                .is_some_and(|&c| is_space(c));
            if !spaced {
                return self.err(
                    key_at,
                    format!(
                        "expected white space before attribute `{key}` in start tag <{}>",
                        el.name
                    ),
                );
            }
            let value_at = offset_in(self.text, &attr.value).unwrap_or(key_at);
            let raw = String::from_utf8_lossy(&attr.value);
            if let Some(k) = raw.find('<') {
                let p = self.lines.pos(value_at + k);
                return self.err(
                    value_at,
                    format!(
                        "`<` (line {}, column {}) in the value of attribute `{key}` that starts here: \
                         unbalanced quotes?",
                        p.line, p.column
                    ),
                );
            }
            // Attribute-value normalisation (XML 1.0 §3.3.3): literal white space characters become spaces
            // (before references are replaced, so `&#10;` stays a line feed). Same length: offsets hold.
            let normalised = if raw.contains(['\t', '\n', '\r']) {
                std::borrow::Cow::Owned(raw.replace(['\t', '\n', '\r'], " "))
            } else {
                raw
            };
            let value = match quick_xml::escape::unescape(&normalised) {
                Ok(v) => v.into_owned(),
                Err(e) => {
                    let (at, message) = match &e {
                        EscapeError::UnrecognizedEntity(r, name) => (
                            r.start.saturating_sub(1),
                            format!("unknown entity reference `&{name};`"),
                        ),
                        EscapeError::UnterminatedEntity(r) => (
                            r.start,
                            "`&` must start an entity reference such as `&amp;`".to_string(),
                        ),
                        EscapeError::InvalidCharRef(c) => (0, format!("invalid character reference: {c}")),
                    };
                    return self.err(value_at + at, message);
                }
            };
            el.attrs.push(Attr {
                name: key,
                value,
                pos: self.lines.pos(key_at),
            });
        }
        Ok(el)
    }

    fn document(&self) -> Result<Element, XmlError> {
        let mut reader = quick_xml::Reader::from_str(self.text);
        {
            let config = reader.config_mut();
            // End tags are matched here, against the stack of open elements, for the error's position.
            config.check_end_names = false;
            config.allow_unmatched_ends = true;
        }
        let mut stack: Vec<Element> = Vec::new();
        let mut root: Option<Element> = None;
        loop {
            let at = usize::try_from(reader.buffer_position()).unwrap_or(usize::MAX);
            let event = match reader.read_event() {
                Ok(e) => e,
                Err(e) => {
                    let p = usize::try_from(reader.error_position()).unwrap_or(at);
                    return self.err(p.max(at), e.to_string());
                }
            };
            let outside = stack.is_empty();
            match event {
                Event::Start(_) | Event::Empty(_) if outside && root.is_some() => {
                    return self.err(
                        at,
                        "content after the root element (a document has one root element)",
                    );
                }
                Event::Start(tag) => {
                    if stack.len() >= MAX_DEPTH {
                        return self.err(at, format!("elements nested deeper than {MAX_DEPTH} levels"));
                    }
                    stack.push(self.element(at, &tag)?);
                }
                Event::Empty(tag) => {
                    let el = self.element(at, &tag)?;
                    match stack.last_mut() {
                        Some(parent) => parent.children.push(el),
                        None => root = Some(el),
                    }
                }
                Event::End(end) => {
                    let raw = end.name();
                    let raw = raw.as_ref();
                    let valid = raw.iter().position(|&c| !is_name_char(c)).unwrap_or(raw.len());
                    let name = String::from_utf8_lossy(raw.get(..valid).unwrap_or_default()).into_owned();
                    if name.is_empty() || !raw.first().copied().is_some_and(is_name_start) {
                        return self.err(at + 2, "expected a name after `</`");
                    }
                    if valid < raw.len() {
                        // `</name` followed by something other than white space and `>`.
                        let rest = raw.get(valid..).unwrap_or_default();
                        let skip = rest.iter().position(|&c| !is_space(c)).unwrap_or(0);
                        let p = offset_in(self.text, raw).map_or(at, |o| o + valid + skip);
                        return self.err(p, format!("expected `>` to end </{name}>"));
                    }
                    let Some(el) = stack.pop() else {
                        return self.err(at, format!("unexpected end tag </{name}>"));
                    };
                    if el.name != name {
                        return self.err(
                            at,
                            format!(
                                "end tag </{name}> does not match start tag <{}> at line {}, column {}",
                                el.name, el.pos.line, el.pos.column
                            ),
                        );
                    }
                    match stack.last_mut() {
                        Some(parent) => parent.children.push(el),
                        None => root = Some(el),
                    }
                }
                Event::Text(t) => {
                    if let (true, Some(k)) = (outside, t.iter().position(|&c| !is_space(c))) {
                        let where_ = if root.is_some() { "after" } else { "before" };
                        return self.err(at + k, format!("text {where_} the root element"));
                    }
                }
                Event::GeneralRef(r) => {
                    if outside {
                        return self.err(at, "an entity reference outside the root element");
                    }
                    let known = match r.resolve_char_ref() {
                        Ok(Some(_)) => true,
                        Ok(None) => matches!(r.as_ref(), b"lt" | b"gt" | b"amp" | b"quot" | b"apos"),
                        Err(_) => false,
                    };
                    if !known {
                        let body = String::from_utf8_lossy(r.as_ref()).into_owned();
                        return self.err(at, format!("unknown entity reference `&{body};`"));
                    }
                }
                Event::CData(_) if outside => return self.err(at, "CDATA outside the root element"),
                Event::DocType(_) if root.is_some() || !outside => {
                    return self.err(at, "a DOCTYPE declaration after the root element starts");
                }
                Event::CData(_) | Event::Comment(_) | Event::Decl(_) | Event::PI(_) | Event::DocType(_) => {}
                Event::Eof => {
                    if let Some(open) = stack.last() {
                        return self.err(
                            at,
                            format!(
                                "unexpected end of document (<{}> opened at line {} is not closed)",
                                open.name, open.pos.line
                            ),
                        );
                    }
                    return root.map_or_else(|| self.err(at, "the document has no root element"), Ok);
                }
            }
        }
    }
}

/// Parses a document into its root element.
pub(crate) fn parse(text: &str) -> Result<Element, XmlError> {
    Builder {
        text,
        lines: Lines::new(text),
    }
    .document()
}

/// Escapes text for an attribute value in double quotes.
pub(crate) fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\n' => out.push_str("&#10;"),
            '\r' => out.push_str("&#13;"),
            '\t' => out.push_str("&#9;"),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(s: &str) -> XmlError {
        match parse(s) {
            Err(e) => e,
            Ok(el) => panic!("expected an error for {s:?}, got {el:?}"),
        }
    }

    #[test]
    fn positions_of_elements_and_attributes() {
        let doc = "<?xml version=\"1.0\"?>\n<!-- c -->\n<robot name=\"r\">\n  <link  name=\"a&amp;b\"/>\n</robot>\n";
        let root = parse(doc).unwrap();
        assert_eq!(root.name, "robot");
        assert_eq!(root.pos, Pos { line: 3, column: 1 });
        let link = &root.children[0];
        assert_eq!(link.pos, Pos { line: 4, column: 3 });
        let a = link.attr("name").unwrap();
        assert_eq!(a.value, "a&b");
        assert_eq!(a.pos, Pos { line: 4, column: 10 });
    }

    #[test]
    fn columns_count_characters() {
        let root = parse("<r a=\"é\" b=\"1\"/>").unwrap();
        assert_eq!(root.attr("b").unwrap().pos.column, 10);
    }

    #[test]
    fn accepts_doctype_cdata_pi_bom_and_numeric_references() {
        let doc = "\u{feff}<!DOCTYPE robot [ <!ENTITY x \"y\"> ]>\n<robot a='&#65;&#x42;'><![CDATA[ <not> ]]><?pi ?>text &lt; &#x263A;</robot><!-- end -->";
        let root = parse(doc).unwrap();
        assert_eq!(root.attr("a").unwrap().value, "AB");
        assert!(root.children.is_empty());
    }

    #[test]
    fn a_doctype_literal_holding_the_closing_bracket_is_an_error_not_a_panic() {
        // quick-xml ends the declaration early when a quoted literal holds `]>`: the rest is text
        // before the root element (the reader of earlier releases skipped such literals; URDFs have no DOCTYPE).
        let e = err("<!DOCTYPE robot [ <!ENTITY x \"]>\"> ]>\n<robot/>");
        assert_eq!(e.pos.line, 1);
        assert!(
            e.message.contains("text before the root element"),
            "{}",
            e.message
        );
    }

    #[test]
    fn mismatched_tag_reports_line_and_column() {
        let e = err("<robot>\n  <link>\n  </lnk>\n</robot>");
        assert_eq!(e.pos, Pos { line: 3, column: 3 });
        assert!(
            e.message.contains("</lnk>") && e.message.contains("<link>"),
            "{}",
            e.message
        );
    }

    #[test]
    fn malformed_documents() {
        for (doc, line) in [
            ("", 1),
            ("   \n  ", 2),
            ("<robot", 1),
            ("<robot name=\"a>", 1),
            ("<robot name=a/>", 1),
            ("<robot name=\"a\" name=\"b\"/>", 1),
            ("<robot>\n<link name=\"a\"\n", 2),
            ("<robot/><robot/>", 1),
            ("<robot>&nbsp;</robot>", 1),
            ("<robot>\n<!-- x </robot>", 2),
            ("text<robot/>", 1),
            ("<robot>\n\n</robot>\n</x>", 4),
            ("<1robot/>", 1),
            ("<robot a=\"<\"/>", 1),
            ("<robot></robot >x", 1),
            ("<robot a=\"1\"b=\"2\"/>", 1),
            ("<robot>\n<link name=\"a\"\n<joint/></robot>", 2),
            ("<robot>\n<link>\n</link\n<x/></robot>", 4),
            ("<robot>\n<link name=\"a\"\n  mass=\"1\" name=\"b\"/></robot>", 3),
            ("<robot>\n</>", 2),
        ] {
            let e = err(doc);
            assert_eq!(e.pos.line, line, "{doc:?}: {e:?}");
        }
    }

    #[test]
    fn depth_is_bounded() {
        let deep = "<a>".repeat(MAX_DEPTH + 1);
        assert!(err(&deep).message.contains("nested"));
    }

    #[test]
    fn escaped_values_read_back_unchanged() {
        for value in ["a\"b", "<&>'", "line\nfeed\ttab\rreturn", "é  x"] {
            let doc = format!("<robot name=\"{}\"/>", escape(value));
            let root = parse(&doc).unwrap();
            assert_eq!(root.attr("name").unwrap().value, value, "{doc}");
        }
        // Literal white space in a value is normalised to spaces (XML 1.0 §3.3.3).
        let root = parse("<robot name=\"a\tb\nc\"/>").unwrap();
        assert_eq!(root.attr("name").unwrap().value, "a b c");
    }
}
