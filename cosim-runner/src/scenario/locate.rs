//! The key path (`checks.tolerances.decrease`, `connections[3]`) of a position in a JSON text,
//! to name the value at fault from serde_json's line and column.

enum Frame {
    Object {
        key: Option<String>,
        expect_key: bool,
    },
    Array {
        index: usize,
    },
}

/// The key path of the innermost value containing the 1-based `line` and `column`; `None` at
/// the top level or when the position is outside the text.
pub fn key_path(text: &str, line: usize, column: usize) -> Option<String> {
    let line_start = if line <= 1 {
        0
    } else {
        text.match_indices('\n').nth(line - 2)?.0 + 1
    };
    let mut end = (line_start + column).min(text.len());
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    // A closing bracket at the position itself was only peeked at: the value at fault is
    // still inside it.
    if end > 0 && matches!(text.as_bytes()[end - 1], b'}' | b']') {
        end -= 1;
    }
    let mut frames: Vec<Frame> = Vec::new();
    let mut chars = text[..end].char_indices().peekable();
    while let Some((_, c)) = chars.next() {
        match c {
            '{' => frames.push(Frame::Object {
                key: None,
                expect_key: true,
            }),
            '[' => frames.push(Frame::Array { index: 0 }),
            '}' | ']' => {
                frames.pop();
            }
            ',' => match frames.last_mut() {
                Some(Frame::Object { expect_key, .. }) => *expect_key = true,
                Some(Frame::Array { index }) => *index += 1,
                None => {}
            },
            '"' => {
                let mut value = String::new();
                let mut escaped = false;
                for (_, c) in chars.by_ref() {
                    if escaped {
                        value.push(c);
                        escaped = false;
                    } else if c == '\\' {
                        escaped = true;
                    } else if c == '"' {
                        break;
                    } else {
                        value.push(c);
                    }
                }
                if let Some(Frame::Object { key, expect_key }) = frames.last_mut() {
                    if *expect_key {
                        *key = Some(value);
                        *expect_key = false;
                    }
                }
            }
            _ => {}
        }
    }
    let mut path = String::new();
    for frame in &frames {
        match frame {
            Frame::Object { key: Some(key), .. } => {
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(key);
            }
            Frame::Object { key: None, .. } => {}
            Frame::Array { index } => path.push_str(&format!("[{index}]")),
        }
    }
    (!path.is_empty()).then_some(path)
}

#[cfg(test)]
mod tests {
    use super::key_path;

    #[test]
    fn nested_objects_and_arrays() {
        let text = "{\"a\": {\"b\": [1, 2, \"x\"]}}";
        let column = text.find("\"x\"").unwrap() + 3;
        assert_eq!(key_path(text, 1, column).as_deref(), Some("a.b[2]"));
    }

    #[test]
    fn error_reported_at_a_closing_bracket() {
        let text = "{\"a\": {\"b\": \"x\"}}";
        assert_eq!(key_path(text, 1, text.len() - 1).as_deref(), Some("a.b"));
    }

    #[test]
    fn multibyte_text_does_not_split_a_character() {
        let text = "{\"é\": [1, 2]}";
        assert_eq!(key_path(text, 1, 3), None);
        assert_eq!(key_path(text, 1, 10).as_deref(), Some("é[1]"));
    }

    #[test]
    fn second_line_and_escaped_quotes() {
        let text = "{\"k\\\"\": 1,\n \"m\": true}";
        assert_eq!(key_path(text, 2, 10).as_deref(), Some("m"));
    }
}
