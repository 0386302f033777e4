//! Embeds the bus trace named by `RLV_TRACE` (a path, at build time) into the binary, or an
//! empty trace when it is unset (the binary then says how to build it).
use std::path::PathBuf;

fn main() {
    println!("cargo:rerun-if-env-changed=RLV_TRACE");
    let out = PathBuf::from(std::env::var_os("OUT_DIR").unwrap_or_default()).join("trace.bin");
    let bytes = match std::env::var_os("RLV_TRACE") {
        Some(path) => {
            let path = PathBuf::from(path);
            println!("cargo:rerun-if-changed={}", path.display());
            match std::fs::read(&path) {
                Ok(b) => b,
                Err(e) => {
                    println!("cargo::error=RLV_TRACE={}: {e}", path.display());
                    Vec::new()
                }
            }
        }
        None => Vec::new(),
    };
    if let Err(e) = std::fs::write(&out, bytes) {
        println!("cargo::error=cannot write {}: {e}", out.display());
    }
}
