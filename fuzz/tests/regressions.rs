//! Replays the committed seed corpus (`fuzz/corpus/<target>/*`) and the saved
//! inputs (`fuzz/regressions/<target>-<name>`: crashes found by fuzzing, and
//! hostile inputs found elsewhere) through the targets' checks, without
//! libFuzzer: `cd fuzz && cargo test` (run by .ci/run). A saved crash fails
//! here until the bug in the crate is fixed. `PENUMBRA_FUZZ_SHOW=1` prints
//! each input's Debug (Rust constructor syntax) first.

use std::fs;
use std::path::Path;

fn run(target: &str, data: &[u8]) {
    if std::env::var_os("PENUMBRA_FUZZ_SHOW").is_some() {
        eprintln!("{}", penumbra_fuzz::describe(target, data));
    }
    match target {
        "scene_json" => penumbra_fuzz::fuzz_scene_json(data),
        "small_polyhedra" => penumbra_fuzz::fuzz_small_polyhedra(data),
        "classification" => penumbra_fuzz::fuzz_classification(data),
        "light" => penumbra_fuzz::fuzz_light(data),
        other => panic!("unknown target {other}"),
    }
}

const TARGETS: [&str; 4] = ["scene_json", "small_polyhedra", "classification", "light"];

/// The files of a folder, sorted; a missing or unreadable folder fails the
/// test (it would otherwise replay nothing and pass).
fn files(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut v: Vec<_> = match fs::read_dir(dir) {
        Ok(rd) => rd.filter_map(|e| e.ok()).map(|e| e.path()).collect(),
        Err(e) => panic!("{}: {e}", dir.display()),
    };
    v.retain(|p| p.is_file());
    v.sort();
    v
}

#[test]
fn seed_corpus() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("corpus");
    for t in TARGETS {
        let seeds = files(&root.join(t));
        assert!(!seeds.is_empty(), "no seeds for {t}");
        for f in seeds {
            eprintln!("{t}: {}", f.display());
            run(t, &fs::read(&f).unwrap());
        }
    }
}

#[test]
fn saved_crashes() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("regressions");
    let saved = files(&dir);
    assert!(!saved.is_empty(), "{}: no saved inputs", dir.display());
    for f in saved {
        let name = f.file_name().unwrap().to_string_lossy().into_owned();
        // a file named for no target is a mistake (it would never be replayed)
        let t = TARGETS
            .iter()
            .find(|t| name.starts_with(&format!("{t}-")))
            .unwrap_or_else(|| panic!("{name}: not named <target>-<name> for a target"));
        eprintln!("{t}: {}", f.display());
        run(t, &fs::read(&f).unwrap());
    }
}
