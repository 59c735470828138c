//! Records the git commit the driver is built from, and whether tracked files differ from it, as
//! `MACC_GIT_COMMIT` and `MACC_GIT_MODIFIED` for `batch::Build` (the provenance of batch lines).
//! Outside a git checkout (a source archive, a registry download) neither is set.

use std::path::{Path, PathBuf};
use std::process::Command;

fn git(dir: &Path, args: &[&str]) -> Option<String> {
    let out = Command::new("git")
        .arg("-C")
        .arg(dir)
        .args(args)
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default());
    println!("cargo:rerun-if-changed=build.rs");
    let Some(top) = git(&manifest, &["rev-parse", "--show-toplevel"]) else {
        return;
    };
    let Some(commit) = git(&manifest, &["rev-parse", "HEAD"]) else {
        return;
    };
    // A commit or checkout moves HEAD and appends to its log; an edit changes the sources.
    if let Some(git_dir) = git(&manifest, &["rev-parse", "--absolute-git-dir"]) {
        let git_dir = PathBuf::from(git_dir);
        for file in ["HEAD", "logs/HEAD", "index"] {
            println!("cargo:rerun-if-changed={}", git_dir.join(file).display());
        }
    }
    let top = PathBuf::from(top);
    for part in ["crates", "Cargo.toml", "Cargo.lock"] {
        println!("cargo:rerun-if-changed={}", top.join(part).display());
    }
    let modified =
        git(&top, &["status", "--porcelain", "--untracked-files=no"]).map(|s| !s.is_empty());
    println!("cargo:rustc-env=MACC_GIT_COMMIT={commit}");
    if let Some(m) = modified {
        println!("cargo:rustc-env=MACC_GIT_MODIFIED={m}");
    }
}
