//! Source positions of the keys of a TOML document, for error messages.

use super::{Origin, SceneError};
use toml::de::{DeTable, DeValue};

/// Byte offsets of line starts plus the spanned parse tree of a document.
pub(crate) struct SpanIndex<'a> {
    file: String,
    line_starts: Vec<usize>,
    root: DeTable<'a>,
}

impl<'a> SpanIndex<'a> {
    /// Parses `text`; a syntax error is reported with its position.
    pub(crate) fn parse(text: &'a str, file: &str) -> Result<Self, SceneError> {
        let mut line_starts = vec![0];
        line_starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        let partial = SpanIndex { file: file.to_string(), line_starts, root: DeTable::default() };
        match DeTable::parse(text) {
            Ok(root) => Ok(SpanIndex { root: root.into_inner(), ..partial }),
            Err(e) => Err(SceneError::Syntax {
                origin: partial.origin_of_range(e.span()),
                message: e.message().trim().to_string(),
            }),
        }
    }

    /// `file:line:col` of a byte offset.
    fn origin_at(&self, offset: usize) -> Origin {
        let line = match self.line_starts.binary_search(&offset) {
            Ok(i) => i,
            Err(i) => i.saturating_sub(1),
        };
        Origin::File { file: self.file.clone(), line: line + 1, col: offset - self.line_starts[line] + 1 }
    }

    /// Position of a byte range's start, or the whole file when unknown.
    pub(crate) fn origin_of_range(&self, span: Option<std::ops::Range<usize>>) -> Origin {
        match span {
            Some(r) => self.origin_at(r.start),
            None => Origin::WholeFile(self.file.clone()),
        }
    }

    /// Position of the key (or array element) at a dotted path such as `obstacles.0.xp`. Falls back
    /// to the deepest existing parent, then to the whole file.
    pub(crate) fn origin_of_field(&self, path: &str) -> Origin {
        let mut best: Option<usize> = None;
        let mut table: Option<&DeTable<'a>> = Some(&self.root);
        let mut value: Option<&DeValue<'a>> = None;
        for seg in path.split('.').filter(|s| !s.is_empty()) {
            if let Some(t) = table.take() {
                let Some((k, v)) = t.iter().find(|(k, _)| k.get_ref().as_ref() == seg) else { break };
                best = Some(k.span().start);
                value = Some(v.get_ref());
            } else if let Some(DeValue::Array(a)) = value {
                let Ok(i) = seg.parse::<usize>() else { break };
                let Some(item) = a.get(i) else { break };
                best = Some(item.span().start);
                value = Some(item.get_ref());
            } else {
                break;
            }
            table = match value {
                Some(DeValue::Table(t)) => Some(t),
                _ => None,
            };
        }
        match best {
            Some(off) => self.origin_at(off),
            None => Origin::WholeFile(self.file.clone()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_nested_keys_and_array_items() {
        let text = "a = 1\n[b]\nc = [1, 2,\n  3]\n[[d]]\ne = 5\n[[d]]\ne = 6\n";
        let s = SpanIndex::parse(text, "f.toml").unwrap();
        assert_eq!(s.origin_of_field("a").to_string(), "f.toml:1:1");
        assert_eq!(s.origin_of_field("b.c").to_string(), "f.toml:3:1");
        assert_eq!(s.origin_of_field("b.c.2").to_string(), "f.toml:4:3");
        assert_eq!(s.origin_of_field("d.1.e").to_string(), "f.toml:8:1");
        // Unknown leaf: the deepest existing parent.
        assert_eq!(s.origin_of_field("b.zz").to_string(), "f.toml:2:2");
    }

    #[test]
    fn syntax_errors_have_positions() {
        let Err(SceneError::Syntax { origin, .. }) = SpanIndex::parse("a = 1\nb = = 2\n", "g.toml") else {
            panic!("expected a syntax error")
        };
        match origin {
            Origin::File { line, .. } => assert_eq!(line, 2),
            o => panic!("{o}"),
        }
    }
}
