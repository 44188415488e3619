//! The `#import` preprocessor of the WGSL library (std only: `build.rs` includes this file with
//! `#[path]`, so the build step and the runtime share one implementation).
//!
//! A module is a file under `shaders/`; a line `#import common/math` (nothing else on the line
//! but spaces) makes `shaders/common/math.wgsl` part of the composition. An entry shader is
//! composed as its imports, depth first, each module once, then the entry itself, every file
//! preceded by a marker line `// ---- shaders/<path> ----`. An `#import` line becomes a comment
//! of the same line so that every line of a file keeps its number inside its chunk, and
//! [`Composed::source_line`] maps a line of the composed text back to the file and line it came
//! from (naga and wgpu report lines of the composed text). WGSL module-scope declarations are
//! order independent, so the order only fixes where a declaration lands.
//!
//! Errors: a missing module names the importing file and line; an import cycle names the
//! chain; anything else after `#import` is a syntax error at its file and line.

use std::collections::HashSet;
use std::fmt;

/// One file's run of lines in a composed text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Chunk {
    /// Path under `shaders/`, e.g. `brdf/bsdf.wgsl`.
    pub path: String,
    /// 1-based line of the composed text holding the file's line 1.
    pub first_line: usize,
    /// Lines of the file.
    pub lines: usize,
}

/// A composed shader: the text and where each of its lines came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Composed {
    pub text: String,
    pub chunks: Vec<Chunk>,
}

impl Composed {
    /// The (file under `shaders/`, 1-based line) of a 1-based line of the composed text; `None`
    /// for a marker line or past the end.
    pub fn source_line(&self, line: usize) -> Option<(&str, usize)> {
        self.chunks
            .iter()
            .find(|c| line >= c.first_line && line < c.first_line + c.lines)
            .map(|c| (c.path.as_str(), line - c.first_line + 1))
    }

    /// The same as [`Self::source_line`] for a byte offset into the text.
    pub fn source_of_offset(&self, offset: usize) -> Option<(&str, usize)> {
        self.source_line(line_of_offset(&self.text, offset))
    }
}

/// The 1-based line of a byte offset into `text` (clamped to its end).
pub fn line_of_offset(text: &str, offset: usize) -> usize {
    let end = offset.min(text.len());
    text.as_bytes()[..end]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// Why a composition failed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ComposeError {
    /// `#import name` names no file.
    Missing {
        importer: String,
        line: usize,
        module: String,
    },
    /// The modules import each other in a cycle (the chain, first = last).
    Cycle { chain: Vec<String> },
    /// A malformed `#import` line.
    Syntax {
        file: String,
        line: usize,
        text: String,
    },
}

impl fmt::Display for ComposeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Missing {
                importer,
                line,
                module,
            } => write!(
                f,
                "shaders/{importer}:{line}: `#import {module}`: no file shaders/{module}.wgsl"
            ),
            Self::Cycle { chain } => write!(f, "import cycle: {}", chain.join(" -> ")),
            Self::Syntax { file, line, text } => write!(
                f,
                "shaders/{file}:{line}: malformed import `{text}` (expected `#import dir/name`)"
            ),
        }
    }
}

impl std::error::Error for ComposeError {}

/// The module named by an `#import` line, `None` for any other line.
fn import_of(line: &str) -> Option<&str> {
    line.trim_start().strip_prefix("#import").map(str::trim)
}

fn valid_module_name(m: &str) -> bool {
    !m.is_empty()
        && m.split('/').all(|part| {
            !part.is_empty()
                && part
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        })
}

/// The modules `src` (the file `path`) imports, in order, with their line numbers.
pub fn imports(path: &str, src: &str) -> Result<Vec<(usize, String)>, ComposeError> {
    let mut out = Vec::new();
    for (i, line) in src.lines().enumerate() {
        if let Some(m) = import_of(line) {
            if !valid_module_name(m) {
                return Err(ComposeError::Syntax {
                    file: path.to_string(),
                    line: i + 1,
                    text: line.trim().to_string(),
                });
            }
            out.push((i + 1, m.to_string()));
        }
    }
    Ok(out)
}

/// Composes the entry `entry` (a path under `shaders/`, e.g. `pathtrace.wgsl`); `read` returns
/// the text of a path under `shaders/`, `None` when it does not exist. Every `#import a` of a
/// pair `(a, b)` in `aliases` composes module `b` instead (a variant of an entry, e.g. the path
/// tracer without 64-bit words, which imports `scene/fetch_narrow` for `scene/fetch`); the
/// composed text and its line map name the module actually composed.
pub fn compose(
    entry: &str,
    read: &mut dyn FnMut(&str) -> Option<String>,
    aliases: &[(&str, &str)],
) -> Result<Composed, ComposeError> {
    let mut order: Vec<(String, String)> = Vec::new();
    let mut done = HashSet::new();
    let mut stack = Vec::new();
    let src = read(entry).ok_or_else(|| ComposeError::Missing {
        importer: entry.to_string(),
        line: 0,
        module: entry.trim_end_matches(".wgsl").to_string(),
    })?;
    visit(entry, src, read, aliases, &mut done, &mut stack, &mut order)?;
    let mut text = String::new();
    let mut chunks = Vec::with_capacity(order.len());
    let mut line = 1;
    for (path, src) in &order {
        text.push_str("// ---- shaders/");
        text.push_str(path);
        text.push_str(" ----\n");
        line += 1;
        let mut n = 0;
        for l in src.lines() {
            match import_of(l) {
                Some(m) => {
                    text.push_str("// (imported ");
                    text.push_str(m);
                    text.push(')');
                }
                None => text.push_str(l),
            }
            text.push('\n');
            n += 1;
        }
        chunks.push(Chunk {
            path: path.clone(),
            first_line: line,
            lines: n,
        });
        line += n;
    }
    Ok(Composed { text, chunks })
}

fn visit(
    path: &str,
    src: String,
    read: &mut dyn FnMut(&str) -> Option<String>,
    aliases: &[(&str, &str)],
    done: &mut HashSet<String>,
    stack: &mut Vec<String>,
    order: &mut Vec<(String, String)>,
) -> Result<(), ComposeError> {
    stack.push(path.to_string());
    for (line, module) in imports(path, &src)? {
        let module = aliases
            .iter()
            .find(|(a, _)| *a == module)
            .map_or(module.clone(), |(_, b)| (*b).to_string());
        let file = format!("{module}.wgsl");
        if done.contains(&file) {
            continue;
        }
        if let Some(at) = stack.iter().position(|p| *p == file) {
            let mut chain = stack[at..].to_vec();
            chain.push(file);
            return Err(ComposeError::Cycle { chain });
        }
        let dep = read(&file).ok_or_else(|| ComposeError::Missing {
            importer: path.to_string(),
            line,
            module: module.clone(),
        })?;
        visit(&file, dep, read, aliases, done, stack, order)?;
    }
    stack.pop();
    done.insert(path.to_string());
    order.push((path.to_string(), src));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn files(list: &[(&str, &str)]) -> impl FnMut(&str) -> Option<String> {
        let map: HashMap<String, String> = list
            .iter()
            .map(|(p, s)| (p.to_string(), s.to_string()))
            .collect();
        move |p| map.get(p).cloned()
    }

    #[test]
    fn each_module_once_imports_first_lines_map_back() {
        let mut read = files(&[
            ("e.wgsl", "#import a/x\n#import a/y\nfn e() {}\n"),
            ("a/x.wgsl", "#import a/y\nfn x() {}\n"),
            ("a/y.wgsl", "fn y() {}\n"),
        ]);
        let c = compose("e.wgsl", &mut read, &[]).unwrap();
        let paths: Vec<_> = c.chunks.iter().map(|c| c.path.as_str()).collect();
        assert_eq!(paths, ["a/y.wgsl", "a/x.wgsl", "e.wgsl"]);
        assert_eq!(c.text.matches("fn y()").count(), 1);
        let lines: Vec<&str> = c.text.lines().collect();
        // Every line of the composed text that came from a file is that file's line.
        for (i, l) in lines.iter().enumerate() {
            if let Some((path, n)) = c.source_line(i + 1) {
                let src = read(path).unwrap();
                let orig = src.lines().nth(n - 1).unwrap();
                assert!(orig == *l || import_of(orig).is_some(), "{path}:{n}");
            } else {
                assert!(l.starts_with("// ---- shaders/"), "{l}");
            }
        }
        assert_eq!(c.source_line(lines.len()), Some(("e.wgsl", 3)));
    }

    #[test]
    fn missing_cycle_and_syntax_are_reported_at_the_importer() {
        let mut read = files(&[("e.wgsl", "fn e() {}\n#import nope\n")]);
        let e = compose("e.wgsl", &mut read, &[]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "shaders/e.wgsl:2: `#import nope`: no file shaders/nope.wgsl"
        );
        let mut read = files(&[
            ("e.wgsl", "#import a\n"),
            ("a.wgsl", "#import b\n"),
            ("b.wgsl", "#import a\n"),
        ]);
        let e = compose("e.wgsl", &mut read, &[]).unwrap_err();
        assert_eq!(e.to_string(), "import cycle: a.wgsl -> b.wgsl -> a.wgsl");
        let mut read = files(&[("e.wgsl", "\n\n#import a b;\n")]);
        let e = compose("e.wgsl", &mut read, &[]).unwrap_err();
        assert!(
            e.to_string().starts_with("shaders/e.wgsl:3: malformed"),
            "{e}"
        );
    }

    #[test]
    fn an_alias_composes_the_other_module_under_its_own_name() {
        let mut read = files(&[
            (
                "e.wgsl",
                "#import a/x
#import a/w
fn e() {}
",
            ),
            (
                "a/x.wgsl",
                "#import a/w
fn x() {}
",
            ),
            (
                "a/w.wgsl",
                "fn w() { wide(); }
",
            ),
            (
                "a/n.wgsl",
                "fn w() { narrow(); }
",
            ),
        ]);
        let c = compose("e.wgsl", &mut read, &[("a/w", "a/n")]).unwrap();
        let paths: Vec<_> = c.chunks.iter().map(|c| c.path.as_str()).collect();
        assert_eq!(paths, ["a/n.wgsl", "a/x.wgsl", "e.wgsl"]);
        assert!(c.text.contains("narrow()") && !c.text.contains("wide()"));
        assert!(c.text.contains("// ---- shaders/a/n.wgsl ----"));
        let plain = compose("e.wgsl", &mut read, &[]).unwrap();
        assert!(plain.text.contains("wide()") && !plain.text.contains("narrow()"));
    }
}
