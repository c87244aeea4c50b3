//! Embed the browser viewer's WebAssembly in the binary when it has been built
//! (`make viewer`); without it `animcurve view` says how to build it.

use std::path::PathBuf;

fn main() {
    let pkg = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap_or_default()).join("../../viewer/pkg");
    println!("cargo::rustc-check-cfg=cfg(viewer_wasm)");
    println!("cargo::rerun-if-changed={}", pkg.display());
    let files = ["animcurve_wasm.js", "animcurve_wasm_bg.wasm"];
    for f in files {
        println!("cargo::rerun-if-changed={}", pkg.join(f).display());
    }
    if files.iter().all(|f| pkg.join(f).is_file()) {
        println!("cargo::rustc-cfg=viewer_wasm");
    }
}
