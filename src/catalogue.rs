//! `rcfsim components`: the registered component types, rendered from
//! their parameter tables (as text for the terminal, as Markdown for
//! `docs/components.md`).

use rcfsim_core::param::{ComponentInfo, Default};
use rcfsim_lib::registry;
use std::fmt::Write;

fn default_text(d: Default) -> String {
    match d {
        Default::Value(v) if v != 0.0 && !(1e-3..1e6).contains(&v.abs()) => format!("{v:e}"),
        Default::Value(v) => format!("{v}"),
        Default::Required => "required".into(),
        Default::Unset => "-".into(),
    }
}

fn usage(info: &ComponentInfo) -> String {
    let nodes: Vec<String> = info.terminals.iter().map(|t| t.usage_name()).collect();
    match info.letter {
        Some('K') => "Kname L1 L2 k".into(),
        Some('F') | Some('H') => format!("{}name p n VCTL gain", info.letter.unwrap_or('?')),
        Some('V') | Some('I') => format!(
            "{}name p n [DC value] [PULSE(...)|SIN(...)|PWL(...)|EXP(...)]",
            info.letter.unwrap_or('?')
        ),
        Some('D') => "Dname anode cathode MODEL   with .model MODEL D(IS= N= RS= …)".into(),
        Some('S') => "Sname p n cp cn MODEL [ON|OFF]   with .model MODEL SW(VT= VH= RON= ROFF=)".into(),
        Some(l) => format!("{l}name {} value|key=value …", nodes.join(" ")),
        None => format!("Aname {} {} key=value …", nodes.join(" "), info.type_name),
    }
}

/// One line per type.
pub fn list() -> String {
    let mut s = String::new();
    let w = registry::entries()
        .iter()
        .map(|e| e.info.type_name.len())
        .max()
        .unwrap_or(0);
    for (k, (group, entries)) in registry::grouped().into_iter().enumerate() {
        if k > 0 {
            s.push('\n');
        }
        let _ = writeln!(s, "# {group}");
        for e in entries {
            let i = e.info;
            let letter = i.letter.map(|l| l.to_string()).unwrap_or_else(|| "A".into());
            let _ = writeln!(s, "{:<w$} {:<2} {}", i.type_name, letter, i.doc);
        }
    }
    s
}

/// One type in full, or `None` if unknown.
pub fn show(name: &str) -> Option<String> {
    let e = registry::find(name).or_else(|| {
        let mut c = name.chars();
        match (c.next(), c.next()) {
            (Some(l), None) => registry::by_letter(l),
            _ => None,
        }
    })?;
    let i = e.info;
    let mut s = String::new();
    let _ = writeln!(s, "{}: {}", i.type_name, i.doc);
    let _ = writeln!(s, "usage: {}", usage(i));
    let _ = writeln!(s, "terminals:");
    for t in i.terminals {
        let _ = writeln!(
            s,
            "  {:<8} {:<13} across {}, through {}{}",
            t.name,
            t.domain.name(),
            t.domain.across_unit(),
            t.domain.through_unit(),
            if t.optional { " (optional)" } else { "" }
        );
    }
    if !i.params.is_empty() {
        let _ = writeln!(s, "parameters:");
        let _ = writeln!(
            s,
            "  {:<8} {:<10} {:<10} {:<10} meaning",
            "name", "unit", "default", "aliases"
        );
        for p in i.params {
            let _ = writeln!(
                s,
                "  {:<8} {:<10} {:<10} {:<10} {}",
                p.name,
                p.unit,
                default_text(p.default),
                p.aliases.join(","),
                p.doc
            );
        }
    }
    if !i.quantities.is_empty() {
        let _ = writeln!(s, "quantities (.print NAME.QUANTITY; i(NAME) for the current):");
        for q in i.quantities {
            let _ = writeln!(s, "  {:<12} {:<6} {}", q.name, q.unit, q.doc);
        }
    }
    Some(s)
}

/// The Markdown reference (`docs/components.md`).
pub fn markdown() -> String {
    let mut s = String::from(
        "# Components\n\nGenerated from the parameter tables by `rcfsim components --markdown`; \
         a test keeps this file equal to that output.\n\n",
    );
    let groups = registry::grouped();
    let _ = writeln!(s, "Sections:\n");
    for (group, entries) in &groups {
        let names: Vec<String> = entries.iter().map(|e| format!("`{}`", e.info.type_name)).collect();
        let _ = writeln!(s, "- **{group}**: {}", names.join(", "));
    }
    s.push('\n');
    for e in groups
        .iter()
        .flat_map(|(group, entries)| entries.iter().map(move |e| (*group, *e)))
    {
        let (group, e) = e;
        let i = e.info;
        let _ = writeln!(
            s,
            "## `{}`\n\n*{group}.* {}\n\n```text\n{}\n```\n",
            i.type_name,
            i.doc,
            usage(i)
        );
        let _ = writeln!(s, "| terminal | domain |\n| --- | --- |");
        for t in i.terminals {
            let opt = if t.optional { " (optional)" } else { "" };
            let _ = writeln!(s, "| `{}` | {}{opt} |", t.name, t.domain.name());
        }
        if !i.params.is_empty() {
            let _ = writeln!(
                s,
                "\n| parameter | unit | default | aliases | meaning |\n| --- | --- | --- | --- | --- |"
            );
            for p in i.params {
                let _ = writeln!(
                    s,
                    "| `{}` | {} | {} | {} | {} |",
                    p.name,
                    p.unit,
                    default_text(p.default),
                    p.aliases.join(", "),
                    p.doc
                );
            }
        }
        if !i.quantities.is_empty() {
            let _ = writeln!(s, "\n| quantity | unit | meaning |\n| --- | --- | --- |");
            for q in i.quantities {
                let _ = writeln!(s, "| `{}` | {} | {} |", q.name, q.unit, q.doc);
            }
        }
        s.push('\n');
    }
    s
}
