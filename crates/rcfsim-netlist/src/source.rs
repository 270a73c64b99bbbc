//! Source files, positions ([`Span`]) and the [`SourceMap`] that turns a
//! position back into a file path and the text of its line.

use std::io;
use std::path::{Path, PathBuf};

/// Identifies one file of a [`SourceMap`] (the deck or an included file).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FileId(u32);

impl FileId {
    /// Position of the file in its [`SourceMap`], in the order files were added.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// A position in a source file: 1-based line and column. Columns count
/// characters (not bytes) of the physical line, a tab counting as one.
/// Both are 32-bit (every value of a deck carries a span); beyond, they
/// saturate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Span {
    /// The file.
    pub file: FileId,
    /// Line, from 1.
    pub line: u32,
    /// Column, from 1.
    pub col: u32,
}

/// `n` as a line or column number, saturating.
fn narrow(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

impl Span {
    /// A span at `line`, `col` of `file`.
    pub fn new(file: FileId, line: usize, col: usize) -> Self {
        Span {
            file,
            line: narrow(line),
            col: narrow(col),
        }
    }

    /// The same line, `n` columns further right.
    pub fn shifted(self, n: usize) -> Self {
        Span {
            col: self.col.saturating_add(narrow(n)),
            ..self
        }
    }
}

/// One source file: its path (as given or as resolved for an include) and
/// its text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SourceFile {
    /// Path, used in messages and to resolve the file's `.include`s.
    pub path: PathBuf,
    /// Full text.
    pub text: String,
}

impl SourceFile {
    /// A file from a path and its text.
    pub fn new(path: impl Into<PathBuf>, text: impl Into<String>) -> Self {
        SourceFile {
            path: path.into(),
            text: text.into(),
        }
    }

    /// Read a file from disk. Bytes that are not UTF-8 (a Latin-1 `µ` in an
    /// old deck's comment) become U+FFFD rather than failing the read.
    pub fn read(path: impl Into<PathBuf>) -> io::Result<Self> {
        let path = path.into();
        let bytes = std::fs::read(&path)?;
        let text = String::from_utf8(bytes).unwrap_or_else(|e| String::from_utf8_lossy(e.as_bytes()).into_owned());
        Ok(SourceFile { path, text })
    }

    /// Text of line `line` (1-based) without its line ending, if it exists.
    pub fn line(&self, line: usize) -> Option<&str> {
        self.text.lines().nth(line.checked_sub(1)?)
    }
}

/// Every file read while parsing one deck, addressed by [`FileId`].
#[derive(Debug, Clone, Default)]
pub struct SourceMap {
    files: Vec<SourceFile>,
}

impl SourceMap {
    /// An empty map.
    pub fn new() -> Self {
        SourceMap::default()
    }

    /// Add a file and return its id. A leading byte-order mark is dropped so
    /// that columns count from the first visible character.
    pub fn add(&mut self, mut file: SourceFile) -> FileId {
        if let Some(rest) = file.text.strip_prefix('\u{feff}') {
            file.text = rest.to_string();
        }
        self.files.push(file);
        FileId(narrow(self.files.len() - 1))
    }

    /// The file `id`, or `None` for an id of another map.
    pub fn get(&self, id: FileId) -> Option<&SourceFile> {
        self.files.get(id.index())
    }

    /// Every file, in the order they were added (the deck first).
    pub fn files(&self) -> impl Iterator<Item = &SourceFile> {
        self.files.iter()
    }

    /// Path of file `id`.
    pub fn path(&self, id: FileId) -> Option<&Path> {
        self.get(id).map(|f| f.path.as_path())
    }

    /// Text of line `line` (1-based) of file `id`, without its line ending.
    pub fn line(&self, id: FileId, line: usize) -> Option<&str> {
        self.get(id)?.line(line)
    }

    /// Text of the line `span` points into.
    pub fn line_at(&self, span: Span) -> Option<&str> {
        self.line(span.file, span.line as usize)
    }

    /// `PATH:LINE:COL` for `span` (`<unknown>` for a foreign file id).
    pub fn location(&self, span: Span) -> String {
        let path = self
            .path(span.file)
            .map_or_else(|| "<unknown>".to_string(), |p| p.display().to_string());
        format!("{path}:{}:{}", span.line, span.col)
    }

    /// Number of files.
    pub fn len(&self) -> usize {
        self.files.len()
    }

    /// True when no file was added.
    pub fn is_empty(&self) -> bool {
        self.files.is_empty()
    }

    /// The files with their ids, in the order they were added (the deck
    /// first, then its includes in reading order).
    pub fn iter(&self) -> impl Iterator<Item = (FileId, &SourceFile)> {
        self.files.iter().enumerate().map(|(i, f)| (FileId(narrow(i)), f))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_locations_and_bom() {
        let mut map = SourceMap::new();
        let id = map.add(SourceFile::new("deck.cir", "\u{feff}title\r\nR1 a b 1\n\nC1 b 0 1u"));
        assert_eq!(map.line(id, 1), Some("title"));
        assert_eq!(map.line(id, 2), Some("R1 a b 1"));
        assert_eq!(map.line(id, 3), Some(""));
        assert_eq!(map.line(id, 4), Some("C1 b 0 1u"));
        assert_eq!(map.line(id, 5), None);
        assert_eq!(map.line(id, 0), None);
        assert_eq!(map.location(Span::new(id, 2, 7)), "deck.cir:2:7");
        assert_eq!(map.path(id), Some(Path::new("deck.cir")));
        let other = SourceMap::new();
        assert_eq!(other.line(id, 1), None);
        assert_eq!(other.location(Span::new(id, 1, 1)), "<unknown>:1:1");
    }
}
