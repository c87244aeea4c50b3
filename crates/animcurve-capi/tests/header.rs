//! The committed header is what cbindgen makes of the crate now: a change to the ABI that
//! forgets the header fails here. `ANIMCURVE_BLESS=1` rewrites it.

use std::path::Path;

#[test]
fn the_committed_header_is_the_generated_one() {
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(crate_dir.join("cbindgen.toml")).expect("cbindgen.toml reads");
    let mut generated = Vec::new();
    cbindgen::Builder::new()
        .with_crate(crate_dir)
        .with_config(config)
        .generate()
        .expect("cbindgen reads the crate")
        .write(&mut generated);
    let path = crate_dir.join("include/animcurve.h");
    if std::env::var_os("ANIMCURVE_BLESS").is_some() {
        std::fs::write(&path, &generated).expect("the header is writable");
    }
    let committed = std::fs::read(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "include/animcurve.h is not what cbindgen generates from the crate; \
         run `ANIMCURVE_BLESS=1 cargo test -p animcurve-capi --test header` and commit it"
    );
}
