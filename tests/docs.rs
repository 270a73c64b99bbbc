//! The docs generated from the parameter tables stay in step with them.

#[test]
fn components_md_is_the_generated_reference() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/components.md");
    let on_disk = std::fs::read_to_string(path).unwrap();
    let generated = rcfsim::catalogue::markdown(&rcfsim::lib::Registry::builtin());
    assert!(
        on_disk == generated,
        "docs/components.md is stale: regenerate it with `cargo run -- components --markdown > docs/components.md`"
    );
}

#[test]
fn every_registered_type_is_in_the_reference() {
    let md = rcfsim::catalogue::markdown(&rcfsim::lib::Registry::builtin());
    for e in rcfsim::lib::Registry::builtin().entries() {
        assert!(
            md.contains(&format!("## `{}`", e.descriptor.type_name)),
            "{}",
            e.descriptor.type_name
        );
        for p in e.descriptor.params {
            assert!(
                md.contains(&format!("| `{}` |", p.name)),
                "{}.{}",
                e.descriptor.type_name,
                p.name
            );
        }
    }
}
