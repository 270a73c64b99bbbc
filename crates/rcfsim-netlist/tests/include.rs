//! `.include`: relative paths, nesting, loops and missing files, with real
//! files in a fresh temporary directory per test.

use rcfsim_netlist::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// A fresh directory, removed when dropped.
struct TempDir(PathBuf);

impl TempDir {
    fn new(test: &str) -> Self {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("rcfsim-netlist-{}-{test}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        TempDir(dir)
    }

    /// Write `text` to `name` (which may hold subdirectories); its path.
    fn write(&self, name: &str, text: &str) -> PathBuf {
        let path = self.0.join(name);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, text).unwrap();
        path
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn names(statements: &[Statement]) -> Vec<String> {
    statements
        .iter()
        .map(|s| match s {
            Statement::Element(e) => e.name.to_string(),
            Statement::Model(m) => format!(".model {}", m.name),
            Statement::Subckt(s) => format!(".subckt {}", s.name),
            Statement::Param(_) => ".param".into(),
            other => format!("{other:?}"),
        })
        .collect()
}

#[test]
fn relative_paths_resolve_against_the_including_file() {
    let dir = TempDir::new("relative");
    let deck = dir.write(
        "deck.cir",
        "top\nR1 a 0 1\n.include lib/models.inc\n.INC \"lib/with space.inc\"\nR9 a 0 9\n",
    );
    // Relative to lib/, not to the deck's directory or the working directory.
    dir.write(
        "lib/models.inc",
        "* no title line here\n.model d1 D(IS=1e-14)\n.include ../common.inc\n",
    );
    dir.write("common.inc", ".param vdd=12\n.include lib/deep.inc\n");
    dir.write("lib/deep.inc", "R5 b 0 5\n");
    dir.write("lib/with space.inc", "R6 c 0 6\n");

    let mut map = SourceMap::new();
    let d = parse_file(&deck, &mut map).unwrap_or_else(|e| panic!("{}", e.render(&map)));
    assert_eq!(d.title, "top");
    assert_eq!(names(&d.statements), ["R1", ".model d1", ".param", "R5", "R6", "R9"]);
    assert_eq!(map.len(), 5);
    // Spans say which file a statement came from.
    let r5 = d.elements().find(|e| e.name == "R5").unwrap();
    assert!(map.path(r5.span.file).unwrap().ends_with("lib/deep.inc"));
    assert_eq!((r5.span.line, r5.span.col), (1, 1));
    let model = d.models().next().unwrap();
    assert_eq!(model.span.line, 2);
    assert!(map.path(model.span.file).unwrap().ends_with("lib/models.inc"));
    assert_eq!(d.global_scope().unwrap().get("vdd"), Some(12.0));
}

#[test]
fn include_inside_a_subckt_goes_into_its_body() {
    let dir = TempDir::new("subckt");
    let deck = dir.write("deck.cir", "t\n.subckt s a b\n.include body.inc\n.ends\n");
    dir.write("body.inc", "R1 a b 1\nR2 a b 2\n");
    let d = parse_file(&deck, &mut SourceMap::new()).unwrap();
    assert_eq!(names(&d.subckt("s").unwrap().body), ["R1", "R2"]);
}

#[test]
fn an_include_must_close_its_own_subckts() {
    let dir = TempDir::new("unclosed");
    let deck = dir.write("deck.cir", "t\n.include half.inc\n.ends\n");
    dir.write("half.inc", "\n.subckt s a b\nR1 a b 1\n");
    let mut map = SourceMap::new();
    let e = parse_file(&deck, &mut map).unwrap_err();
    assert!(matches!(e, ParseError::UnterminatedSubckt { .. }), "{e:?}");
    assert!(
        e.render(&map).contains("half.inc:2:1: .subckt s has no matching .ends"),
        "{}",
        e.render(&map)
    );
}

#[test]
fn missing_file_names_the_include_line() {
    let dir = TempDir::new("missing");
    let deck = dir.write("deck.cir", "t\nR1 a 0 1\n.include   nothere.inc\n");
    let mut map = SourceMap::new();
    let e = parse_file(&deck, &mut map).unwrap_err();
    let ParseError::Include { span, path, .. } = &e else {
        panic!("{e:?}")
    };
    assert_eq!((span.line, span.col), (3, 12));
    assert_eq!(path, &dir.0.join("nothere.inc"));
    let text = e.render(&map);
    let want_head = format!(
        "{}:3:12: cannot include '{}'",
        deck.display(),
        dir.0.join("nothere.inc").display()
    );
    assert!(text.starts_with(&want_head), "{text}");
    assert!(text.contains("3 | .include   nothere.inc"), "{text}");
}

#[test]
fn include_syntax_errors() {
    let mut map = SourceMap::new();
    let e = parse_str("d.cir", "t\n.include\n", &mut map).unwrap_err();
    assert!(e.to_string().contains(".include: expected one file name"), "{e}");
    let e = parse_str("d.cir", "t\n.include a b\n", &mut map).unwrap_err();
    assert_eq!(e.span().unwrap().col, 12);
}

#[test]
fn include_loops_are_detected() {
    let dir = TempDir::new("loop");
    let a = dir.write("a.cir", "title\n.include sub/b.inc\n");
    dir.write("sub/b.inc", "R1 x 0 1\n.include ../a.cir\n");
    let mut map = SourceMap::new();
    let e = parse_file(&a, &mut map).unwrap_err();
    let ParseError::IncludeLoop { span, chain } = &e else {
        panic!("{e:?}")
    };
    assert_eq!((span.line, span.col), (2, 10));
    assert_eq!(chain.len(), 3);
    assert!(chain[0].ends_with("a.cir") && chain[1].ends_with("b.inc") && chain[2].ends_with("a.cir"));
    assert!(map.path(span.file).unwrap().ends_with("sub/b.inc"));
    assert!(e.to_string().starts_with("include loop: "), "{e}");

    let selfish = dir.write("self.inc", "t\n.include self.inc\n");
    let e = parse_file(&selfish, &mut SourceMap::new()).unwrap_err();
    assert!(matches!(e, ParseError::IncludeLoop { .. }), "{e:?}");
}

#[test]
fn the_same_file_may_be_included_twice() {
    let dir = TempDir::new("twice");
    let deck = dir.write("deck.cir", "t\n.include m.inc\n.include ./m.inc\n");
    dir.write("m.inc", "R1 a 0 1\n");
    let d = parse_file(&deck, &mut SourceMap::new()).unwrap();
    assert_eq!(d.statements.len(), 2);
}

#[test]
fn a_directory_is_not_a_file() {
    let dir = TempDir::new("dir");
    let deck = dir.write("deck.cir", "t\n.include sub\n");
    std::fs::create_dir_all(dir.0.join("sub")).unwrap();
    let e = parse_file(&deck, &mut SourceMap::new()).unwrap_err();
    assert!(matches!(e, ParseError::Include { .. }), "{e:?}");
}

#[test]
fn parse_str_resolves_against_its_path() {
    let dir = TempDir::new("str");
    dir.write("m.inc", "R1 a 0 1\n");
    let path = dir.0.join("virtual.cir");
    let d = parse_str(&path, "t\n.include m.inc\n", &mut SourceMap::new()).unwrap();
    assert_eq!(d.statements.len(), 1);
    assert!(Path::new(&path).parent().is_some());
}
