//! Shared by the FMU cdylibs: on ELF targets the library exports the FMI functions and
//! nothing else. rustc exports every `#[no_mangle]` function of every dependency (fmi-sys has
//! one, `callback_log`); `--exclude-libs ALL` keeps the symbols of the linked rlibs local and
//! `exports.map` names what is global.
fn main() {
    let map = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join("exports.map");
    println!("cargo:rerun-if-changed={}", map.display());
    let os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    if matches!(os.as_str(), "linux" | "freebsd" | "netbsd" | "openbsd" | "dragonfly") {
        println!("cargo:rustc-cdylib-link-arg=-Wl,--version-script={}", map.display());
        println!("cargo:rustc-cdylib-link-arg=-Wl,--exclude-libs,ALL");
    }
}
