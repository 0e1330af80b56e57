// Link against libgcut.so from the gcut source tree (build/lib, made by `make`),
// or from $GCUT_LIB_DIR.  The run-time search path is set to the same folder so
// `cargo test` runs without LD_LIBRARY_PATH.
use std::env;
use std::path::PathBuf;

fn main() {
    println!("cargo:rerun-if-env-changed=GCUT_LIB_DIR");
    println!("cargo:rerun-if-env-changed=GCUT_INDEX64");
    // `make INDEX64=1` builds libgcut with 64-bit ids: GCUT_INDEX64=1 selects c_long.
    println!("cargo:rustc-check-cfg=cfg(gcut_index64)");
    if env::var("GCUT_INDEX64").map(|v| v == "1").unwrap_or(false) {
        println!("cargo:rustc-cfg=gcut_index64");
    }
    let dir = match env::var("GCUT_LIB_DIR") {
        Ok(d) if !d.is_empty() => PathBuf::from(d),
        _ => {
            let manifest = PathBuf::from(env::var("CARGO_MANIFEST_DIR").unwrap());
            manifest.join("..").join("..").join("build").join("lib")
        }
    };
    let dir = dir.canonicalize().unwrap_or(dir);
    if !dir.join("libgcut.so").exists() {
        println!(
            "cargo:warning=libgcut.so not found in {} (run `make` first or set GCUT_LIB_DIR)",
            dir.display()
        );
    }
    println!("cargo:rerun-if-changed={}", dir.join("libgcut.so").display());
    println!("cargo:rustc-link-search=native={}", dir.display());
    println!("cargo:rustc-link-lib=dylib=gcut");
    println!("cargo:rustc-link-arg=-Wl,-rpath,{}", dir.display());
}
