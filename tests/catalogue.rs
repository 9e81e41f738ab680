//! The error catalogue `docs/errors.md`, read as a list of cases to run.
//!
//! Each row of its tables is one way an input can be wrong: what is fed (a
//! command line, or a named test that feeds it), the exit status and what
//! the message must say. Two harnesses run it: `arm-dynamics/tests/errors.rs`
//! (the `driver-arm` rows) and `model-gen/tests/catalogue.rs` (the
//! `model-gen` rows); each includes this file with `#[path]`, since neither
//! crate may depend on the other's tests. Every row is run by one of them
//! ([`Entry::owner`]), and a row that is not in the catalogue's shape fails
//! both: the document cannot say more than the tests check.
//!
//! A command is split at spaces, with `'…'` for a value that holds spaces.
//! In it `@NAME` is a fresh copy of `docs/errors/NAME` in the row's own
//! scratch folder (`@NAME/REST` a path under it), `{tmp}` that folder, and a
//! last word `>/dev/full`, `>closed` or `2>closed` sends standard output to a
//! full disk, standard output to a pipe whose reader has gone, or standard
//! error to one.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// The repository's root (both harness crates sit one level below it).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("a crate of the workspace").to_path_buf()
}

/// How a row is fed.
#[derive(Clone, Debug, PartialEq)]
pub enum Feed {
    /// A command line: the program (`driver-arm` or `model-gen`) and its words.
    Command { program: String, words: Vec<String> },
    /// A test that feeds the input: its file (from the root) and function.
    Test { file: String, function: String },
}

/// One row of the catalogue.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    /// Its id, unique in the catalogue.
    pub id: String,
    /// The catalogue line it is on (1-based), for messages.
    pub line: usize,
    /// What is wrong, in words.
    pub what: String,
    /// How it is fed.
    pub feed: Feed,
    /// The exit status.
    pub status: i32,
    /// What the message must contain (all of them); empty for "(nothing)",
    /// where standard error must be empty.
    pub says: Vec<String>,
}

impl Entry {
    /// The crate whose harness runs the row: `model-gen` for its command and
    /// its tests, `arm-dynamics` for the rest.
    pub fn owner(&self) -> &'static str {
        match &self.feed {
            Feed::Command { program, .. } if program == "model-gen" => "model-gen",
            Feed::Test { file, .. } if file.starts_with("model-gen/") => "model-gen",
            _ => "arm-dynamics",
        }
    }
}

/// The code spans of a cell, in order (CommonMark: a run of n backticks
/// opens a span that the next run of exactly n closes; one space at each
/// end is dropped when both are there).
pub fn code_spans(cell: &str) -> Vec<String> {
    spans_and_rest(cell).0
}

/// The code spans of a cell and the text outside them.
fn spans_and_rest(cell: &str) -> (Vec<String>, String) {
    let mut rest = String::new();
    let b = cell.as_bytes();
    let run = |i: usize| b[i..].iter().take_while(|&&c| c == b'`').count();
    let (mut spans, mut i) = (Vec::new(), 0);
    while i < b.len() {
        if b[i] != b'`' {
            let next = cell[i..].find('`').map_or(cell.len(), |k| i + k);
            rest.push_str(&cell[i..next]);
            i = next;
            continue;
        }
        let n = run(i);
        let start = i + n;
        let mut j = start;
        let close = loop {
            if j >= b.len() {
                break None;
            }
            if b[j] == b'`' {
                let m = run(j);
                if m == n {
                    break Some(j);
                }
                j += m;
            } else {
                j += 1;
            }
        };
        let Some(end) = close else {
            rest.push_str(&cell[i..]);
            break;
        };
        let text = &cell[start..end];
        let text = if text.len() >= 2 && text.starts_with(' ') && text.ends_with(' ') { &text[1..text.len() - 1] } else { text };
        spans.push(text.to_string());
        i = end + n;
    }
    (spans, rest)
}

/// Splits a command at spaces, keeping `'…'` together.
pub fn words(command: &str) -> Result<Vec<String>, String> {
    let (mut out, mut word, mut quoted, mut any) = (Vec::new(), String::new(), false, false);
    for c in command.chars() {
        match c {
            '\'' => (quoted, any) = (!quoted, true),
            ' ' if !quoted => {
                if any {
                    out.push(std::mem::take(&mut word));
                    any = false;
                }
            }
            c => (word, any) = (word + &c.to_string(), true),
        }
    }
    if quoted {
        return Err(format!("an unclosed quote in `{command}`"));
    }
    if any {
        out.push(word);
    }
    Ok(out)
}

/// Reads the catalogue's rows: every table row after its header whose first
/// cell is an id. A row that is not in shape is an error naming its line.
pub fn parse(text: &str) -> Result<Vec<Entry>, String> {
    let mut entries: Vec<Entry> = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line_no = n + 1;
        let Some(row) = line.trim().strip_prefix('|').and_then(|r| r.strip_suffix('|')) else { continue };
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        if cells.first().is_some_and(|c| *c == "id" || c.starts_with('-')) {
            continue;
        }
        let at = |why: String| format!("docs/errors.md line {line_no}: {why}");
        let [id, what, fed, status, says] = cells[..] else {
            return Err(at(format!("a row needs 5 cells (id, what is wrong, fed by, exit, says), found {}", cells.len())));
        };
        if entries.iter().any(|e| e.id == id) {
            return Err(at(format!("the id `{id}` is used twice")));
        }
        let fed = match &code_spans(fed)[..] {
            [one] => one.clone(),
            _ => return Err(at(format!("`fed by` must be one code span, found `{fed}`"))),
        };
        let feed = match fed.strip_prefix("test ") {
            Some(test) => {
                let (file, function) = test.split_once("::").ok_or_else(|| at(format!("`{test}` is not FILE::FUNCTION")))?;
                Feed::Test { file: file.into(), function: function.into() }
            }
            None => {
                let mut w = words(&fed).map_err(at)?;
                if w.is_empty() || !matches!(w[0].as_str(), "driver-arm" | "model-gen") {
                    return Err(at(format!("`{fed}` runs neither driver-arm nor model-gen")));
                }
                let program = w.remove(0);
                Feed::Command { program, words: w }
            }
        };
        let status = status.parse().map_err(|_| at(format!("the exit status `{status}` is not a number")))?;
        let (spans, rest) = spans_and_rest(says);
        let nothing = spans.is_empty() && says == "(nothing)";
        if !nothing && (spans.is_empty() || !rest.trim().is_empty()) {
            return Err(at(format!(
                "`says` must be code spans (``…`` around a phrase with a backtick) or (nothing), found `{}` outside them",
                rest.trim()
            )));
        }
        entries.push(Entry { id: id.into(), line: line_no, what: what.into(), feed, status, says: spans });
    }
    Ok(entries)
}

/// The catalogue, read.
pub fn entries() -> Vec<Entry> {
    let path = root().join("docs/errors.md");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    parse(&text).unwrap_or_else(|e| panic!("{e}"))
}

/// What a run of a command showed.
pub struct Seen {
    /// The exit status (`None` if killed by a signal).
    pub status: Option<i32>,
    /// Standard error.
    pub stderr: String,
}

/// Runs a command row with `exe` in a fresh scratch folder `scratch`.
pub fn run(exe: &str, words: &[String], scratch: &Path) -> Seen {
    let _ = std::fs::remove_dir_all(scratch);
    std::fs::create_dir_all(scratch).unwrap();
    let mut args = Vec::new();
    let (mut stdout, mut stderr_closed) = (Stdio::null(), false);
    let mut stdout_closed = false;
    for w in words {
        match w.as_str() {
            ">/dev/full" => stdout = Stdio::from(std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap()),
            ">closed" => stdout_closed = true,
            "2>closed" => stderr_closed = true,
            _ => {
                let w = w.replace("{tmp}", &scratch.display().to_string());
                let w = match w.strip_prefix('@') {
                    Some(name) => {
                        // `@NAME/REST`: the copy of NAME, then REST (a path under a file).
                        let (name, rest) = name.split_once('/').map_or((name, None), |(n, r)| (n, Some(r)));
                        let copy = scratch.join(name);
                        std::fs::copy(root().join("docs/errors").join(name), &copy)
                            .unwrap_or_else(|e| panic!("the fixture docs/errors/{name}: {e}"));
                        rest.map_or(copy.clone(), |r| copy.join(r)).display().to_string()
                    }
                    None => w,
                };
                args.push(w);
            }
        }
    }
    let mut cmd = Command::new(exe);
    cmd.args(&args).current_dir(scratch).stdin(Stdio::null());
    cmd.stdout(if stdout_closed { Stdio::piped() } else { stdout });
    cmd.stderr(Stdio::piped());
    let mut child = cmd.spawn().unwrap();
    // The reader goes before the child can write: its first write meets a closed pipe.
    drop(child.stdout.take());
    if stderr_closed {
        drop(child.stderr.take());
    }
    let out = child.wait_with_output().unwrap();
    Seen { status: out.status.code(), stderr: String::from_utf8_lossy(&out.stderr).into_owned() }
}

/// Checks a test row: the test exists, is a `#[test]`, and its body holds
/// every phrase the catalogue says (so the test checks what the row claims).
pub fn check_test(e: &Entry, file: &str, function: &str) -> Result<(), String> {
    let path = root().join(file);
    let text = std::fs::read_to_string(&path).map_err(|err| format!("{}: {file}: {err}", e.id))?;
    let start = text.find(&format!("fn {function}(")).ok_or_else(|| format!("{}: {file} has no fn {function}", e.id))?;
    let before = &text[..start];
    let attrs = before.rsplit("\n\n").next().unwrap_or(before);
    if !attrs.contains("#[test]") {
        return Err(format!("{}: {file}::{function} is not a #[test]", e.id));
    }
    // The body ends at the first closing brace at the indentation of its `fn` line.
    let indent = &text[before.rfind('\n').map_or(0, |i| i + 1)..start];
    let end = format!("\n{indent}}}\n");
    let body = &text[start..text[start..].find(&end).map_or(text.len(), |at| start + at)];
    match e.says.iter().find(|s| !body.contains(s.as_str())) {
        Some(missing) => Err(format!("{}: {file}::{function} does not check `{missing}`", e.id)),
        None => Ok(()),
    }
}

/// Checks a command row's run against the row.
pub fn check_seen(e: &Entry, seen: &Seen) -> Result<(), String> {
    let mut wrong = Vec::new();
    if seen.status != Some(e.status) {
        wrong.push(format!("exit {:?}, the catalogue says {}", seen.status, e.status));
    }
    if e.says.is_empty() && !seen.stderr.is_empty() {
        wrong.push("standard error should be empty".to_string());
    }
    for s in &e.says {
        if !seen.stderr.contains(s.as_str()) {
            wrong.push(format!("the message lacks `{s}`"));
        }
    }
    if seen.stderr.contains("panicked") {
        wrong.push("it panicked".to_string());
    }
    match wrong.is_empty() {
        true => Ok(()),
        false => {
            Err(format!("{} (docs/errors.md line {}, {}): {}\n  stderr: {}", e.id, e.line, e.what, wrong.join("; "), seen.stderr.trim()))
        }
    }
}

/// Runs every row whose [`Entry::owner`] is `owner` (`exe` its binary) and
/// panics with all the rows that fail; there must be at least `least`.
pub fn check_all(owner: &str, exe: &str, least: usize) {
    let all = entries();
    let ours: Vec<_> = all.iter().filter(|e| e.owner() == owner).collect();
    assert!(ours.len() >= least, "the catalogue has only {} {owner} rows", ours.len());
    let scratch = std::env::temp_dir().join(format!("{owner}-errors-{}", std::process::id()));
    let mut failures = Vec::new();
    for e in &ours {
        let checked = match &e.feed {
            Feed::Command { words, .. } => check_seen(e, &run(exe, words, &scratch.join(&e.id))),
            Feed::Test { file, function } => check_test(e, file, function),
        };
        failures.extend(checked.err());
    }
    let _ = std::fs::remove_dir_all(&scratch);
    assert!(failures.is_empty(), "{} of {} rows fail:\n{}", failures.len(), ours.len(), failures.join("\n"));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn code_spans_follow_commonmark() {
        assert_eq!(code_spans("`a` and ``b `c` d``"), ["a", "b `c` d"]);
        assert_eq!(code_spans("`` `x` ``"), ["`x`"]);
        assert!(code_spans("no span `open").is_empty());
        assert_eq!(spans_and_rest("`a` x `b`").1, " x ");
    }

    #[test]
    fn words_keep_quoted_values() {
        assert_eq!(words("sweep --q '1, 2' x").unwrap(), ["sweep", "--q", "1, 2", "x"]);
        assert!(words("a 'b").is_err());
    }

    #[test]
    fn a_bad_row_names_its_line() {
        let e = parse("| id | what | fed | exit | says |\n|--|--|--|--|--|\n| A1 | x | `ls` | 1 | `y` |\n").unwrap_err();
        assert!(e.contains("line 3") && e.contains("neither"), "{e}");
        let e = parse("| A1 | x | `driver-arm a` | 1 | `y` |\n| A1 | x | `driver-arm b` | 1 | `y` |\n").unwrap_err();
        assert!(e.contains("line 2") && e.contains("twice"), "{e}");
        let e = parse("| A1 | x | `driver-arm a` | 1 | `got `5`` |\n").unwrap_err();
        assert!(e.contains("line 1") && e.contains("outside them"), "{e}");
    }
}
