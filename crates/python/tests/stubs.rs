//! The type stubs (`python/egoradar/_native.pyi`) against the extension module's code: every
//! class and module function the module registers has a stub, and each function's stub takes
//! the same parameters, in the same order, as its `#[pyo3(signature = …)]`.

use std::collections::BTreeMap;
use std::path::Path;

fn read(rel: &str) -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(rel);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// Top-level comma-separated items of `s` (brackets and Rust generics nest).
fn split_top(s: &str) -> Vec<String> {
    let (mut out, mut cur, mut depth) = (Vec::new(), String::new(), 0i32);
    for ch in s.chars() {
        match ch {
            '(' | '[' | '{' | '<' => depth += 1,
            ')' | ']' | '}' | '>' => depth -= 1,
            ',' if depth == 0 => {
                out.push(std::mem::take(&mut cur));
                continue;
            }
            _ => {}
        }
        cur.push(ch);
    }
    out.push(cur);
    out.into_iter()
        .map(|x| x.trim().to_string())
        .filter(|x| !x.is_empty())
        .collect()
}

/// The text between the parenthesis at `open` and its match.
fn parens(s: &str, open: usize) -> &str {
    let mut depth = 0;
    for (i, ch) in s[open..].char_indices() {
        match ch {
            '(' => depth += 1,
            ')' => {
                depth -= 1;
                if depth == 0 {
                    return &s[open + 1..open + i];
                }
            }
            _ => {}
        }
    }
    panic!("unbalanced parenthesis at {open}")
}

/// `#[pyfunction]`s of a source file: name → parameter names (from `signature`, else from the
/// Rust parameters without `py`).
fn rust_functions(src: &str) -> BTreeMap<String, Vec<String>> {
    let mut out = BTreeMap::new();
    for (at, _) in src.match_indices("#[pyfunction]") {
        let rest = &src[at..];
        let fn_at = rest.find("fn ").expect("fn after #[pyfunction]");
        let name: String = rest[fn_at + 3..]
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        let head = &rest[..fn_at];
        let params: Vec<String> = match head.find("signature = (") {
            Some(s) => split_top(parens(head, s + "signature = ".len())),
            None => {
                let open = fn_at + rest[fn_at..].find('(').unwrap();
                split_top(parens(rest, open))
                    .into_iter()
                    .filter(|p| !p.starts_with("py:"))
                    .collect()
            }
        }
        .iter()
        .map(|p| p.split(['=', ':']).next().unwrap().trim().to_string())
        .collect();
        out.insert(name, params);
    }
    out
}

/// Module-level `def`s of the stub file: name → parameter names.
fn stub_functions(pyi: &str) -> BTreeMap<String, Vec<String>> {
    let mut out = BTreeMap::new();
    for (at, _) in pyi.match_indices("\ndef ") {
        let rest = &pyi[at + 5..];
        let name: String = rest
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        let open = rest.find('(').unwrap();
        let params = split_top(parens(rest, open))
            .iter()
            .map(|p| p.split([':', '=']).next().unwrap().trim().to_string())
            .collect();
        out.insert(name, params);
    }
    out
}

#[test]
fn every_registered_function_has_a_stub_with_its_parameters() {
    let lib = read("src/lib.rs");
    let pyi = read("../../python/egoradar/_native.pyi");
    let stubs = stub_functions(&pyi);
    let mut checked = 0;
    for (at, _) in lib.match_indices("wrap_pyfunction!(") {
        let path: String = lib[at + "wrap_pyfunction!(".len()..]
            .chars()
            .take_while(|c| *c != ',')
            .collect();
        let (module, name) = path.split_once("::").expect("module::function");
        let funcs = rust_functions(&read(&format!("src/{module}.rs")));
        let rust = funcs
            .get(name)
            .unwrap_or_else(|| panic!("{path}: no #[pyfunction]"));
        let stub = stubs
            .get(name)
            .unwrap_or_else(|| panic!("{name}: registered but not in _native.pyi"));
        assert_eq!(rust, stub, "{name}: parameters of the code vs the stub");
        checked += 1;
    }
    assert!(checked >= 6, "{checked} functions");
}

#[test]
fn every_registered_class_and_exception_has_a_stub() {
    let lib = read("src/lib.rs");
    let pyi = read("../../python/egoradar/_native.pyi");
    let mut names = Vec::new();
    for (at, _) in lib.match_indices("add_class::<") {
        let path: String = lib[at + "add_class::<".len()..]
            .chars()
            .take_while(|c| *c != '>')
            .collect();
        let (module, ty) = path.split_once("::").unwrap();
        let src = read(&format!("src/{module}.rs"));
        let def = src
            .find(&format!("pub struct {ty}"))
            .unwrap_or_else(|| panic!("{path}: no struct"));
        let attr_at = src[..def].rfind("#[pyclass(").unwrap();
        let attr = &src[attr_at..def];
        let n = attr.split("name = \"").nth(1).unwrap();
        names.push(n[..n.find('"').unwrap()].to_string());
    }
    for (at, _) in lib.match_indices("m.add(\"") {
        let n = &lib[at + 7..];
        let n = &n[..n.find('"').unwrap()];
        if n.ends_with("Error") {
            names.push(n.to_string());
        }
    }
    assert!(names.len() >= 5, "{names:?}");
    for n in &names {
        assert!(
            pyi.contains(&format!("\nclass {n}:")) || pyi.contains(&format!("\nclass {n}(")),
            "{n}: registered but no `class {n}` in _native.pyi"
        );
    }
}
