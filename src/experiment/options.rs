//! The import options as the CLI and Python spell a request: file names and contents, a time
//! column (or the detected one), speed columns as names or a glob (or the detected ones), the
//! unit and an optional window. One function, so both bindings import the same way.

use super::{
    detect_columns, file_order, glob_match, CarColumn, ExperimentFile, ExperimentOptions,
    SpeedColumns, SpeedUnit,
};

/// How much of a file's beginning the column detection reads.
pub const DETECT_BYTES: usize = 64 * 1024;

/// The [`ExperimentOptions`] for `bytes[i]` named `names[i]`: each file's time column is
/// `time_col`, else the detected one; its speed columns `speed_cols` (names, or a glob matched
/// against the header without the time column), else the detected ones; the cars in file order
/// ([`file_order`]), each file's columns in the order given or detected. Errors name the file
/// and list its columns (with their detected roles when no speed column is found).
pub fn experiment_options(
    names: &[String],
    bytes: &[&[u8]],
    time_col: Option<&str>,
    speed_cols: Option<&SpeedColumns>,
    unit: SpeedUnit,
    window: Option<(f64, f64)>,
) -> Result<ExperimentOptions, String> {
    let mut files = Vec::new();
    let mut groups = Vec::new();
    for (i, b) in bytes.iter().enumerate() {
        let head = String::from_utf8_lossy(&b[..b.len().min(DETECT_BYTES)]);
        let guess = detect_columns(&head, &names[i]);
        let all: Vec<&str> = guess.columns.iter().map(|c| c.name.as_str()).collect();
        let time = time_col
            .map(str::to_string)
            .or(guess.time_column.clone())
            .ok_or_else(|| {
                format!(
                    "{}: no time column found; name it with --time-col (the columns are: {})",
                    names[i],
                    all.join(", ")
                )
            })?;
        let speeds: Vec<String> = match speed_cols {
            Some(SpeedColumns::Names(list)) => list.clone(),
            Some(SpeedColumns::Pattern(p)) => all
                .iter()
                .filter(|c| !c.eq_ignore_ascii_case(&time) && glob_match(p, c))
                .map(|c| c.to_string())
                .collect(),
            None => guess.speed_columns.clone(),
        };
        if speeds.is_empty() {
            let roles: Vec<String> = guess
                .columns
                .iter()
                .map(|c| format!("{} {}", c.name, c.role.id()))
                .collect();
            return Err(format!(
                "{}: no speed column {}; name them with --speed-cols (detected: {})",
                names[i],
                if speed_cols.is_some() {
                    "matches --speed-cols"
                } else {
                    "detected"
                },
                roles.join(", ")
            ));
        }
        files.push(ExperimentFile {
            file_name: names[i].clone(),
            time_column: time,
        });
        groups.push(speeds);
    }
    let cars: Vec<CarColumn> = file_order(names)
        .into_iter()
        .flat_map(|i| {
            groups[i].iter().map(move |c| CarColumn {
                file: i,
                column: c.clone(),
            })
        })
        .collect();
    Ok(ExperimentOptions {
        files,
        cars,
        unit,
        window,
    })
}
