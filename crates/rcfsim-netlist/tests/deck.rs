//! Whole decks through `parse_str`: line structure, directives, subcircuits,
//! parameters and error positions.

use rcfsim_netlist::*;

fn parse(text: &str) -> Result<Deck, ParseError> {
    parse_str("deck.cir", text, &mut SourceMap::new())
}

fn ok(text: &str) -> Deck {
    let mut map = SourceMap::new();
    parse_str("deck.cir", text, &mut map).unwrap_or_else(|e| panic!("{}", e.render(&map)))
}

fn err(text: &str) -> ParseError {
    parse(text).expect_err("the deck should not parse")
}

/// (line, col) of an error.
fn at(e: &ParseError) -> (u32, u32) {
    let s = e.span().expect("a span");
    (s.line, s.col)
}

fn element<'d>(deck: &'d Deck, name: &str) -> &'d Element {
    deck.elements()
        .find(|e| e.name.eq_ignore_ascii_case(name))
        .unwrap_or_else(|| panic!("no element {name}"))
}

fn positional(e: &Element) -> Vec<&str> {
    e.args.positional().map(|v| v.text.as_str()).collect()
}

#[test]
fn title_comments_and_continuations() {
    let deck = ok("R1 a b 1k is the title, not an element\n\
                   * a comment\n\
                   \x20  * an indented comment\n\
                   \n\
                   R1 in out 10k ; end-of-line comment\n\
                   V1 in 0\n\
                   * comment between a line and its continuation\n\
                   \n\
                   + PULSE(0 1 1n\n\
                   +   1n 1n 5n 10n) $ ngspice comment\n\
                   C1 out 0 1u\n");
    assert_eq!(deck.title, "R1 a b 1k is the title, not an element");
    assert_eq!(deck.statements.len(), 3);
    let r1 = element(&deck, "r1");
    assert_eq!(positional(r1), ["in", "out", "10k"]);
    let v1 = element(&deck, "V1");
    let pulse = v1.args.group("pulse").expect("PULSE group");
    let values: Vec<f64> = pulse.values().map(|v| v.as_number().unwrap()).collect();
    assert_eq!(values, [0.0, 1.0, 1e-9, 1e-9, 1e-9, 5e-9, 10e-9]);
    // Tokens keep the position of their own physical line.
    let last = pulse.values().last().unwrap();
    assert_eq!((last.span.line, last.span.col), (10, 14));
    assert_eq!(v1.span.line, 6);
    assert_eq!(element(&deck, "C1").span.line, 11);
}

#[test]
fn title_only_deck_and_indented_title() {
    let deck = ok("   My deck   \n");
    assert_eq!(deck.title, "My deck");
    assert_eq!(deck.title_span.col, 4);
    assert!(deck.statements.is_empty());
    // A comment-looking first line is still the title.
    assert_eq!(ok("* title\nR1 a 0 1\n").title, "* title");
}

#[test]
fn empty_deck() {
    for text in ["", "   ", "\n\n \t\n"] {
        let e = err(text);
        assert!(matches!(e, ParseError::EmptyDeck { .. }), "{e:?}");
        assert_eq!(e.to_string(), "empty deck: expected a title line");
    }
}

#[test]
fn orphan_continuation() {
    let e = err("title\n+ R1 a b 1\n");
    assert!(matches!(e, ParseError::OrphanContinuation { .. }));
    assert_eq!(at(&e), (2, 1));
}

#[test]
fn case_insensitive_keywords_and_spaced_equals() {
    let deck = ok("t\n.TRAN 1U 1M UIC\n.Param A = 2\nC1 a 0 1UF IC = 0.5\n.End\n");
    let Statement::Tran(tran) = &deck.statements[0] else {
        panic!()
    };
    assert!(tran.uic);
    assert_eq!(tran.tstep.as_number(), Some(1e-6));
    let scope = deck.global_scope().unwrap();
    assert_eq!(scope.get("a"), Some(2.0));
    let c1 = element(&deck, "c1");
    assert_eq!(c1.letter(), 'c');
    assert_eq!(c1.args.pair("ic").unwrap().value.as_number(), Some(0.5));
    assert_eq!(c1.args.positional().nth(2).unwrap().as_number(), Some(1e-6));
}

#[test]
fn end_stops_reading() {
    let deck = ok("t\nR1 a 0 1\n.end\nR2 {unterminated\n.bogus\n");
    assert_eq!(deck.statements.len(), 1);
}

#[test]
fn tran_forms_and_errors() {
    let deck = ok("t\n.tran 1u 10m\n.tran 1u 10m 1m 2u uic\n.tran {tstep} 10m\n");
    let trans: Vec<&Tran> = deck
        .statements
        .iter()
        .filter_map(|s| match s {
            Statement::Tran(t) => Some(t.as_ref()),
            _ => None,
        })
        .collect();
    assert_eq!(trans[0].tstop.as_number(), Some(10e-3));
    assert!(trans[0].tstart.is_none() && trans[0].tmax.is_none() && !trans[0].uic);
    assert_eq!(trans[1].tstart.as_ref().unwrap().as_number(), Some(1e-3));
    assert_eq!(trans[1].tmax.as_ref().unwrap().as_number(), Some(2e-6));
    assert!(trans[1].uic);
    assert!(matches!(trans[2].tstep.kind, ValueKind::Expr(_)));

    let e = err("t\n.tran 1u\n");
    assert_eq!(at(&e), (2, 9));
    assert!(
        e.to_string().contains("expected TSTOP (usage: .tran TSTEP TSTOP"),
        "{e}"
    );
    let e = err("t\n.tran 1u 1m 0 1u 5\n");
    assert_eq!(at(&e), (2, 18));
    let e = err("t\n.tran 1u uic 1m\n");
    assert!(e.to_string().contains("UIC as the last argument"), "{e}");
    let e = err("t\n.tran 1u PULSE(1)\n");
    assert!(matches!(e, ParseError::Expected { .. }), "{e:?}");
}

#[test]
fn bad_number_points_at_line_and_column() {
    let text = "title\nR1 a b 1k\n.tran 1..3 1m\n";
    let mut map = SourceMap::new();
    let e = parse_str("deck.cir", text, &mut map).unwrap_err();
    assert!(
        matches!(&e, ParseError::BadNumber { text, .. } if text == "1..3"),
        "{e:?}"
    );
    assert_eq!(at(&e), (3, 7));
    let rendered = e.render(&map);
    let want = "deck.cir:3:7: bad number '1..3': expected digits with an optional exponent and SPICE suffix \
                (f p n u m k meg g t), such as 10k, 4.7u or 2.5e-3\n  |\n3 | .tran 1..3 1m\n  |       ^";
    assert_eq!(rendered, want);
}

#[test]
fn bad_numbers_in_pairs_params_and_ic() {
    let e = err("t\nC1 a 0 1u ic=0..1\n");
    assert_eq!(at(&e), (2, 14));
    let e = err("t\n.param a=1..2\n");
    assert!(matches!(e, ParseError::BadNumber { .. }), "{e:?}");
    assert_eq!(at(&e), (2, 10));
    let e = err("t\n.ic v(a)=1.2.3\n");
    assert!(matches!(e, ParseError::BadNumber { .. }), "{e:?}");
    let e = err("t\nR1 a b r=2*x\n");
    assert!(e.to_string().contains("write expressions in braces"), "{e}");
    // Positional words may be node names, so they are judged only when evaluated.
    let deck = ok("t\nR1 a b 1..5\n");
    let v = element(&deck, "R1").args.positional().nth(2).unwrap();
    let e = v.eval(&Scope::new()).unwrap_err().at(v.span);
    assert_eq!(at(&e), (2, 8));
}

#[test]
fn render_aligns_the_caret_under_tabs() {
    let mut map = SourceMap::new();
    let e = parse_str("d.cir", "t\nR1\ta\t{2*}\n", &mut map).unwrap_err();
    assert_eq!(at(&e), (2, 9));
    assert!(
        e.render(&map).ends_with("2 | R1\ta\t{2*}\n  |   \t \t   ^"),
        "{}",
        e.render(&map)
    );
}

#[test]
fn render_without_span() {
    let mut map = SourceMap::new();
    let e = parse_file("/nonexistent/rcfsim/deck.cir", &mut map).unwrap_err();
    assert!(e.span().is_none());
    assert!(
        e.render(&map)
            .starts_with("cannot read deck '/nonexistent/rcfsim/deck.cir'"),
        "{}",
        e.render(&map)
    );
}

#[test]
fn op_and_ic() {
    let deck = ok("t\n.op\n.ic V(out)=1 v(in) = {vdd/2}, V(3)=-2m\n");
    assert!(matches!(deck.statements[0], Statement::Op(_)));
    let Statement::Ic(ic) = &deck.statements[1] else {
        panic!()
    };
    let nodes: Vec<&str> = ic.entries.iter().map(|e| e.node.as_str()).collect();
    assert_eq!(nodes, ["out", "in", "3"]);
    assert_eq!(ic.entries[2].value.as_number(), Some(-2e-3));
    assert_eq!(ic.entries[1].node_span.col, 16);

    assert_eq!(at(&err("t\n.op 1\n")), (2, 5));
    let e = err("t\n.ic V(a,b)=1\n");
    assert!(e.to_string().contains("')' after the node name"), "{e}");
    assert_eq!(at(&e), (2, 8));
    assert!(err("t\n.ic x=1\n").to_string().contains("V(node)=value"));
    assert!(err("t\n.ic\n").to_string().contains("V(node)=value"));
    assert!(err("t\n.ic v(a)=\n").to_string().contains("a value after V(node)="));
}

#[test]
fn param_chains() {
    let deck = ok("t\n.param a=1k b={2*a}\n.param c = a + b  d='c/3' e=max(a, b) * 2,\n\
                   + f = {d > 500 ? 1 : 0}\n.param g=h+1 h=1MEGohm\n");
    let s = deck.global_scope().unwrap();
    assert_eq!(s.get("a"), Some(1e3));
    assert_eq!(s.get("b"), Some(2e3));
    assert_eq!(s.get("c"), Some(3e3));
    assert_eq!(s.get("d"), Some(1e3));
    assert_eq!(s.get("e"), Some(4e3));
    assert_eq!(s.get("f"), Some(1.0));
    assert_eq!(s.get("g"), Some(1e6 + 1.0));
    let names: Vec<&str> = deck.params().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["a", "b", "c", "d", "e", "f", "g", "h"]);
}

#[test]
fn param_errors() {
    let e = deck_scope_err("t\n.param width=1\n.param w = 2 * widht\n");
    assert_eq!(e.to_string(), "unknown parameter 'widht', did you mean 'width'?");
    assert_eq!(at(&e), (3, 12));
    let e = deck_scope_err("t\n.param a={b} b={a}\n");
    assert!(e.to_string().contains("cycle: a -> b -> a"), "{e}");
    let e = deck_scope_err("t\n.param z={1/0}\n");
    assert!(e.to_string().contains("division by zero"), "{e}");

    assert!(err("t\n.param\n").to_string().contains("NAME=VALUE"));
    assert!(err("t\n.param a\n").to_string().contains("NAME=VALUE"));
    let e = err("t\n.param a= b=1\n");
    assert!(e.to_string().contains("a value after 'a='"), "{e}");
    assert_eq!(at(&e), (2, 11));
    let e = err("t\n.param 1a=2\n");
    assert!(e.to_string().contains("a parameter name"), "{e}");
    let e = err("t\n.param x = 2 * * 3\n");
    assert!(matches!(e, ParseError::Expr { .. }), "{e:?}");
    assert_eq!(at(&e), (2, 16));
    let e = err("t\n.param x = {2 * sqr(4)}\n");
    assert!(e.to_string().contains("did you mean 'sqrt'"), "{e}");
    assert_eq!(at(&e), (2, 17));
    let e = err("t\n.param x = \"s\"\n");
    assert!(e.to_string().contains("not a string"), "{e}");
}

fn deck_scope_err(text: &str) -> ParseError {
    ok(text).global_scope().expect_err("scope should fail")
}

#[test]
fn subckt_with_params_and_nesting() {
    let deck = ok("t\n\
        .subckt filter in out params: r=1k c={1/(r*1meg)}\n\
        R1 in mid {r}\n\
        .subckt inner a b\n\
        R1 a b 1\n\
        .ends inner\n\
        X1 mid out inner\n\
        C1 out 0 {c}\n\
        .ends FILTER\n\
        .subckt plain a b r=5\n\
        .ends\n\
        X1 1 2 filter params: r=2k\n\
        X2 1 2 plain\n");
    assert_eq!(deck.subckts().count(), 2);
    let f = deck.subckt("FILTER").unwrap();
    assert_eq!(f.name, "filter");
    assert_eq!(
        f.ports.iter().map(|p| p.name.as_str()).collect::<Vec<_>>(),
        ["in", "out"]
    );
    assert_eq!(f.ports[1].span.col, 19);
    assert_eq!(f.params.len(), 2);
    assert_eq!(f.body.len(), 4);
    let Statement::Subckt(inner) = &f.body[1] else {
        panic!("{:?}", f.body[1])
    };
    assert_eq!(inner.name, "inner");
    assert_eq!(inner.body.len(), 1);
    assert!(deck.subckt("inner").is_none(), "nested definitions stay nested");
    assert_eq!(deck.subckt("plain").unwrap().params[0].name, "r");

    // An instance: defaults in a child scope, overrides from the X line.
    let global = deck.global_scope().unwrap();
    let x1 = element(&deck, "X1");
    assert_eq!(positional(x1), ["1", "2", "filter"]);
    let mut inst = global.child();
    for p in x1.args.pairs() {
        inst.set(&p.key, p.value.eval(&global).unwrap());
    }
    let defaults: Vec<&ParamDef> = f.params.iter().filter(|d| !inst.defines(&d.name)).collect();
    inst.define_all(defaults).unwrap();
    assert_eq!(inst.get("r"), Some(2e3));
    assert!((inst.get("c").unwrap() - 0.5e-9).abs() < 1e-24);
}

#[test]
fn subckt_errors() {
    let e = err("t\n.subckt a 1 2\nR1 1 2 1\n");
    assert!(
        matches!(&e, ParseError::UnterminatedSubckt { name, .. } if name == "a"),
        "{e:?}"
    );
    assert_eq!(at(&e), (2, 1));
    let e = err("t\n.subckt a 1 2\n.subckt b 1 2\n.ends\n");
    assert!(
        matches!(&e, ParseError::UnterminatedSubckt { name, .. } if name == "a"),
        "{e:?}"
    );
    let e = err("t\n.subckt a 1 2\n.end\n");
    assert!(matches!(e, ParseError::UnterminatedSubckt { .. }), "{e:?}");
    let e = err("t\nR1 a b 1\n.ends\n");
    assert!(matches!(e, ParseError::UnmatchedEnds { .. }));
    assert_eq!(e.to_string(), ".ends without an open .subckt");
    let e = err("t\n.subckt a 1 2\n.ends b\n");
    assert_eq!(
        e.to_string(),
        ".ends b does not match the open .subckt a (line 2): expected .ends a or .ends"
    );
    assert_eq!(at(&e), (3, 7));
    let e = err("t\n.subckt a 1 2\n.tran 1u 1m\n.ends\n");
    assert_eq!(
        e.to_string(),
        ".tran is not allowed inside .subckt a (opened at line 2): is its .ends missing? \
         expected .tran outside the subcircuit"
    );
    assert!(err("t\n.subckt\n").to_string().contains("a subcircuit name"));
    assert!(err("t\n.subckt s a (b)\n.ends\n")
        .to_string()
        .contains("a port node name"));
    assert!(err("t\n.subckt s a b\n.ends s extra\n")
        .to_string()
        .contains(".ends [NAME]"));
}

#[test]
fn models() {
    let deck = ok(
        "t\n.model dmod D(IS=1e-14 N=1.5, RS=0.1)\n.model sw1 SW vt=1 vh=0.1\n+ ron=1 roff=1meg\n\
                   .model d2 d (is={isat})\n.model bare R\n",
    );
    let models: Vec<&Model> = deck.models().collect();
    assert_eq!(models.len(), 4);
    assert_eq!((models[0].name.as_str(), models[0].model_type.as_str()), ("dmod", "D"));
    let keys: Vec<&str> = models[0].params.iter().map(|p| p.key.as_str()).collect();
    assert_eq!(keys, ["IS", "N", "RS"]);
    assert_eq!(models[0].params[0].value.as_number(), Some(1e-14));
    assert_eq!(models[1].model_type, "SW");
    assert_eq!(models[1].params.len(), 4);
    assert_eq!(models[1].params[3].value.as_number(), Some(1e6));
    assert!(matches!(models[2].params[0].value.kind, ValueKind::Expr(_)));
    assert!(models[3].params.is_empty());

    assert!(err("t\n.model\n").to_string().contains("a model name"));
    assert!(err("t\n.model D(IS=1)\n").to_string().contains("a model name"));
    assert!(err("t\n.model m\n").to_string().contains("a model type"));
    let e = err("t\n.model m D(IS=1 2)\n");
    assert!(e.to_string().contains("KEY=VALUE"), "{e}");
    assert_eq!(at(&e), (2, 17));
}

#[test]
fn options() {
    let deck = ok("t\n.options method=gear maxord=2 stepping = adaptive nopage\n.option reltol=1e-4\n.opt trtol=7\n");
    let items: Vec<(&str, Option<&str>)> = deck
        .statements
        .iter()
        .flat_map(|s| match s {
            Statement::Options(o) => o.items.iter().collect::<Vec<_>>(),
            _ => vec![],
        })
        .map(|i| (i.name.as_str(), i.value.as_ref().map(|v| v.text.as_str())))
        .collect();
    assert_eq!(
        items,
        [
            ("method", Some("gear")),
            ("maxord", Some("2")),
            ("stepping", Some("adaptive")),
            ("nopage", None),
            ("reltol", Some("1e-4")),
            ("trtol", Some("7")),
        ]
    );
    assert!(err("t\n.options v(a)\n").to_string().contains("KEY=VALUE or a flag"));
}

#[test]
fn print_items() {
    let deck = ok("t\n.print tran v(out) V(a, b) i(V1) bat1.soc v(1)\n");
    let Statement::Print(p) = &deck.statements[0] else {
        panic!()
    };
    assert_eq!(p.analysis, "tran");
    let texts: Vec<&str> = p.items.iter().map(|i| i.text.as_str()).collect();
    assert_eq!(texts, ["v(out)", "V(a,b)", "i(V1)", "bat1.soc", "v(1)"]);
    let columns: Vec<String> = p.items.iter().map(PrintItem::column_name).collect();
    assert_eq!(columns, ["v(out)", "v(a,b)", "i(v1)", "bat1.soc", "v(1)"]);
    assert_eq!(p.items[1].span.col, 20);

    let e = err("t\n.print v(out)\n");
    assert!(e.to_string().contains("the analysis type 'tran'"), "{e}");
    let e = err("t\n.print trn v(out)\n");
    assert!(e.to_string().contains("did you mean 'tran'"), "{e}");
    assert!(err("t\n.print tran\n").to_string().contains("an output item"));
    assert!(err("t\n.print tran r=1\n").to_string().contains("an output item"));
    assert!(err("t\n.print tran v()\n").to_string().contains("an output item"));
}

#[test]
fn unknown_and_unsupported_directives() {
    let e = err("t\n.trans 1u 1m\n");
    assert!(
        matches!(&e, ParseError::UnknownDirective { suggestion: Some(s), .. } if s == ".tran"),
        "{e:?}"
    );
    assert!(e
        .to_string()
        .starts_with("unknown directive '.trans', did you mean '.tran'?; expected one of .tran"));
    assert_eq!(at(&e), (2, 1));
    let e = err("t\n.PARMA a=1\n");
    assert!(e.to_string().contains("did you mean '.param'"), "{e}");
    let e = err("t\n.optoins x=1\n");
    assert!(e.to_string().contains("did you mean '.options'"), "{e}");
    let e = err("t\n.frobnicate\n");
    assert!(
        matches!(&e, ParseError::UnknownDirective { suggestion: None, .. }),
        "{e:?}"
    );
    let e = err("t\n.ac dec 10 1 1k\n");
    assert!(matches!(e, ParseError::UnsupportedDirective { .. }), "{e:?}");
    assert!(e.to_string().contains("'.ac' is not supported"), "{e}");
}

#[test]
fn element_lines() {
    let deck = ok(
        "t\nV1 in 0 DC 5 AC 1 SIN(0 1 1k) PWL (0 0 1m 5)\nX1 a b sub params: gain={2*g} k=3\n\
                   B1 out 0 V={v1*2}\nE1 out 0 in 0 2\n",
    );
    let v1 = element(&deck, "V1");
    assert_eq!(positional(v1), ["in", "0", "DC", "5", "AC", "1"]);
    let groups: Vec<&str> = v1.args.groups().map(|g| g.name.as_deref().unwrap()).collect();
    assert_eq!(groups, ["SIN", "PWL"]);
    assert_eq!(v1.args.group("pwl").unwrap().values().count(), 4);
    let x1 = element(&deck, "X1");
    assert_eq!(positional(x1), ["a", "b", "sub"]);
    assert_eq!(x1.args.pairs().count(), 2);
    assert_eq!(element(&deck, "E1").args.positional().count(), 5);
    assert_eq!(element(&deck, "B1").letter(), 'b');

    let e = err("t\n1R a b 1\n");
    assert!(e.to_string().contains("expected an element"), "{e}");
    let e = err("t\n{x} a b 1\n");
    assert!(matches!(e, ParseError::Expected { .. }), "{e:?}");
    let e = err("t\nV1 a 0 PULSE(0 1\n");
    assert!(e.to_string().contains("unterminated '(' group"), "{e}");
    assert_eq!(at(&e), (2, 13));
    let e = err("t\nR1 a b {2*}\n");
    assert!(matches!(e, ParseError::Expr { .. }), "{e:?}");
    assert_eq!(at(&e), (2, 11));
    let e = err("t\nR1 a b {2*x\n");
    assert!(e.to_string().starts_with("unterminated '{' expression"), "{e}");
}

#[test]
fn statement_spans() {
    let deck = ok("t\n  R1 a b 1\n.tran 1u 1m\n");
    let spans: Vec<(u32, u32)> = deck.statements.iter().map(|s| (s.span().line, s.span().col)).collect();
    assert_eq!(spans, [(2, 3), (3, 1)]);
}

#[test]
fn windows_line_endings() {
    let deck = ok("title\r\nR1 a b 10k\r\n+ tc1=1\r\n.end\r\n");
    assert_eq!(deck.title, "title");
    assert_eq!(
        element(&deck, "R1").args.pair("tc1").unwrap().value.as_number(),
        Some(1.0)
    );
}
