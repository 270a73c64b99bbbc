//! The docs generated from the parameter tables stay in step with them.

#[test]
fn components_md_is_the_generated_reference() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/components.md");
    let on_disk = std::fs::read_to_string(path).unwrap();
    let generated = rcfsim::catalogue::markdown();
    assert!(
        on_disk == generated,
        "docs/components.md is stale: regenerate it with `cargo run -- components --markdown > docs/components.md`"
    );
}

#[test]
fn every_registered_type_is_in_the_reference() {
    let md = rcfsim::catalogue::markdown();
    for e in rcfsim::lib::registry::entries() {
        assert!(
            md.contains(&format!("## `{}`", e.info.type_name)),
            "{}",
            e.info.type_name
        );
        for p in e.info.params {
            assert!(
                md.contains(&format!("| `{}` |", p.name)),
                "{}.{}",
                e.info.type_name,
                p.name
            );
        }
    }
}
