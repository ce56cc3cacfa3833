//! The house holds together: every path a comment or a guide names exists, and every kernel in
//! the kernel list has its files under its one name.

use std::path::{Path, PathBuf};

/// The repository root (the library's manifest directory).
fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every file under `dir` (recursively) whose name ends in one of `exts`, skipping `target`
/// and hidden directories.
fn files(dir: &Path, exts: &[&str], out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        let name = e.file_name().to_string_lossy().to_string();
        if p.is_dir() {
            if name != "target" && !name.starts_with('.') {
                files(&p, exts, out);
            }
        } else if exts.iter().any(|x| name.ends_with(x)) {
            out.push(p);
        }
    }
}

/// Paths such as `src/cpu/sample2d.rs`, `tests/all/plan.rs`, `kernels/common.wgsl` in `text`.
fn named_paths(text: &str) -> Vec<String> {
    const TOPS: [&str; 10] = [
        "src/",
        "tests/",
        "kernels/",
        "benches/",
        "docs/",
        "examples/",
        "tools/",
        "scenes/",
        "cli/",
        "python/",
    ];
    const EXTS: [&str; 6] = [".rs", ".wgsl", ".md", ".toml", ".py", ".sh"];
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let is_path = |c: u8| c.is_ascii_alphanumeric() || b"_./-".contains(&c);
    let mut i = 0;
    while i < bytes.len() {
        let starts = (i == 0 || !is_path(bytes[i - 1]))
            && TOPS.iter().any(|t| bytes[i..].starts_with(t.as_bytes()));
        if !starts {
            i += 1;
            continue;
        }
        let mut j = i;
        while j < bytes.len() && is_path(bytes[j]) {
            j += 1;
        }
        let p = text[i..j].trim_end_matches(['.', '-', '/']);
        if EXTS.iter().any(|x| p.ends_with(x)) && !p.contains("NAME") {
            out.push(p.to_string());
        }
        i = j.max(i + 1);
    }
    out
}

/// Every `src/…rs`, `tests/…rs`, `kernels/…wgsl` (and the like) named in a source file, a
/// kernel, a guide or a script exists, at the root or beside the file that names it (an
/// `include_str!` path).
#[test]
fn every_named_path_exists() {
    let root = root();
    let mut all = Vec::new();
    for top in [
        "src", "cli", "python", "tests", "kernels", "benches", "docs", "examples", "tools", ".ci",
    ] {
        files(
            &root.join(top),
            &[".rs", ".wgsl", ".md", ".py", ".sh", "run"],
            &mut all,
        );
    }
    all.push(root.join("README.md"));
    all.push(root.join("Cargo.toml"));
    let (mut checked, mut missing) = (0, Vec::new());
    for f in &all {
        let Ok(text) = std::fs::read_to_string(f) else {
            continue;
        };
        for p in named_paths(&text) {
            checked += 1;
            let beside = f.parent().map(|d| d.join(&p));
            if !root.join(&p).exists() && !beside.is_some_and(|b| b.exists()) {
                let at = f.strip_prefix(&root).unwrap_or(f).display().to_string();
                missing.push(format!("{at} names {p}"));
            }
        }
    }
    eprintln!("{checked} named paths checked in {} files", all.len());
    assert!(checked > 100, "the scan found only {checked} paths");
    assert!(
        missing.is_empty(),
        "paths that do not exist:\n{}",
        missing.join("\n")
    );
}

/// Every kernel in the list has its WGSL, its description, its CPU twin and its GPU host code
/// under its one name, and its name is its file's stem.
#[test]
fn every_kernel_has_its_files() {
    let root = root();
    for name in texsample::kernels::ALL_NAMES {
        for f in [
            format!("kernels/{name}.wgsl"),
            format!("src/kernels/{name}.rs"),
            format!("src/cpu/{name}.rs"),
            format!("src/gpu/{name}.rs"),
        ] {
            assert!(root.join(&f).exists(), "kernel {name}: {f} is missing");
        }
    }
    let names: Vec<String> = texsample::kernels::all_sources()
        .into_iter()
        .map(|(n, _)| n.split('/').next().unwrap().to_string())
        .collect();
    for name in texsample::kernels::ALL_NAMES {
        assert!(
            names.iter().any(|n| n == name),
            "{name} has no module in all_sources"
        );
    }
    eprintln!(
        "{} kernels, {} modules",
        texsample::kernels::ALL_NAMES.len(),
        names.len()
    );
}
