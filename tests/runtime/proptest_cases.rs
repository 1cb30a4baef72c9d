//! Random and mutated case files never panic the case parser and validator:
//! every input gives either a case that passes the checks or an error that
//! names the file.

use proptest::prelude::*;

const FILE: &str = "case.toml";

/// A complete, valid case file to mutate.
const VALID: &str = r#"model = "flap_flap"

[parameters]
gamma = "-45 deg"
kb = 2900
Omega = "1043 rpm"

[initial]
q = ["9 deg", -0.157]
qdot = [1.0, -1]

[[excitation]]
coordinate = "beta"
amplitude = 60.0
rate = 2

[solver]
method = "dop853"
rtol = 1e-8
atol = 1e-10

[time]
start = 0.0
end = 5.5
samples = 200

[outputs]
plots = ["png", "svg"]
"#;

/// Parses `text`; panics (failing the property) only if the parser does, or
/// if its answer breaks the invariants of a valid case or of an error.
fn check(text: &str) -> Result<(), TestCaseError> {
    match blade::case::parse(text, FILE, &blade_models::REGISTRY, "lag_flap").map(|l| l.case) {
        Ok(case) => {
            let info = case.model.info();
            prop_assert_eq!(case.initial.len(), 2 * info.dof());
            prop_assert!(case.initial.iter().all(|x| x.is_finite()));
            prop_assert!(case.model.params().iter().all(|x| x.is_finite()));
            prop_assert!(case.time.check().is_ok(), "{:?}", case.time);
            prop_assert!(case.solver.method.check_tolerance("rtol", case.solver.rtol).is_ok());
            prop_assert!(case.solver.method.check_tolerance("atol", case.solver.atol).is_ok());
            let plots = &case.outputs.plots;
            prop_assert!(plots.iter().enumerate().all(|(i, f)| !plots[..i].contains(f)), "each plot format once: {:?}", plots);
            for term in &case.excitation.terms {
                prop_assert!(term.coordinate < info.dof() && term.amplitude.is_finite() && term.rate.is_finite());
            }
        }
        Err(e) => {
            let msg = e.to_string();
            prop_assert!(msg.starts_with(FILE), "{}", msg);
            if let Some((line, col)) = e.position {
                prop_assert!(line >= 1 && col >= 1, "{}", msg);
                prop_assert!(line <= text.lines().count().max(1) + 1, "{}: line {} of {} lines", msg, line, text.lines().count());
            }
        }
    }
    Ok(())
}

/// Values of every TOML type, including edge cases the checks must refuse.
fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<i64>().prop_map(|v| v.to_string()),
        any::<f64>().prop_map(|v| if v.is_finite() { format!("{v:?}") } else { "nan".to_owned() }),
        Just("inf".to_owned()),
        Just("-inf".to_owned()),
        Just("1e308".to_owned()),
        Just("0".to_owned()),
        Just("-0.0".to_owned()),
        Just("true".to_owned()),
        "\"[-+]?[0-9]{0,4}(\\.[0-9]{0,3})?(e[-+]?[0-9]{1,3})? ?(deg|rad|rpm|Hz|rad/s|N m/rad|kg|m|)\"",
        "\"[a-zA-Z_ é]{0,8}\"",
        Just("[]".to_owned()),
        Just("[1, 2]".to_owned()),
        Just("[\"9 deg\", \"1e400 rad\"]".to_owned()),
        Just("[1, 2, 3]".to_owned()),
        Just("[\"png\", \"gif\"]".to_owned()),
        Just("{ a = 1 }".to_owned()),
        Just("1979-05-27T07:32:00Z".to_owned()),
    ]
}

fn key() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("model"),
        Just("gamma"),
        Just("kb"),
        Just("Omega"),
        Just("gama"),
        Just("q"),
        Just("qdot"),
        Just("coordinate"),
        Just("amplitude"),
        Just("rate"),
        Just("method"),
        Just("rtol"),
        Just("atol"),
        Just("start"),
        Just("end"),
        Just("samples"),
        Just("plots"),
        Just("timeseries"),
        Just("excitation"),
        Just("unknown"),
    ]
    .prop_map(str::to_owned)
}

fn header() -> impl Strategy<Value = String> {
    prop_oneof![
        Just(""),
        Just("[parameters]"),
        Just("[initial]"),
        Just("[[excitation]]"),
        Just("[solver]"),
        Just("[time]"),
        Just("[outputs]"),
        Just("[time.extra]"),
        Just("[bogus]"),
    ]
    .prop_map(str::to_owned)
}

/// A case file made of known (and some unknown) sections and keys with values of any type.
fn structured() -> impl Strategy<Value = String> {
    let model = prop_oneof![Just(String::new()), Just("model = \"lag_flap\"\n".to_owned()), Just("model = \"flap_flap\"\n".to_owned()), Just("model = \"hinged_lag_arm\"\n".to_owned())];
    let section = (header(), prop::collection::vec((key(), value()), 0..5));
    (model, prop::collection::vec(section, 0..6)).prop_map(|(model, sections)| {
        let mut text = model;
        for (h, entries) in sections {
            text.push_str(&h);
            text.push('\n');
            for (k, v) in entries {
                text.push_str(&format!("{k} = {v}\n"));
            }
        }
        text
    })
}

/// One edit of a text: delete, insert or replace a run of characters.
#[derive(Debug, Clone)]
enum Edit {
    Delete(usize, usize),
    Insert(usize, String),
    Replace(usize, String),
}

fn edit() -> impl Strategy<Value = Edit> {
    let snippet = prop_oneof!["[ -~]{1,6}", Just("\"".to_owned()), Just("]".to_owned()), Just("\n[".to_owned()), Just("=".to_owned()), Just("-".to_owned()), Just("é".to_owned()), Just("1e999".to_owned())];
    prop_oneof![
        (any::<usize>(), 1..20usize).prop_map(|(at, n)| Edit::Delete(at, n)),
        (any::<usize>(), snippet.clone()).prop_map(|(at, s)| Edit::Insert(at, s)),
        (any::<usize>(), snippet).prop_map(|(at, s)| Edit::Replace(at, s)),
    ]
}

fn apply(text: &str, edits: &[Edit]) -> String {
    let mut chars: Vec<char> = text.chars().collect();
    for e in edits {
        let len = chars.len().max(1);
        match e {
            Edit::Delete(at, n) => {
                let at = at % len;
                let end = (at + n).min(chars.len());
                if at < end {
                    chars.drain(at..end);
                }
            }
            Edit::Insert(at, s) => {
                let at = at % (chars.len() + 1);
                chars.splice(at..at, s.chars());
            }
            Edit::Replace(at, s) => {
                let at = at % len;
                let end = (at + s.chars().count()).min(chars.len());
                chars.splice(at.min(end)..end, s.chars());
            }
        }
    }
    chars.into_iter().collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,200}") {
        check(&text)?;
    }

    #[test]
    fn structured_cases_never_panic(text in structured()) {
        check(&text)?;
    }

    #[test]
    fn mutated_valid_cases_never_panic(edits in prop::collection::vec(edit(), 1..6)) {
        check(&apply(VALID, &edits))?;
    }
}

#[test]
fn the_mutated_file_is_valid_unmutated() {
    let case = blade::case::parse(VALID, FILE, &blade_models::REGISTRY, "lag_flap").unwrap().case;
    assert_eq!(case.model.info().name, "flap_flap");
    assert_eq!(case.time.samples, 200);
}
