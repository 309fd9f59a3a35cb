//! Scenes from JSON text (the built-in scenes in `assets/scenes/`, and `--scene file.json`),
//! with errors that name the field at fault (`camera.lens.radius`, `surfaces[3].albedo`).

use super::scene::Scene;
use crate::error::{Error, Result};

impl Scene {
    /// Parses and validates a scene; `source` (a file name) starts every error message, which
    /// names the field at fault and what was wrong with it.
    pub fn from_json(text: &str, source: &str) -> Result<Scene> {
        let scene: Scene = serde_json::from_str(text).map_err(|e| {
            let mut path = field_at(text, e.line(), e.column());
            if e.to_string().starts_with("missing field") {
                // Reported at the end of the object that lacks it: the last key read there
                // is a sibling, not the object.
                path.pop();
            }
            let at = if path.is_empty() {
                String::new()
            } else {
                format!("field {}: ", join(&path))
            };
            Error::file(source, format!("not a scene: {at}{e}"))
        })?;
        scene
            .validate()
            .map_err(|e| Error::file(source, e.to_string()))?;
        Ok(scene)
    }
}

/// One open JSON container while scanning.
enum Open {
    /// An object and the key whose value is being read (`None` before the first key).
    Object(Option<String>),
    /// An array and the index of the element being read.
    Array(usize),
}

/// The path of the value at `line`:`column` (1-based, as serde_json reports them) of the JSON
/// `text`: the keys and indices (`"[2]"`) of the containers open there. Empty at the top.
fn field_at(text: &str, line: usize, column: usize) -> Vec<String> {
    let mut stack: Vec<Open> = Vec::new();
    let mut expect_key = false;
    let (mut l, mut c) = (1usize, 0usize);
    let mut chars = text.chars();
    while let Some(ch) = chars.next() {
        if ch == '\n' {
            l += 1;
            c = 0;
        } else {
            c += 1;
        }
        if l > line || (l == line && c >= column) {
            break;
        }
        match ch {
            '{' => {
                stack.push(Open::Object(None));
                expect_key = true;
            }
            '[' => stack.push(Open::Array(0)),
            '}' | ']' => {
                stack.pop();
                expect_key = false;
            }
            ',' => match stack.last_mut() {
                Some(Open::Array(i)) => *i += 1,
                Some(Open::Object(_)) => expect_key = true,
                None => {}
            },
            '"' => {
                let mut word = String::new();
                let mut escaped = false;
                for s in chars.by_ref() {
                    c += 1;
                    match (escaped, s) {
                        (true, _) => {
                            word.push(s);
                            escaped = false;
                        }
                        (false, '\\') => escaped = true,
                        (false, '"') => break,
                        (false, _) => word.push(s),
                    }
                }
                if expect_key {
                    if let Some(Open::Object(key)) = stack.last_mut() {
                        *key = Some(word);
                    }
                    expect_key = false;
                }
            }
            _ => {}
        }
    }
    stack
        .into_iter()
        .filter_map(|open| match open {
            Open::Object(key) => key,
            Open::Array(i) => Some(format!("[{i}]")),
        })
        .collect()
}

/// `["a", "b", "[2]", "c"]` as `a.b[2].c`.
fn join(path: &[String]) -> String {
    let mut text = String::new();
    for part in path {
        if !text.is_empty() && !part.starts_with('[') {
            text.push('.');
        }
        text.push_str(part);
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_path_names_the_keys_and_indices_open_at_a_position() {
        let text = "{\"a\": {\"b\": [1, {\"c\": x}]}}";
        let col = text.find('x').unwrap() + 1;
        assert_eq!(join(&field_at(text, 1, col)), "a.b[1].c");
        assert!(field_at(text, 1, 1).is_empty());
        let text = "{\n  \"s\\\"q\": 1,\n  \"k\": [\n    0,\n    2\n  ]\n}";
        assert_eq!(join(&field_at(text, 5, 5)), "k[1]");
    }
}
