//! The CSV files of a run, written once for the CLI (`simulate --out`) and the page's exports:
//! numbers in Rust's shortest round-trip form, an empty field where a value does not exist.

use super::run::Trajectories;
use crate::budget::Plain;
use std::io::{self, Write};

/// Header of [`write_trajectories_csv`]: time (s), car (1 = leader), front position (m),
/// speed (m/s), spacing to the car ahead (m, front to front; empty for the leader).
pub const TRAJECTORIES_HEADER: &str = "t,car,x,v,spacing";

/// Writes decimated trajectories, one row per sample and car, car 1 first.
pub fn write_trajectories_csv<W: Write>(w: &mut W, tr: &Trajectories) -> io::Result<()> {
    writeln!(w, "{TRAJECTORIES_HEADER}")?;
    for (s, t) in tr.t.iter().enumerate() {
        for car in 0..tr.cars {
            let i = s * tr.cars + car;
            let (x, v, sp) = (tr.x[i], tr.v[i], tr.spacing[i]);
            let (t, x, v) = (Plain(*t), Plain(x), Plain(v));
            if sp.is_finite() {
                writeln!(w, "{t},{},{x},{v},{}", car + 1, Plain(sp))?;
            } else {
                writeln!(w, "{t},{},{x},{v},", car + 1)?;
            }
        }
    }
    Ok(())
}

/// A panel's std-of-speed curves over its seeds, as the page exports them. `curves` holds one
/// curve per seed, seed after seed (`curves[k * cars + i]`: seed `seeds[k]`, car `i + 1`).
#[derive(Debug, Clone, Copy)]
pub struct StdCurves<'a> {
    /// The seeds run, in order.
    pub seeds: &'a [u64],
    /// Mean over seeds of the std of speed, m/s per car.
    pub mean: &'a [f64],
    /// S.d. over seeds of the std of speed, m/s per car.
    pub sd: &'a [f64],
    /// The field reference, m/s per car (may be shorter than the platoon).
    pub reference: &'a [f64],
    /// Mean speed of each car over the window (first seed), m/s.
    pub mean_speed: &'a [f64],
    /// Every seed's std curve, m/s, seed after seed.
    pub curves: &'a [f64],
}

/// Writes [`StdCurves`]: car, mean, s.d. and reference (m/s), mean speed (m/s), then one
/// column per seed.
pub fn write_std_curves_csv<W: Write>(w: &mut W, c: &StdCurves) -> io::Result<()> {
    write!(
        w,
        "car,std_mean_m_s,std_sd_m_s,reference_m_s,mean_speed_m_s"
    )?;
    for s in c.seeds {
        write!(w, ",std_seed_{s}_m_s")?;
    }
    writeln!(w)?;
    let n = c.mean.len();
    let opt = |v: Option<&f64>| v.map_or(String::new(), |v| Plain(*v).to_string());
    for i in 0..n {
        write!(
            w,
            "{},{},{},{},{}",
            i + 1,
            Plain(c.mean[i]),
            opt(c.sd.get(i)),
            opt(c.reference.get(i)),
            opt(c.mean_speed.get(i))
        )?;
        for k in 0..c.seeds.len() {
            write!(w, ",{}", opt(c.curves.get(k * n + i)))?;
        }
        writeln!(w)?;
    }
    Ok(())
}

/// [`write_trajectories_csv`] into a string.
pub fn trajectories_csv(tr: &Trajectories) -> String {
    let mut out = Vec::new();
    // Writing into a Vec cannot fail.
    let _ = write_trajectories_csv(&mut out, tr);
    String::from_utf8(out).unwrap_or_default()
}

/// [`write_std_curves_csv`] into a string.
pub fn std_curves_csv(c: &StdCurves) -> String {
    let mut out = Vec::new();
    let _ = write_std_curves_csv(&mut out, c);
    String::from_utf8(out).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trajectories_rows_leave_the_leaders_spacing_empty() {
        let tr = Trajectories {
            interval: 1.0,
            cars: 2,
            t: vec![0.0, 1.5],
            x: vec![10.0, 2.5, 11.0, 3.0],
            v: vec![0.0, 0.0, 2.0, 1.0],
            spacing: vec![f64::NAN, 7.5, f64::NAN, 8.0],
        };
        assert_eq!(
            trajectories_csv(&tr),
            "t,car,x,v,spacing\n0,1,10,0,\n0,2,2.5,0,7.5\n1.5,1,11,2,\n1.5,2,3,1,8\n"
        );
    }

    #[test]
    fn std_curves_have_one_column_per_seed_and_an_empty_missing_reference() {
        let c = StdCurves {
            seeds: &[3, 4],
            mean: &[0.5, 1.0],
            sd: &[0.1, 0.2],
            reference: &[0.25],
            mean_speed: &[10.0, 9.5],
            curves: &[0.4, 0.9, 0.6, 1.1],
        };
        assert_eq!(
            std_curves_csv(&c),
            "car,std_mean_m_s,std_sd_m_s,reference_m_s,mean_speed_m_s,std_seed_3_m_s,std_seed_4_m_s\n\
             1,0.5,0.1,0.25,10,0.4,0.6\n2,1,0.2,,9.5,0.9,1.1\n"
        );
    }
}
