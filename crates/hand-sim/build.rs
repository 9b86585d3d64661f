//! With the `mujoco` feature: checks that MuJoCo 3.17.0's shared library is where
//! `MUJOCO_DYNAMIC_LINK_DIR` says, with a message naming the script that fetches it, and
//! records that folder as the run-time search path of this package's tests, examples and
//! benches. Without the feature it does nothing.

use std::path::Path;

const LIBRARY: &str = "libmujoco.so.3.17.0";
const HOW: &str = "run `eval \"$(crates/hand-sim/tools/fetch_mujoco.sh)\"` from the workspace \
                   root, then build again";

fn main() {
    println!("cargo::rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    if std::env::var_os("CARGO_FEATURE_MUJOCO").is_none() {
        return;
    }
    let Some(dir) = std::env::var_os("MUJOCO_DYNAMIC_LINK_DIR") else {
        panic!(
            "hand-sim's `mujoco` feature needs MuJoCo 3.17.0 and MUJOCO_DYNAMIC_LINK_DIR: {HOW}"
        );
    };
    let dir = Path::new(&dir);
    if !dir.join(LIBRARY).is_file() {
        panic!(
            "hand-sim's `mujoco` feature needs MuJoCo 3.17.0 ({LIBRARY}), which is not in \
             MUJOCO_DYNAMIC_LINK_DIR={}: {HOW}",
            dir.display()
        );
    }
    println!("cargo::rustc-link-arg=-Wl,-rpath,{}", dir.display());
}
