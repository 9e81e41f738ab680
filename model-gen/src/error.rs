//! Errors of the generator, and diagnostics that point into a topology file.

use std::fmt;
use std::ops::Range;
use std::path::PathBuf;

/// One problem in a topology file, with where it is and what to write instead.
#[derive(Clone, PartialEq, Eq)]
pub struct Diagnostic {
    /// The file, as named to the generator.
    pub file: String,
    /// 1-based line of the start of the offending text.
    pub line: usize,
    /// 1-based column (in characters) of the start of the offending text.
    pub column: usize,
    /// What is wrong.
    pub message: String,
    /// What to write instead, if the generator knows.
    pub help: Option<String>,
    /// The source line, for the excerpt: at most [`EXCERPT`] characters of
    /// it around the offending text, `…` where it is cut.
    source_line: String,
    /// Characters of the excerpt before the underline.
    lead: usize,
    /// Length of the underline, in characters (at least 1).
    width: usize,
}

/// The most characters of a source line a diagnostic shows: a line of 40 MB
/// is not echoed whole.
pub const EXCERPT: usize = 120;

impl Diagnostic {
    /// A diagnostic for the bytes `span` of `source`.
    pub fn new(file: &str, source: &str, span: Range<usize>, message: impl Into<String>) -> Self {
        let start = floor_char_boundary(source, span.start.min(source.len()));
        let end = floor_char_boundary(source, span.end.clamp(start, source.len()));
        let line_start = source[..start].rfind('\n').map_or(0, |i| i + 1);
        let line_end = source[start..].find('\n').map_or(source.len(), |i| start + i);
        let line = source[..start].matches('\n').count() + 1;
        let column = source[line_start..start].chars().count() + 1;
        let width = source[start..end.min(line_end)].chars().count().max(1);
        let (source_line, lead, width) = excerpt(source[line_start..line_end].trim_end_matches('\r'), column - 1, width);
        Diagnostic { file: file.to_owned(), line, column, message: message.into(), help: None, source_line, lead, width }
    }

    /// Adds the hint of what to write instead.
    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }
}

/// The line as shown, the characters before the underline in it and the
/// underline's length: the whole line if it is short, else [`EXCERPT`]
/// characters from a little before the offending text, cut with `…`.
fn excerpt(line: &str, lead: usize, width: usize) -> (String, usize, usize) {
    let chars = line.chars().count();
    if chars <= EXCERPT {
        return (line.to_owned(), lead, width);
    }
    let from = lead.saturating_sub(EXCERPT / 4);
    let to = (from + EXCERPT).min(chars);
    let before = lead - from;
    let mut shown: String = line.chars().skip(from).take(to - from).collect();
    if from > 0 {
        shown.insert(0, '…');
    }
    if to < chars {
        shown.push('…');
    }
    (shown, before + usize::from(from > 0), width.min(to - from - before).max(1))
}

fn floor_char_boundary(s: &str, mut i: usize) -> usize {
    while i > 0 && !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

impl fmt::Display for Diagnostic {
    /// Rendered as the Rust compiler renders its errors:
    ///
    /// ```text
    /// error: unknown parent `forarm` of body `hand`
    ///   --> models/arm.toml:12:10
    ///    |
    /// 12 | parent = "forarm"
    ///    |          ^^^^^^^^
    ///    = help: did you mean `forearm`?
    /// ```
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let num = self.line.to_string();
        let pad = " ".repeat(num.len());
        writeln!(f, "error: {}", self.message)?;
        writeln!(f, "{pad}--> {}:{}:{}", self.file, self.line, self.column)?;
        writeln!(f, "{pad} |")?;
        writeln!(f, "{num} | {}", self.source_line)?;
        let lead: String = self.source_line.chars().take(self.lead).map(|c| if c == '\t' { '\t' } else { ' ' }).collect();
        write!(f, "{pad} | {lead}{}", "^".repeat(self.width))?;
        if let Some(h) = &self.help {
            write!(f, "\n{pad} = help: {h}")?;
        }
        Ok(())
    }
}

impl fmt::Debug for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self, f)
    }
}

/// Everything that can go wrong while generating.
#[derive(thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The topology file has mistakes; every one found is listed.
    #[error("{}", render_all(.0))]
    Invalid(Vec<Diagnostic>),
    /// A file could not be read or written.
    #[error("{action} `{}`: {source}", path.display())]
    Io {
        /// What was being done (`cannot read`, `cannot write`).
        action: &'static str,
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The derived expressions hold a number that is not finite (a division by
    /// a literal zero, for example).
    #[error("{0}")]
    NonFinite(String),
    /// A setting of the builder is missing or wrong.
    #[error("{0}")]
    Config(String),
    /// A URDF that cannot be read or holds what the generator does not support.
    #[error("error: {0}")]
    Urdf(#[from] crate::urdf::UrdfError),
    /// Two topology files of one build name their models alike, so both would
    /// be written to the same `<name>.rs` and the last would silently win.
    #[error(
        "error: `{first}` and `{second}` both define the model `{model}`, and both would be written to `{}`\n  = help: give one of the two models another `name`",
        path.display()
    )]
    SameModelName {
        /// The models' name.
        model: String,
        /// The file generated first, as named to the generator.
        first: String,
        /// The file generated second.
        second: String,
        /// The output file both would write.
        path: PathBuf,
    },
    /// The emitted Rust did not parse: a bug of the generator, please report it.
    #[error("internal error: the generated code of `{model}` does not parse ({message})")]
    Emit {
        /// The model.
        model: String,
        /// The parser's message.
        message: String,
    },
}

/// Rendered with `Display`, so that `fn main() -> Result<(), model_gen::Error>`
/// in a build script prints the readable message.
impl fmt::Debug for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self, f)
    }
}

fn render_all(d: &[Diagnostic]) -> String {
    let mut s = String::new();
    for (i, x) in d.iter().enumerate() {
        if i > 0 {
            s.push_str("\n\n");
        }
        s.push_str(&x.to_string());
    }
    if d.len() > 1 {
        s.push_str(&format!("\n\n{} errors in the topology file", d.len()));
    }
    s
}

impl Error {
    /// The diagnostics, if the error is about the topology file.
    pub fn diagnostics(&self) -> &[Diagnostic] {
        match self {
            Error::Invalid(d) => d,
            _ => &[],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Diagnostic;

    /// A long line is shown as an excerpt around the offending text, the
    /// underline under it; the column stays the file's.
    #[test]
    fn a_long_line_is_cut_around_the_mistake() {
        let src = format!("x = \"{}$ {}\"\n", "l+".repeat(100_000), "l+".repeat(100_000));
        let at = src.find('$').unwrap();
        let d = Diagnostic::new("f.toml", &src, at..at + 1, "unexpected character `$`");
        let text = d.to_string();
        assert!(text.len() < 600, "{} bytes", text.len());
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[1], format!(" --> f.toml:1:{}", at + 1));
        let (shown, caret) = (lines[3].split_once(" | ").unwrap().1, lines[4].split_once(" | ").unwrap().1);
        assert!(shown.starts_with('…') && shown.ends_with('…'), "{shown}");
        assert_eq!(shown.chars().nth(caret.len() - 1), Some('$'), "the caret under the `$`:\n{shown}\n{caret}");
        let short = Diagnostic::new("f.toml", "a = $\n", 4..5, "x").to_string();
        assert!(short.contains("1 | a = $\n  |     ^"), "{short}");
    }

    #[test]
    fn renders_line_column_and_underline() {
        let src = "a = 1\nparent = \"forarm\"\n";
        let start = src.find("\"forarm\"").unwrap();
        let d = Diagnostic::new("m.toml", src, start..start + 8, "unknown parent `forarm`").with_help("did you mean `forearm`?");
        assert_eq!((d.line, d.column), (2, 10));
        assert_eq!(
            d.to_string(),
            "error: unknown parent `forarm`\n --> m.toml:2:10\n  |\n2 | parent = \"forarm\"\n  |          ^^^^^^^^\n  = help: did you mean `forearm`?"
        );
    }
}
