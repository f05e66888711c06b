//! Generic experiment platoon CSV: column choice, units, window, missing values, errors.

use platoon_lab::ngsim::{mean_std, ProblemKind};

use platoon_lab::experiment::{
    parse_platoon_csv, platoon_csv_columns, PlatoonCsvOptions, SpeedColumns, SpeedUnit,
};

/// Car k's speed (km/h) at sample s: 40 + (1 + k)·sin(s/7): the s.d. grows with k.
fn speed(k: usize, s: usize) -> f64 {
    40.0 + (1.0 + k as f64) * (s as f64 / 7.0).sin()
}

fn csv(delim: &str) -> String {
    let mut out = ["t", "x1", "v1", "v2", "v3", "v4", "v5", "note"].join(delim);
    out.push_str("\r\n");
    for s in 0..300 {
        let mut row = vec![format!("{:.1}", s as f64 * 0.5), format!("{}", s * 3)];
        row.extend((0..5).map(|k| format!("{:.4}", speed(k, s))));
        row.push("ok".into());
        out.push_str(&row.join(delim));
        out.push_str("\r\n");
    }
    out
}

fn opts(cols: SpeedColumns, unit: SpeedUnit) -> PlatoonCsvOptions {
    PlatoonCsvOptions {
        file_name: "exp.csv".into(),
        time_column: "T".into(),
        speed_columns: cols,
        unit,
        window: None,
    }
}

#[test]
fn pattern_unit_and_order() {
    let p = parse_platoon_csv(
        csv(",").as_bytes(),
        &opts(
            SpeedColumns::Pattern("v*".into()),
            SpeedUnit::KilometresPerHour,
        ),
    )
    .unwrap();
    assert_eq!(p.curve.columns, vec!["v1", "v2", "v3", "v4", "v5"]);
    assert_eq!(p.curve.cars, 5);
    for k in 0..5 {
        // Expected: s.d. of the written (4-decimal) km/h values, in m/s.
        let (_, sd) =
            mean_std((0..300).map(|s| format!("{:.4}", speed(k, s)).parse::<f64>().unwrap() / 3.6))
                .unwrap();
        assert!((p.curve.std[k] - sd).abs() < 1e-12, "car {k}");
        assert_eq!(p.curve.samples[k], 300);
    }
    assert!(p.curve.std.windows(2).all(|w| w[1] > w[0]));
    // The same file read as m/s gives 3.6 times the km/h result in m/s.
    let q = parse_platoon_csv(
        csv(";").as_bytes(),
        &opts(
            SpeedColumns::Pattern("V?".into()),
            SpeedUnit::MetresPerSecond,
        ),
    )
    .unwrap();
    for k in 0..5 {
        assert!((q.curve.std[k] - 3.6 * p.curve.std[k]).abs() < 1e-9);
    }
    // A list keeps its order.
    let names = SpeedColumns::Names(vec!["v3".into(), " V1 ".into()]);
    let r = parse_platoon_csv(csv("\t").as_bytes(), &opts(names, SpeedUnit::MilesPerHour)).unwrap();
    assert_eq!(r.curve.columns, vec!["v3", "v1"]);
    assert!((r.curve.std[1] - p.curve.std[0] * 3.6 * 0.44704).abs() < 1e-9);
    let json = serde_json::to_value(&r.curve).unwrap();
    assert_eq!(json["cars"], 2);
    assert_eq!(json["unit"], "mph");
}

#[test]
fn window_missing_values_and_headerless() {
    let mut o = opts(
        SpeedColumns::Pattern("v*".into()),
        SpeedUnit::MetresPerSecond,
    );
    o.window = Some((10.0, 20.0));
    let p = parse_platoon_csv(csv(",").as_bytes(), &o).unwrap();
    assert_eq!(p.curve.samples, vec![21; 5]);
    let (_, sd) =
        mean_std((20..=40).map(|s| format!("{:.4}", speed(2, s)).parse::<f64>().unwrap())).unwrap();
    assert!((p.curve.std[2] - sd).abs() < 1e-12);

    let text = "time,a,b\n0,10,\n1,12,NaN\n2,14,5\n3,16,7\n";
    let o = PlatoonCsvOptions {
        file_name: "m.csv".into(),
        time_column: "time".into(),
        speed_columns: SpeedColumns::Names(vec!["a".into(), "b".into()]),
        unit: SpeedUnit::MetresPerSecond,
        window: None,
    };
    let p = parse_platoon_csv(text.as_bytes(), &o).unwrap();
    assert_eq!(p.curve.samples, vec![4, 2]);
    assert!((p.curve.std[0] - 5f64.sqrt()).abs() < 1e-12);
    assert!((p.curve.std[1] - 1.0).abs() < 1e-12);

    // No header: columns are named 1, 2, ...
    let text = "0 10 20\n1 11 22\n2 12 24\n";
    let o = PlatoonCsvOptions {
        time_column: "1".into(),
        speed_columns: SpeedColumns::Pattern("*".into()),
        ..o
    };
    let p = parse_platoon_csv(text.as_bytes(), &o).unwrap();
    assert_eq!(p.curve.columns, vec!["2", "3"]);
    assert!((p.curve.std[1] - (8f64 / 3.0).sqrt()).abs() < 1e-12);
}

#[test]
fn errors_name_line_and_column() {
    let o = opts(
        SpeedColumns::Pattern("v*".into()),
        SpeedUnit::MetresPerSecond,
    );
    let bad = csv(",").replacen("40.", "fast", 1);
    let e = parse_platoon_csv(bad.as_bytes(), &o).unwrap_err();
    assert_eq!((e.kind, e.line, e.column), (ProblemKind::BadNumber, 2, 3));
    assert!(
        e.message.starts_with("exp.csv:2:3: speed 'fast") && e.message.contains("'v1'"),
        "{}",
        e.message
    );

    let mut o2 = o.clone();
    o2.time_column = "seconds".into();
    let e = parse_platoon_csv(csv(",").as_bytes(), &o2).unwrap_err();
    assert_eq!((e.kind, e.line), (ProblemKind::MissingColumn, 1));
    assert!(e.message.contains("t, x1, v1"), "{}", e.message);

    let short = "t,v1\n0,1\n1\n";
    let e = parse_platoon_csv(short.as_bytes(), &o).unwrap_err();
    assert_eq!((e.kind, e.line), (ProblemKind::WrongColumnCount, 3));
    let back = "t,v1\n0,1\n2,1\n1,1\n";
    let e = parse_platoon_csv(back.as_bytes(), &o).unwrap_err();
    assert_eq!(
        (e.kind, e.line, e.column),
        (ProblemKind::FramesOutOfOrder, 4, 1)
    );
    let e = parse_platoon_csv(b"", &o).unwrap_err();
    assert_eq!(e.kind, ProblemKind::EmptyFile);
    let e = parse_platoon_csv(b"t,v1\n", &o).unwrap_err();
    assert_eq!(e.kind, ProblemKind::HeaderOnly);
    let e = parse_platoon_csv(b"t,v1\n0,-2\n", &o).unwrap_err();
    assert_eq!(
        (e.kind, e.line, e.column),
        (ProblemKind::NegativeSpeed, 2, 2)
    );
    let e = parse_platoon_csv(b"t,v1\n0,1\x00\n", &o).unwrap_err();
    assert_eq!((e.kind, e.line), (ProblemKind::NotText, 2));
    let e = parse_platoon_csv(b"t,x\n0,1\n", &o).unwrap_err();
    assert!(e.message.contains("no speed column selected"));
}

proptest::proptest! {
    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..2000), pat in "[a-z*?]{0,4}") {
        let o = PlatoonCsvOptions {
            file_name: "p".into(),
            time_column: "t".into(),
            speed_columns: SpeedColumns::Pattern(pat),
            unit: SpeedUnit::MetresPerSecond,
            window: None,
        };
        let _ = parse_platoon_csv(&bytes, &o);
        let mut with_header = b"t,v1,v2\n".to_vec();
        with_header.extend_from_slice(&bytes);
        let _ = parse_platoon_csv(&with_header, &o);
    }
}

#[test]
fn the_column_pickers_get_the_names_the_reader_accepts() {
    for delim in [",", ";", "\t", " "] {
        let text = format!("\u{feff}\r\n\n{}", csv(delim));
        // Any prefix that holds the first line will do (the page reads 64 KB).
        let cols = platoon_csv_columns(&text[..40]);
        assert_eq!(
            cols,
            ["t", "x1", "v1", "v2", "v3", "v4", "v5", "note"],
            "{delim:?}"
        );
        let mut o = opts(
            SpeedColumns::Names(cols[2..7].to_vec()),
            SpeedUnit::KilometresPerHour,
        );
        o.time_column = cols[0].clone();
        let r = parse_platoon_csv(text.as_bytes(), &o).expect("the picked names are read");
        assert_eq!(r.curve.cars, 5);
    }
    // A first line of numbers is data: the columns are numbered, and the reader takes those.
    let data = "0,40,41\n0.5,40.5,42\n1,41,40\n";
    let cols = platoon_csv_columns(data);
    assert_eq!(cols, ["1", "2", "3"]);
    let mut o = opts(
        SpeedColumns::Names(cols[1..].to_vec()),
        SpeedUnit::MetresPerSecond,
    );
    o.time_column = cols[0].clone();
    assert_eq!(
        parse_platoon_csv(data.as_bytes(), &o).unwrap().time.len(),
        3
    );
    // Hex is not a number for the reader, so it is a header here too.
    assert_eq!(platoon_csv_columns("0x10,1\n"), ["0x10", "1"]);
    assert!(platoon_csv_columns(" \r\n\n").is_empty());
}
