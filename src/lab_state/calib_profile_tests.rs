//! A saved result's profile: the page's shape reads and is checked; a tampered one is refused
//! by its JSON path and rule.

use super::{check, SavedProfile, VerdictIn};
use crate::budget::Limits;
use crate::lab_state::saved_search::SpaceParam;

/// A std-curve result's profile as www/calib-profile.js saves it (two free parameters, 3
/// points each; cancelled, so a profile is short of its points).
const PROFILE: &str = r#"{"options":{"points":3,"mode":"profile"},"status":"cancelled","seconds":2.5,
  "report":{"profile_budget":6,"profile_evaluations":24,"evaluations_total":36,
   "threshold":{"kind":"standard-error","value":0.02,"best":0.3,"lowest":0.3,"level":0.32,"what":"standard error"},
   "identifiability":[{"name":"t","best":1.1,"interval":[0.9,1.3],"verdict":"determined","at_bound":null},
    {"name":"a_max","best":1.1,"interval":[0.5,2],"verdict":"unidentified","at_bound":"both"}],
   "profile":[{"name":"t","values":[0.5,1.25,2],"objective":[0.9,0.31,null],"mode":"profile","lo":0.5,"hi":2},
    {"name":"a_max","values":[0.5],"objective":[0.3],"mode":"profile","lo":0.5,"hi":2}],
   "best_improved":false,
   "advice":[[null,"flat over the range: fix a_max or fit data that moves it"]]}}"#;

fn space() -> Vec<SpaceParam> {
    ["t", "a_max"]
        .map(|name| SpaceParam {
            name: name.into(),
            unit: "s".into(),
            lo: 0.5,
            hi: 2.0,
        })
        .to_vec()
}

/// Reads and checks `text` as a result with [`space`] saves it: the field refused (its JSON
/// path) and why.
fn read(text: &str) -> Result<SavedProfile, (String, String)> {
    let mut de = serde_json::Deserializer::from_str(text);
    let p: SavedProfile = serde_path_to_error::deserialize(&mut de)
        .map_err(|e| (e.path().to_string(), e.inner().to_string()))?;
    check(&p, &space(), 1.0, &Limits::default()).map_err(|e| (e.field, e.message))?;
    Ok(p)
}

fn bad(from: &str, to: &str) -> (String, String) {
    assert!(PROFILE.contains(from), "{from}");
    read(&PROFILE.replacen(from, to, 1)).expect_err(to)
}

#[test]
fn a_saved_profile_reads_back_exactly_and_a_link_may_leave_its_points_out() {
    let p = read(PROFILE).unwrap();
    assert_eq!(p.options.points, 3);
    let ids = p.report.identifiability.as_ref().unwrap();
    assert_eq!(ids[1].verdict, VerdictIn::Unidentified);
    assert_eq!(p.report.profile.as_ref().unwrap()[0].objective[2], None);
    let again = serde_json::to_string(&p).unwrap();
    assert_eq!(read(&again).unwrap(), p);
    // without the points (a link's summary)
    let mut v: serde_json::Value = serde_json::from_str(PROFILE).unwrap();
    v["report"].as_object_mut().unwrap().remove("profile");
    let p = read(&v.to_string()).unwrap();
    assert!(p.report.profile.is_none());
}

#[test]
fn a_tampered_profile_is_refused_by_its_path_and_rule() {
    // an unknown field, a verdict the core has not, a counter past its total
    let (f, m) = bad(
        r#""best_improved":false"#,
        r#""best_improved":false,"zz":1"#,
    );
    assert_eq!(f, "report.zz", "{m}");
    let (f, m) = bad(r#""verdict":"determined""#, r#""verdict":"sure""#);
    assert_eq!(f, "report.identifiability[0].verdict", "{m}");
    let (f, m) = bad(r#""profile_evaluations":24"#, r#""profile_evaluations":37"#);
    assert_eq!(f, "report.profile_evaluations", "{m}");
    assert!(m.contains("0 to 36"), "{m}");
    // the verdicts and profiles are the result's free parameters, in order
    let (f, m) = bad(r#"{"name":"a_max","best":1.1"#, r#"{"name":"b","best":1.1"#);
    assert_eq!(f, "report.identifiability[1].name", "{m}");
    let (f, _) = bad(
        r#"{"name":"a_max","values":[0.5]"#,
        r#"{"name":"t","values":[0.5]"#,
    );
    assert_eq!(f, "report.profile[1].name");
    // a profile inside its bounds, increasing, no more points than asked for
    let (f, m) = bad(r#""values":[0.5,1.25,2]"#, r#""values":[0.5,1.25,2.5]"#);
    assert_eq!(f, "report.profile[0].values[2]", "{m}");
    let (f, _) = bad(r#""values":[0.5,1.25,2]"#, r#""values":[0.5,0.4,2]"#);
    assert_eq!(f, "report.profile[0].values[1]");
    let (f, m) = bad(r#""points":3"#, r#""points":2"#);
    assert_eq!(f, "report.profile[0].objective", "{m}");
    let (f, _) = bad(
        r#""profile","lo":0.5,"hi":2}]"#,
        r#""profile","lo":0.5,"hi":3}]"#,
    );
    assert_eq!(f, "report.profile[1]");
    // the options as the core checks them, the interval ordered, the advice one per parameter
    let (f, m) = bad(r#""points":3"#, r#""points":1"#);
    assert_eq!(f, "options.points", "{m}");
    let (f, _) = bad(r#""interval":[0.9,1.3]"#, r#""interval":[1.3,0.9]"#);
    assert_eq!(f, "report.identifiability[0]");
    let (f, m) = bad(r#""advice":[[null,"#, r#""advice":[["#);
    assert_eq!(f, "report.advice[0]", "{m}");
    // a std curve has no followers
    let (f, _) = bad(
        r#""best_improved":false"#,
        r#""best_improved":false,"follower_profiles":[]"#,
    );
    assert_eq!(f, "report");
    let (f, _) = bad(r#""seconds":2.5"#, r#""seconds":-1"#);
    assert_eq!(f, "seconds");
}
