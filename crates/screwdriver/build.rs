//! With the `mujoco` feature: records MUJOCO_DYNAMIC_LINK_DIR (where
//! `crates/hand-sim/tools/fetch_mujoco.sh` put MuJoCo's shared library) as the run-time search
//! path of this package's programs, tests and benches, so they run without LD_LIBRARY_PATH.
//! hand-sim's build script checks the library itself. Without the feature it does nothing.

fn main() {
    println!("cargo::rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    if std::env::var_os("CARGO_FEATURE_MUJOCO").is_none() {
        return;
    }
    if let Some(dir) = std::env::var_os("MUJOCO_DYNAMIC_LINK_DIR") {
        println!(
            "cargo::rustc-link-arg=-Wl,-rpath,{}",
            std::path::Path::new(&dir).display()
        );
    }
}
