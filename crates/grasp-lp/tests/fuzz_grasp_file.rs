//! Property-based fuzzing of the JSON grasp file reader (`parse_grasp_file`), with a fixed
//! number of cases: arbitrary text and mutated files never panic; a generated file reads back
//! its contacts and settings; a file cut at any byte is an error or the same grasp. Found
//! cases are kept in `proptest-regressions/fuzz_grasp_file.txt`.
#![cfg(feature = "serde")]
#![allow(clippy::expect_used, clippy::unwrap_used)]

use grasp_lp::{parse_grasp_file, Formulation};
use proptest::prelude::*;

/// A contact: a position within 5 cm and a unit normal into the object.
fn contact() -> impl Strategy<Value = ([f64; 3], [f64; 3])> {
    let p = -0.05..0.05f64;
    (
        (p.clone(), p.clone(), p),
        (0.0..std::f64::consts::TAU, -0.9..0.9f64),
    )
        .prop_map(|((x, y, z), (phi, h))| {
            let r = (1.0f64 - h * h).sqrt();
            ([x, y, z], [-r * phi.cos(), -r * phi.sin(), h])
        })
}

/// A grasp file of `contacts` with friction `mu` and `facets` facets, LP or SOCP.
fn file(contacts: &[([f64; 3], [f64; 3])], mu: f64, facets: usize, socp: bool) -> String {
    let contacts: Vec<serde_json::Value> = contacts
        .iter()
        .map(|(p, n)| serde_json::json!({"position": p, "normal": n}))
        .collect();
    let formulation = if socp { "socp" } else { "lp" };
    serde_json::to_string_pretty(&serde_json::json!({
        "contacts": contacts, "mu": mu, "facets": facets, "formulation": formulation
    }))
    .unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_text_never_panics(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
        let _ = parse_grasp_file(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn a_generated_file_reads_back(
        contacts in proptest::collection::vec(contact(), 1..5),
        mu in 0.05..2.0f64,
        facets in 3usize..9,
        socp in any::<bool>(),
    ) {
        let (grasp, config) = parse_grasp_file(&file(&contacts, mu, facets, socp)).unwrap();
        prop_assert_eq!(grasp.contacts.len(), contacts.len());
        for (got, (p, n)) in grasp.contacts.iter().zip(&contacts) {
            prop_assert_eq!(got.position.coords.as_slice(), &p[..]);
            prop_assert_eq!(got.normal.as_slice(), &n[..]);
        }
        prop_assert_eq!((config.mu, config.facets), (mu, facets));
        prop_assert_eq!(config.formulation == Formulation::Socp, socp);
    }

    #[test]
    fn a_file_cut_at_any_byte_is_an_error_or_the_same_grasp(contacts in proptest::collection::vec(contact(), 1..3)) {
        let text = file(&contacts, 0.5, 4, false);
        let whole = parse_grasp_file(&text).unwrap();
        for cut in 0..text.len() {
            if let Ok(other) = parse_grasp_file(&text[..cut]) {
                prop_assert_eq!(&other, &whole, "cut at {}", cut);
            }
        }
    }

    #[test]
    fn a_mutated_file_never_panics(
        contacts in proptest::collection::vec(contact(), 1..4),
        edits in proptest::collection::vec((any::<usize>(), any::<u8>(), 0..3u8), 1..6),
    ) {
        let mut bytes = file(&contacts, 0.5, 4, false).into_bytes();
        for (at, byte, kind) in edits {
            let at = at % (bytes.len() + 1);
            match kind {
                0 if at < bytes.len() => bytes[at] = byte,
                1 => bytes.insert(at, byte),
                _ if at < bytes.len() => { bytes.remove(at); }
                _ => {}
            }
        }
        let _ = parse_grasp_file(&String::from_utf8_lossy(&bytes));
    }
}
