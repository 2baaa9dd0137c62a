//! Embeds the default suite (`scenes/paper/*.toml`) and the radar configurations
//! (`scenes/radar/*.cfg`) into the library, so `egoradar bench` works from any directory.

use std::fmt::Write;
use std::path::Path;

fn list(dir: &Path, ext: &str) -> Vec<std::path::PathBuf> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == ext))
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let root = root.canonicalize().expect("scenes/ exists beside crates/");
    println!("cargo::rerun-if-changed={}", root.join("paper").display());
    println!("cargo::rerun-if-changed={}", root.join("radar").display());
    let mut out = String::from("/// Embedded default suite: (file name, TOML text).\n");
    out.push_str("pub(crate) static EMBEDDED_SCENES: &[(&str, &str)] = &[\n");
    for p in list(&root.join("paper"), "toml") {
        println!("cargo::rerun-if-changed={}", p.display());
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        let _ = writeln!(
            out,
            "    ({name:?}, include_str!({:?})),",
            p.display().to_string()
        );
    }
    out.push_str("];\n/// Embedded radar configurations: (path relative to scenes/, text).\n");
    out.push_str("pub(crate) static EMBEDDED_CFGS: &[(&str, &str)] = &[\n");
    for p in list(&root.join("radar"), "cfg") {
        println!("cargo::rerun-if-changed={}", p.display());
        let name = format!("radar/{}", p.file_name().unwrap().to_string_lossy());
        let _ = writeln!(
            out,
            "    ({name:?}, include_str!({:?})),",
            p.display().to_string()
        );
    }
    out.push_str("];\n");
    let dest = Path::new(&std::env::var("OUT_DIR").unwrap()).join("embedded.rs");
    std::fs::write(dest, out).unwrap();
}
