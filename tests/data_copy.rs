//! The data shipped in `data/` are byte-for-byte copies of the project's shared reference data
//! (`../shared/data`, or the directory in `GRINDING_CONTACT_SHARED_DATA`). The product itself
//! never reads `../shared`. Without that directory the test fails, unless `GC_ALLOW_SKIPS=1`
//! says that a checkout without the shared data is meant (the test then passes, and scripts/test
//! names the skip in its summary).

use std::path::Path;

const SHIPPED: [&str; 3] = ["validation_cases.csv", "wheels.csv", "process.csv"];

#[test]
fn shipped_data_files_equal_the_shared_reference_copies() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let shared = std::env::var_os("GRINDING_CONTACT_SHARED_DATA")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| root.join("../shared/data"));
    if !shared.is_dir() {
        let allowed = std::env::var("GC_ALLOW_SKIPS").is_ok_and(|v| v == "1");
        assert!(
            allowed,
            "{} does not exist: nothing to compare data/ against (set GRINDING_CONTACT_SHARED_DATA to the \
             shared data, or GC_ALLOW_SKIPS=1 to pass without the comparison)",
            shared.display()
        );
        // libtest captures the output of a passing test: the skip is written where
        // scripts/test reads it into its summary.
        let skips = Path::new(env!("CARGO_TARGET_TMPDIR")).join("skips");
        std::fs::create_dir_all(&skips).expect("the skips directory");
        let reason = format!(
            "data_copy: {} does not exist; data/ not compared (GC_ALLOW_SKIPS=1)\n",
            shared.display()
        );
        std::fs::write(skips.join("data_copy.txt"), reason).expect("the skip's record");
        return;
    }
    for name in SHIPPED {
        let ours = std::fs::read(root.join("data").join(name)).unwrap_or_else(|e| panic!("data/{name}: {e}"));
        let reference = std::fs::read(shared.join(name))
            .unwrap_or_else(|e| panic!("{}: {e}", shared.join(name).display()));
        assert!(ours == reference, "data/{name} differs from {}", shared.join(name).display());
    }
}
