//! Where a JSON path (`symbols[2].grounding.mean[1]`) lies in a JSON text, so that a
//! validation error found after deserializing can still name a line and column.
//!
//! serde_json keeps no spans, and the model is validated on the typed value, so the
//! position is recovered by walking the (already parsed, hence valid) text along the path.
//! The walk is iterative with no recursion, so a hostile nesting depth costs nothing
//! beyond one pass.

/// One step of a path: an object member or an array element.
#[derive(Debug, PartialEq, Eq)]
enum Step {
    Key(String),
    Index(usize),
}

/// Splits `a.b[2][0].c` into its steps; `None` when the path is malformed.
fn steps(path: &str) -> Option<Vec<Step>> {
    let mut out = Vec::new();
    let mut rest = path;
    while !rest.is_empty() {
        if let Some(r) = rest.strip_prefix('[') {
            let end = r.find(']')?;
            out.push(Step::Index(r[..end].parse().ok()?));
            rest = &r[end + 1..];
        } else {
            let r = rest.strip_prefix('.').unwrap_or(rest);
            let end = r.find(['.', '[']).unwrap_or(r.len());
            if end == 0 {
                return None;
            }
            out.push(Step::Key(r[..end].to_string()));
            rest = &r[end..];
        }
    }
    Some(out)
}

/// A cursor over the bytes of a JSON text.
struct Cursor<'a> {
    b: &'a [u8],
    i: usize,
}

impl Cursor<'_> {
    fn ws(&mut self) {
        while self.i < self.b.len() && matches!(self.b[self.i], b' ' | b'\t' | b'\n' | b'\r') {
            self.i += 1;
        }
    }

    fn peek(&self) -> Option<u8> {
        self.b.get(self.i).copied()
    }

    fn eat(&mut self, c: u8) -> Option<()> {
        self.ws();
        (self.peek()? == c).then(|| self.i += 1)
    }

    /// Reads a string starting at `"`, returning its raw contents (escapes kept as
    /// written, which is enough to compare with the plain member names of a model).
    fn string(&mut self) -> Option<&[u8]> {
        self.eat(b'"')?;
        let start = self.i;
        while self.i < self.b.len() {
            match self.b[self.i] {
                b'\\' => self.i += 2,
                b'"' => {
                    let s = &self.b[start..self.i];
                    self.i += 1;
                    return Some(s);
                }
                _ => self.i += 1,
            }
        }
        None
    }

    /// Skips one value of any depth (iteratively).
    fn skip_value(&mut self) -> Option<()> {
        self.ws();
        let mut depth = 0usize;
        loop {
            match self.peek()? {
                b'"' => {
                    self.string()?;
                }
                b'{' | b'[' => {
                    depth += 1;
                    self.i += 1;
                }
                b'}' | b']' => {
                    depth = depth.checked_sub(1)?;
                    self.i += 1;
                }
                b',' | b':' if depth > 0 => self.i += 1,
                c if c.is_ascii_whitespace() => self.i += 1,
                _ => {
                    // A scalar: runs up to the next delimiter.
                    while self.i < self.b.len()
                        && !matches!(self.b[self.i], b',' | b'}' | b']' | b':')
                        && !self.b[self.i].is_ascii_whitespace()
                    {
                        self.i += 1;
                    }
                }
            }
            if depth == 0 {
                return Some(());
            }
        }
    }

    /// Moves to the value of member `key` of the object starting here.
    fn member(&mut self, key: &str) -> Option<()> {
        self.eat(b'{')?;
        loop {
            self.ws();
            if self.peek()? == b'}' {
                return None;
            }
            let name = self.string()?;
            let found = name == key.as_bytes();
            self.eat(b':')?;
            if found {
                self.ws();
                return Some(());
            }
            self.skip_value()?;
            self.ws();
            if self.peek()? == b',' {
                self.i += 1;
            }
        }
    }

    /// Moves to element `n` of the array starting here.
    fn element(&mut self, n: usize) -> Option<()> {
        self.eat(b'[')?;
        for _ in 0..n {
            self.ws();
            if self.peek()? == b']' {
                return None;
            }
            self.skip_value()?;
            self.eat(b',')?;
        }
        self.ws();
        (self.peek()? != b']').then_some(())
    }
}

/// The 1-based line and column (in characters) of byte offset `at` in `text`.
pub(crate) fn line_col(text: &[u8], at: usize) -> (usize, usize) {
    let before = &text[..at.min(text.len())];
    let line = before.iter().filter(|&&c| c == b'\n').count() + 1;
    let line_start = before
        .iter()
        .rposition(|&c| c == b'\n')
        .map_or(0, |p| p + 1);
    let col = String::from_utf8_lossy(&before[line_start..])
        .chars()
        .count()
        + 1;
    (line, col)
}

/// The 1-based line and column where the value at `path` starts in the JSON `text`, if
/// the path can be followed.
pub(crate) fn locate(text: &str, path: &str) -> Option<(usize, usize)> {
    let mut c = Cursor {
        b: text.as_bytes(),
        i: 0,
    };
    for step in steps(path)? {
        match step {
            Step::Key(k) => c.member(&k)?,
            Step::Index(n) => c.element(n)?,
        }
    }
    c.ws();
    Some(line_col(c.b, c.i))
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "{\n \"a\": [1, {\"b\": \"x\\\"]\"}, [2, 3]],\n \"c\": {\"d\": null}\n}";

    #[test]
    fn paths_are_found() {
        assert_eq!(locate(TEXT, "a"), Some((2, 7)));
        assert_eq!(locate(TEXT, "a[0]"), Some((2, 8)));
        assert_eq!(locate(TEXT, "a[1].b"), Some((2, 17)));
        assert_eq!(locate(TEXT, "a[2][1]"), Some((2, 30)));
        assert_eq!(locate(TEXT, "c.d"), Some((3, 13)));
    }

    #[test]
    fn missing_paths_are_none() {
        assert_eq!(locate(TEXT, "a[3]"), None);
        assert_eq!(locate(TEXT, "z"), None);
        assert_eq!(locate(TEXT, "c.d.e"), None);
        assert_eq!(locate(TEXT, "a[x]"), None);
        assert_eq!(locate("", "a"), None);
    }

    #[test]
    fn deep_nesting_is_walked_without_recursion() {
        let deep = format!(
            "{{\"q\": {}{}, \"r\": 1}}",
            "[".repeat(200_000),
            "]".repeat(200_000)
        );
        assert_eq!(locate(&deep, "r"), Some((1, deep.len() - 1)));
    }
}
