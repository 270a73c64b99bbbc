//! `rcfsim components`: the registered component types, rendered from
//! their parameter tables (as text for the terminal, as Markdown for
//! `docs/components.md`).

use rcfsim_core::component::{Descriptor, TerminalDecl};
use rcfsim_core::param::ParamDefault;
use rcfsim_lib::registry::Entry;
use rcfsim_lib::Registry;
use std::fmt::Write;

fn default_text(d: ParamDefault) -> String {
    match d {
        ParamDefault::Value(v) if v != 0.0 && !(1e-3..1e6).contains(&v.abs()) => format!("{v:e}"),
        ParamDefault::Value(v) => format!("{v}"),
        ParamDefault::Required => "required".into(),
        ParamDefault::Unset => "-".into(),
    }
}

/// ` (with heat=1)` for a conditional terminal.
fn condition_text(t: &TerminalDecl) -> String {
    t.condition.map(|f| format!(" (with {f}=1)")).unwrap_or_default()
}

fn usage(info: &Descriptor) -> String {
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
pub fn list(registry: &Registry) -> String {
    let mut s = String::new();
    let w = registry.type_names().map(str::len).max().unwrap_or(0);
    for (k, (group, entries)) in registry.sections().into_iter().enumerate() {
        if k > 0 {
            s.push('\n');
        }
        let _ = writeln!(s, "# {group}");
        for e in entries {
            let i = e.descriptor;
            let letter = i.letter.map(|l| l.to_string()).unwrap_or_else(|| "A".into());
            let _ = writeln!(s, "{:<w$} {:<2} {}", i.type_name, letter, i.doc);
        }
    }
    s
}

/// The type named `name`, or with SPICE letter `name`.
pub fn find<'r>(registry: &'r Registry, name: &str) -> Option<&'r Entry> {
    registry.find(name).or_else(|| {
        let mut c = name.chars();
        match (c.next(), c.next()) {
            (Some(l), None) => registry.by_letter(l),
            _ => None,
        }
    })
}

/// One type in full, or `None` if unknown.
pub fn show(registry: &Registry, name: &str) -> Option<String> {
    let i = find(registry, name)?.descriptor;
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
            condition_text(t)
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
pub fn markdown(registry: &Registry) -> String {
    let mut s = String::from(
        "# Components\n\nGenerated from the parameter tables by `rcfsim components --markdown`; \
         a test keeps this file equal to that output.\n\n",
    );
    let groups = registry.sections();
    let _ = writeln!(s, "Sections:\n");
    for (group, entries) in &groups {
        let names: Vec<String> = entries
            .iter()
            .map(|e| format!("`{}`", e.descriptor.type_name))
            .collect();
        let _ = writeln!(s, "- **{group}**: {}", names.join(", "));
    }
    s.push('\n');
    for e in groups
        .iter()
        .flat_map(|(group, entries)| entries.iter().map(move |e| (*group, *e)))
    {
        let (group, e) = e;
        let i = e.descriptor;
        let _ = writeln!(
            s,
            "## `{}`\n\n*{group}.* {}\n\n```text\n{}\n```\n",
            i.type_name,
            i.doc,
            usage(i)
        );
        let _ = writeln!(s, "| terminal | domain |\n| --- | --- |");
        for t in i.terminals {
            let _ = writeln!(s, "| `{}` | {}{} |", t.name, t.domain.name(), condition_text(t));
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

/// The catalogue as data (Python's `rcfsim.components()`): a list of
/// types, each with its group, letter, usage, terminals, parameters and
/// quantities, as `rcfsim components NAME` shows them.
pub fn data(registry: &Registry) -> serde_json::Value {
    use serde_json::json;
    let mut out = Vec::new();
    for (group, entries) in registry.sections() {
        for e in entries {
            let i = e.descriptor;
            let default = |d: ParamDefault| match d {
                ParamDefault::Value(v) => json!(v),
                ParamDefault::Required => json!("required"),
                ParamDefault::Unset => serde_json::Value::Null,
            };
            out.push(json!({
                "type": i.type_name,
                "group": group,
                "letter": i.letter.map(|l| l.to_string()),
                "doc": i.doc,
                "usage": usage(i),
                "terminals": i.terminals.iter().map(|t| json!({
                    "name": t.name,
                    "domain": t.domain.name(),
                    "across_unit": t.domain.across_unit(),
                    "through_unit": t.domain.through_unit(),
                    "condition": t.condition,
                })).collect::<Vec<_>>(),
                "parameters": i.params.iter().map(|p| json!({
                    "name": p.name,
                    "unit": p.unit,
                    "default": default(p.default),
                    "aliases": p.aliases,
                    "doc": p.doc,
                })).collect::<Vec<_>>(),
                "quantities": i.quantities.iter().map(|q| json!({
                    "name": q.name,
                    "unit": q.unit,
                    "doc": q.doc,
                })).collect::<Vec<_>>(),
            }));
        }
    }
    serde_json::Value::Array(out)
}
