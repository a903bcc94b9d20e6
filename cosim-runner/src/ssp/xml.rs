//! A small element tree of an SSP XML file (`SystemStructure.ssd`, `.ssv`) read with
//! quick-xml: local names (namespace prefixes dropped), attributes, children and the line of
//! each element, for errors located as `file:line`.

use quick_xml::events::{BytesStart, Event};
use quick_xml::{Reader, XmlVersion};

/// Deepest nesting read (as for model descriptions).
const MAX_DEPTH: usize = 256;

/// One element.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Node {
    /// Local name (`Component` for `ssd:Component`).
    pub name: String,
    /// `(local name, normalized value with entities resolved)` of each attribute, in document
    /// order.
    pub attributes: Vec<(String, String)>,
    /// The child elements, in document order (text is dropped).
    pub children: Vec<Node>,
    /// 1-based line of the start tag.
    pub line: usize,
}

impl Node {
    /// The attribute `key`.
    pub fn attribute(&self, key: &str) -> Option<&str> {
        self.attributes
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// The children called `name`.
    pub fn children<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Node> + 'a {
        self.children.iter().filter(move |c| c.name == name)
    }

    /// The first child called `name`.
    pub fn child(&self, name: &str) -> Option<&Node> {
        self.children.iter().find(|c| c.name == name)
    }
}

/// Why a text is not well-formed XML, at `line`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct XmlError {
    /// The line (one-based) where the parser stopped.
    pub line: usize,
    /// What is wrong: quick-xml's message (naming the element or attribute where known), a
    /// nesting too deep, a second root, an unclosed element or no root.
    pub message: String,
}

fn to_usize(offset: u64) -> usize {
    usize::try_from(offset).unwrap_or(usize::MAX)
}

fn element(tag: &BytesStart<'_>, line: usize) -> Result<Node, XmlError> {
    let name = tag.local_name().as_ref().to_owned();
    let mut attributes = Vec::new();
    for attr in tag.attributes() {
        let attr = attr.map_err(|e| XmlError {
            line,
            message: format!("in <{name}>: {e}"),
        })?;
        let key = attr.key.local_name().as_ref().to_owned();
        let value = attr
            .normalized_value(XmlVersion::Implicit1_0)
            .map_err(|e| XmlError {
                line,
                message: format!("attribute {key} of <{name}>: {e}"),
            })?;
        attributes.push((key, value.into_owned()));
    }
    Ok(Node {
        name,
        attributes,
        children: Vec::new(),
        line,
    })
}

/// The root element of `text`.
pub fn parse(text: &str) -> Result<Node, XmlError> {
    let line_starts: Vec<usize> = std::iter::once(0)
        .chain(text.match_indices('\n').map(|(i, _)| i + 1))
        .collect();
    let line = |offset: usize| line_starts.partition_point(|&start| start <= offset);
    let mut reader = Reader::from_str(text);
    reader.config_mut().check_end_names = true;
    let mut stack: Vec<Node> = Vec::new();
    let mut root = None;
    loop {
        let start = to_usize(reader.buffer_position());
        let event = reader.read_event().map_err(|e| XmlError {
            line: line(to_usize(reader.error_position())),
            message: e.to_string(),
        })?;
        // The tag starts after any whitespace the reader consumed before it.
        let at = start + text[start.min(text.len())..].len()
            - text[start.min(text.len())..].trim_start().len();
        let (tag, empty) = match &event {
            Event::Start(tag) => (tag, false),
            Event::Empty(tag) => (tag, true),
            Event::End(_) => {
                if let Some(node) = stack.pop() {
                    match stack.last_mut() {
                        Some(parent) => parent.children.push(node),
                        None => root = Some(node),
                    }
                }
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        if stack.len() >= MAX_DEPTH {
            return Err(XmlError {
                line: line(at),
                message: format!("elements nest deeper than {MAX_DEPTH} levels"),
            });
        }
        let node = element(tag, line(at))?;
        if root.is_some() && stack.is_empty() {
            return Err(XmlError {
                line: line(at),
                message: "more than one root element".into(),
            });
        }
        if empty {
            match stack.last_mut() {
                Some(parent) => parent.children.push(node),
                None => root = Some(node),
            }
        } else {
            stack.push(node);
        }
    }
    if let Some(open) = stack.last() {
        return Err(XmlError {
            line: open.line,
            message: format!("<{}> is not closed", open.name),
        });
    }
    root.ok_or(XmlError {
        line: 1,
        message: "no root element".into(),
    })
}

/// `text` escaped for an XML attribute value or text.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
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

    #[test]
    fn elements_attributes_and_lines() {
        let root =
            parse("<?xml version=\"1.0\"?>\n<a:R x=\"1\">\n  <a:C n=\"&amp;\"/>\n  <C/>\n</a:R>\n")
                .unwrap();
        assert_eq!(root.name, "R");
        assert_eq!(root.line, 2);
        assert_eq!(root.attribute("x"), Some("1"));
        let children: Vec<&Node> = root.children("C").collect();
        assert_eq!(children.len(), 2);
        assert_eq!(children[0].attribute("n"), Some("&"));
        assert_eq!(children[0].line, 3);
        assert_eq!(children[1].line, 4);
    }

    #[test]
    fn broken_xml_is_located() {
        let e = parse("<R>\n<C>\n</R>").unwrap_err();
        assert_eq!(e.line, 3, "{e:?}");
        let escaped = escape("a\"b<c>&\n");
        assert_eq!(
            parse(&format!("<R v=\"{escaped}\"/>"))
                .unwrap()
                .attribute("v"),
            Some("a\"b<c>&\n")
        );
    }
}
