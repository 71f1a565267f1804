//! Build script: `GC_SOURCE_HASH`, a 64-bit FNV-1a hash of everything the library's results
//! can depend on: the files of src/ and data/ (the code, the shipped tables), Cargo.lock and
//! the workspace's Cargo.toml files (the dependencies' versions and features), the compiler
//! (`rustc -vV`), the target, the profile and optimisation level, the target features and
//! the flags given to rustc. The cache of built wheels keys its entries by it
//! (src/pipeline/model_cache.rs), so that an entry made by another build is not served.
use std::path::{Path, PathBuf};

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            files(&path, out);
        } else {
            out.push(path);
        }
    }
}

fn main() {
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"));
    let mut list = Vec::new();
    files(&root.join("src"), &mut list);
    files(&root.join("data"), &mut list);
    list.push(root.join("Cargo.lock"));
    // The workspace's manifests: a member's manifest can enable a feature of a dependency.
    list.push(root.join("Cargo.toml"));
    if let Ok(entries) = std::fs::read_dir(&root) {
        for entry in entries.flatten() {
            let manifest = entry.path().join("Cargo.toml");
            if manifest.is_file() {
                list.push(manifest);
            }
        }
    }
    list.sort();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut feed = |bytes: &[u8]| {
        for b in bytes {
            h ^= u64::from(*b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    };
    for path in &list {
        // The path relative to the crate, then the contents (a missing Cargo.lock counts as empty).
        let relative = path.strip_prefix(&root).unwrap_or(path);
        feed(relative.to_string_lossy().as_bytes());
        feed(&[0]);
        feed(&std::fs::read(path).unwrap_or_default());
        feed(&[0]);
    }
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let version = std::process::Command::new(&rustc).arg("-vV").output().ok().filter(|o| o.status.success());
    match &version {
        Some(output) => feed(&output.stdout),
        None => {
            // The hash then stands for "an unknown compiler": entries it keys are shared only
            // with builds that could not ask theirs either.
            println!("cargo:warning=`{rustc} -vV` failed: the cache of built wheels keys this build without the compiler's version");
            feed(b"rustc -vV failed");
        }
    }
    // The last five: matrixmultiply's compile-time block sizes (the window compliance's G^T G).
    let settings = [
        "TARGET",
        "PROFILE",
        "OPT_LEVEL",
        "CARGO_CFG_TARGET_FEATURE",
        "CARGO_ENCODED_RUSTFLAGS",
        "MATMUL_DGEMM_MC",
        "MATMUL_DGEMM_NC",
        "MATMUL_DGEMM_KC",
        "MATMUL_NUM_THREADS",
        "MATMUL_KC",
    ];
    for name in settings {
        feed(name.as_bytes());
        feed(&[0]);
        feed(std::env::var(name).unwrap_or_default().as_bytes());
        feed(&[0]);
    }
    println!("cargo:rustc-env=GC_SOURCE_HASH={h:016x}");
    println!("cargo:rerun-if-changed=src");
    println!("cargo:rerun-if-changed=data");
    println!("cargo:rerun-if-changed=Cargo.lock");
    for name in ["RUSTFLAGS", "CARGO_ENCODED_RUSTFLAGS", "RUSTC"].into_iter().chain(settings) {
        println!("cargo:rerun-if-env-changed={name}");
    }
    for path in list.iter().filter(|p| p.ends_with("Cargo.toml")) {
        println!("cargo:rerun-if-changed={}", path.display());
    }
}
