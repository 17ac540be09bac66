//! Structural fuzzing of every input format, in-process: the shipped scenario, property
//! spec, state file and a witness, mutated (a value's type changed, a key dropped or
//! duplicated, an extreme number, the file cut short) and handed to the parser and checks
//! each command runs on them. Whatever the mutation, nothing panics and every refusal
//! names where it is: a field path, or for a file that is no longer TOML/JSON at all, the
//! line.

use crate::common;

use corral::certify::{self, spec::PropertySpec, Property, Witness};
use corral::error::CorralError;
use corral::io::StateFile;
use corral::scenario::{Overrides, Scenario};
use proptest::prelude::*;
use serde_json::Value;

/// A mutation of a document's tree.
#[derive(Debug, Clone, Copy)]
enum Mutation {
    /// a value replaced by one of another type
    ChangeType,
    /// a key removed
    DropKey,
    /// a key written twice (text level)
    DuplicateKey,
    /// a number replaced by an extreme one
    Extreme,
    /// the text cut at a byte
    Cut,
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        Just(Mutation::ChangeType),
        Just(Mutation::DropKey),
        Just(Mutation::DuplicateKey),
        Just(Mutation::Extreme),
        Just(Mutation::Cut),
    ]
}

/// Every path to a node of a JSON tree, as (keys/indices).
fn paths(v: &Value, at: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    out.push(at.clone());
    match v {
        Value::Object(m) => {
            for (k, c) in m {
                at.push(k.clone());
                paths(c, at, out);
                at.pop();
            }
        }
        Value::Array(a) => {
            for (i, c) in a.iter().enumerate() {
                at.push(i.to_string());
                paths(c, at, out);
                at.pop();
            }
        }
        _ => {}
    }
}

fn node<'a>(v: &'a mut Value, path: &[String]) -> &'a mut Value {
    path.iter().fold(v, |n, k| match n {
        Value::Object(m) => m.get_mut(k).unwrap(),
        Value::Array(a) => &mut a[k.parse::<usize>().unwrap()],
        _ => unreachable!(),
    })
}

const EXTREMES: [f64; 8] = [1e308, -1e308, 0.0, -0.0, 5e-324, 1.8e19, -1.0, 4294967296.0];

/// Mutate a tree (JSON model of the document) by `m`, choosing with `pick`.
fn mutate_tree(v: &mut Value, m: Mutation, pick: u64) {
    let mut all = Vec::new();
    paths(v, &mut Vec::new(), &mut all);
    let p = &all[1 + (pick as usize) % (all.len() - 1)];
    match m {
        Mutation::ChangeType => {
            let n = node(v, p);
            *n = match n {
                Value::Number(_) => Value::String("2.5".into()),
                Value::String(_) => Value::from(7),
                Value::Array(_) => Value::from(1.5),
                Value::Object(_) => Value::Array(vec![Value::from(1)]),
                Value::Bool(_) => Value::String("yes".into()),
                Value::Null => Value::from(0),
            };
        }
        Mutation::DropKey => {
            let (last, parent) = p.split_last().unwrap();
            match node(v, parent) {
                Value::Object(m) => {
                    m.remove(last);
                }
                Value::Array(a) => {
                    a.remove(last.parse::<usize>().unwrap());
                }
                _ => {}
            }
        }
        Mutation::Extreme | Mutation::DuplicateKey | Mutation::Cut => {
            // the numbers only: the first number at or after the picked node
            if let Some(q) = all
                .iter()
                .cycle()
                .skip(1 + (pick as usize) % (all.len() - 1))
                .take(all.len())
                .find(|q| node(&mut v.clone(), q).is_number())
            {
                *node(v, q) = serde_json::Number::from_f64(EXTREMES[(pick >> 8) as usize % EXTREMES.len()])
                    .map(Value::Number)
                    .unwrap_or(Value::from(0));
            }
        }
    }
}

/// Whether a refusal says where: a field path (a key of the document, or `--flag`), or,
/// for text that no longer parses at all, a line.
fn names_its_place(e: &CorralError, keys: &[String]) -> bool {
    let msg = e.to_string();
    if msg.contains('\n') || msg.is_empty() {
        return false;
    }
    match e {
        CorralError::Invalid { field, .. } => !field.is_empty(),
        CorralError::Parse { .. } => msg.contains("line ") || keys.iter().any(|k| msg.contains(k.as_str())),
        _ => true,
    }
}

fn keys_of(v: &Value, out: &mut Vec<String>) {
    match v {
        Value::Object(m) => {
            for (k, c) in m {
                out.push(k.clone());
                keys_of(c, out);
            }
        }
        Value::Array(a) => a.iter().for_each(|c| keys_of(c, out)),
        _ => {}
    }
}

/// The text of a mutated document: TOML or JSON from the tree, or the original text cut or
/// with a key line duplicated.
fn mutated_text(src: &str, tree: &Value, m: Mutation, pick: u64, toml_format: bool) -> String {
    match m {
        Mutation::Cut => {
            src[..src.char_indices().map(|c| c.0).nth((pick as usize) % src.chars().count()).unwrap_or(0)].to_string()
        }
        Mutation::DuplicateKey => {
            let lines: Vec<&str> = src.lines().collect();
            let keyed: Vec<usize> =
                (0..lines.len()).filter(|&i| lines[i].contains(if toml_format { " = " } else { "\": " })).collect();
            let at = keyed[(pick as usize) % keyed.len()];
            let mut out: Vec<&str> = lines.clone();
            out.insert(at + 1, lines[at]);
            out.join("\n")
        }
        _ => {
            let mut t = tree.clone();
            mutate_tree(&mut t, m, pick);
            if toml_format {
                let tv: toml::Value = serde_json::from_value(t).unwrap_or(toml::Value::Integer(0));
                toml::to_string(&tv).unwrap_or_default()
            } else {
                serde_json::to_string_pretty(&t).unwrap()
            }
        }
    }
}

fn scenario_src() -> &'static str {
    include_str!("../../scenarios/paper.toml")
}

fn as_tree_toml(src: &str) -> Value {
    serde_json::to_value(toml::from_str::<toml::Value>(src).unwrap()).unwrap()
}

/// A witness of the identity at the paper scenario's initial state (replays as not
/// confirmed: the exact controller has no such violation) — a well-formed starting point.
fn witness_src() -> String {
    let s = common::paper();
    let spec = PropertySpec::parse(certify::spec::DEFAULT_SPEC).unwrap();
    let w = Witness::new(
        Property::LyapunovIdentity,
        &s,
        &spec,
        StateFile::from_point(&s.system, &s.initial),
        0.0,
        spec.tolerances.identity,
        "fuzz",
    )
    .unwrap();
    serde_json::to_string_pretty(&w).unwrap()
}

/// Run a closure and turn a panic into a failure message.
fn no_panic<T>(what: &str, f: impl FnOnce() -> T) -> std::result::Result<T, TestCaseError> {
    // a scenario may hold a user's law (a trait object): a panic is what is tested, not
    // what state it leaves
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f))
        .map_err(|_| TestCaseError::fail(format!("{what}: panicked")))
}

proptest! {
    #![proptest_config(ProptestConfig { failure_persistence: None, ..crate::common::cases(160) })]

    #[test]
    fn a_mutated_scenario_is_parsed_or_refused_with_its_field(m in mutation(), pick in any::<u64>()) {
        let src = scenario_src();
        let tree = as_tree_toml(src);
        let mut keys = Vec::new();
        keys_of(&tree, &mut keys);
        let text = mutated_text(src, &tree, m, pick, true);
        let r = no_panic("scenario", || Scenario::parse(&text, &Overrides::default()))?;
        if let Err(e) = r {
            prop_assert!(names_its_place(&e, &keys), "{m:?}: {e}");
        }
    }

    #[test]
    fn a_mutated_spec_is_parsed_or_refused_with_its_field(m in mutation(), pick in any::<u64>()) {
        let src = certify::spec::DEFAULT_SPEC;
        let tree = as_tree_toml(src);
        let mut keys = Vec::new();
        keys_of(&tree, &mut keys);
        let text = mutated_text(src, &tree, m, pick, true);
        let r = no_panic("spec", || PropertySpec::parse(&text))?;
        if let Err(e) = r {
            prop_assert!(names_its_place(&e, &keys), "{m:?}: {e}");
        }
    }

    #[test]
    fn a_mutated_state_file_is_read_or_refused_with_its_field(m in mutation(), pick in any::<u64>()) {
        let src = include_str!("../../scenarios/states/paper-moving.json");
        let tree: Value = serde_json::from_str(src).unwrap();
        let mut keys = vec!["state".to_string(), "q".to_string(), "theta_hat".to_string(), "t".to_string()];
        keys_of(&tree, &mut keys);
        let text = mutated_text(src, &tree, m, pick, false);
        let s = common::paper();
        let r = no_panic("state", || {
            let st: StateFile = corral::io::from_json(&text, "state")?;
            let pt = st.to_point(&s.system)?;
            corral::io::state::check_domain(&s.system, &pt)?;
            Ok::<_, CorralError>(corral::lyapunov::evaluate(&s.system, &pt))
        })?;
        if let Err(e) = r {
            prop_assert!(names_its_place(&e, &keys), "{m:?}: {e}");
        }
    }

    #[test]
    fn a_mutated_witness_is_replayed_or_refused_with_its_field(m in mutation(), pick in any::<u64>()) {
        let src = witness_src();
        let tree: Value = serde_json::from_str(&src).unwrap();
        let mut keys = vec!["witness".to_string()];
        keys_of(&tree, &mut keys);
        let text = mutated_text(&src, &tree, m, pick, false);
        let r = no_panic("witness", || {
            let w: Witness = corral::io::from_json(&text, "witness")?;
            certify::replay(&w)
        })?;
        match r {
            Err(e) => prop_assert!(names_its_place(&e, &keys), "{m:?}: {e}"),
            // a mutation never turns the exact controller's state into a confirmed violation
            Ok(rep) => prop_assert!(!rep.confirmed || m_changes_claim(&text), "{m:?}: confirmed {rep:?}"),
        }
    }
}

/// Whether a mutated witness names another controller than the exact one (then a
/// confirmed violation can be genuine: the planted bugs violate the identity).
fn m_changes_claim(text: &str) -> bool {
    serde_json::from_str::<Value>(text)
        .ok()
        .and_then(|v| v["options"]["controller"].as_str().map(|c| c != "exact"))
        .unwrap_or(true)
}
