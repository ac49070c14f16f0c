//! The trace of one case: the CSV format that `simulate --out` writes and `paper` uses, in one
//! place for every writer (CPU and GPU paths) and every reader.
//!
//! Columns ([`TRACE_COLUMNS`], the one table; [`COLUMNS`] their header): `t_s`, the sensor
//! displacements `x_a_m, x_b_m, y_a_m, y_b_m` (m), the bearing forces `f_ax_n, f_bx_n, f_ay_n,
//! f_by_n` (N) and the coil currents `i_<loop>_pos_a`, `i_<loop>_neg_a` of the loops x_A, x_B,
//! y_A, y_B (A), as seen at steps (2)-(4) of MODEL.md §7. A case with integral action (MODEL.md
//! §3c, `i_gain_a_per_m_s > 0`) traced on the CPU adds the anti-windup state
//! ([`INTEGRAL_COLUMNS`]): per channel k the integrator `w_k` at the step's start (m s) and
//! `hold_k`, 1 where conditional integration holds it over the step (a coil commanded to
//! `i_sat` and integrating would drive it further in), else 0. The GPU kernel's trace row has no
//! integrator state, so a GPU trace keeps the 17 columns. Values are printed as the shortest
//! decimal that reads back to the same f64.

use crate::case::CaseParams;
use crate::cpu::{self, StepTrace};
use crate::error::Error;
use crate::output::write_atomic;
use crate::util::fmt_f64;
use std::path::Path;

/// One trace column: name, unit, meaning, and whether only a case with integral action has it.
#[derive(Debug, Clone, Copy)]
pub struct TraceColumn {
    /// Header name.
    pub name: &'static str,
    /// Unit.
    pub unit: &'static str,
    /// Meaning.
    pub doc: &'static str,
    /// Written only for a case with `i_gain_a_per_m_s > 0` on the CPU path.
    pub integral: bool,
}

const fn col(name: &'static str, unit: &'static str, doc: &'static str) -> TraceColumn {
    TraceColumn {
        name,
        unit,
        doc,
        integral: false,
    }
}

const fn int(name: &'static str, unit: &'static str, doc: &'static str) -> TraceColumn {
    TraceColumn {
        name,
        unit,
        doc,
        integral: true,
    }
}

const CH: &str = "channel k = 1..4: the loops x_A, x_B, y_A, y_B, or with modal gains the modes sigma_x, delta_x, sigma_y, delta_y (MODEL.md §3c)";

/// The trace columns, in order (the one table: header, docs/FORMATS.md and the readers).
pub const TRACE_COLUMNS: [TraceColumn; 25] = [
    col("t_s", "s", "Time of the step"),
    col("x_a_m", "m", "Sensor displacement x_A"),
    col("x_b_m", "m", "Sensor displacement x_B"),
    col("y_a_m", "m", "Sensor displacement y_A"),
    col("y_b_m", "m", "Sensor displacement y_B"),
    col("f_ax_n", "N", "Bearing force of A along x"),
    col("f_bx_n", "N", "Bearing force of B along x"),
    col("f_ay_n", "N", "Bearing force of A along y"),
    col("f_by_n", "N", "Bearing force of B along y"),
    col("i_ax_pos_a", "A", "Coil current of loop x_A, + magnet"),
    col("i_ax_neg_a", "A", "Coil current of loop x_A, - magnet"),
    col("i_bx_pos_a", "A", "Coil current of loop x_B, + magnet"),
    col("i_bx_neg_a", "A", "Coil current of loop x_B, - magnet"),
    col("i_ay_pos_a", "A", "Coil current of loop y_A, + magnet"),
    col("i_ay_neg_a", "A", "Coil current of loop y_A, - magnet"),
    col("i_by_pos_a", "A", "Coil current of loop y_B, + magnet"),
    col("i_by_neg_a", "A", "Coil current of loop y_B, - magnet"),
    int(
        "w_1_m_s",
        "m s",
        "Integrator state w of channel 1 at the step's start; CH",
    ),
    int("w_2_m_s", "m s", "Integrator state w of channel 2"),
    int("w_3_m_s", "m s", "Integrator state w of channel 3"),
    int("w_4_m_s", "m s", "Integrator state w of channel 4"),
    int(
        "hold_1",
        "-",
        "1 where the anti-windup holds channel 1's integrator over the step (a coil of its loop commanded to i_sat and integrating would drive it further in, MODEL.md §3c), else 0",
    ),
    int("hold_2", "-", "The same for channel 2"),
    int("hold_3", "-", "The same for channel 3"),
    int("hold_4", "-", "The same for channel 4"),
];

/// The channel wording of [`TRACE_COLUMNS`]' `CH` placeholder.
pub fn column_doc(c: &TraceColumn) -> String {
    c.doc.replace("CH", CH)
}

/// Trace CSV columns, in order, of a case without integral action (or on the GPU path).
pub const COLUMNS: &str = "t_s,x_a_m,x_b_m,y_a_m,y_b_m,f_ax_n,f_bx_n,f_ay_n,f_by_n,i_ax_pos_a,i_ax_neg_a,i_bx_pos_a,i_bx_neg_a,i_ay_pos_a,i_ay_neg_a,i_by_pos_a,i_by_neg_a";

/// The anti-windup columns after [`COLUMNS`] of a case with integral action (CPU path).
pub const INTEGRAL_COLUMNS: &str = "w_1_m_s,w_2_m_s,w_3_m_s,w_4_m_s,hold_1,hold_2,hold_3,hold_4";

/// Values per step after `t_s` (4 displacements, 4 forces, 8 coil currents).
pub const VALUES_PER_STEP: usize = 16;

/// Anti-windup values per step ([`INTEGRAL_COLUMNS`]).
pub const INTEGRAL_VALUES: usize = 8;

/// The header of a trace, with the anti-windup columns when `integral`.
pub fn header(integral: bool) -> String {
    if integral {
        format!("{COLUMNS},{INTEGRAL_COLUMNS}")
    } else {
        COLUMNS.to_string()
    }
}

/// Whether a trace of `case` on the CPU path has the anti-windup columns.
pub fn has_integral(case: &crate::case::Case) -> bool {
    case.control.i_gain_a_per_m_s > 0.0
}

/// The anti-windup values of one step: `w` of the 4 channels, then `hold` as 1 or 0.
pub fn integral_values(tr: &StepTrace) -> [f64; INTEGRAL_VALUES] {
    let mut v = [0.0; INTEGRAL_VALUES];
    v[..4].copy_from_slice(&tr.w);
    for (k, h) in tr.hold.iter().enumerate() {
        v[4 + k] = if *h { 1.0 } else { 0.0 };
    }
    v
}

/// The values of one step after `t_s`: [`step_values`], and [`integral_values`] when
/// `integral`.
pub fn values(tr: &StepTrace, integral: bool) -> Vec<f64> {
    let mut v = step_values(tr).to_vec();
    if integral {
        v.extend(integral_values(tr));
    }
    v
}

/// The 16 values of one step in column order.
pub fn step_values(tr: &StepTrace) -> [f64; VALUES_PER_STEP] {
    let mut v = [0.0; VALUES_PER_STEP];
    v[..4].copy_from_slice(&tr.s);
    v[4..8].copy_from_slice(&tr.f_amb);
    for (k, c) in tr.coil.iter().enumerate() {
        v[8 + 2 * k] = c[0];
        v[9 + 2 * k] = c[1];
    }
    v
}

/// One CSV row (no newline) from the step time and the 16 values in column order.
pub fn row(t: f64, values: &[f64]) -> String {
    let mut s = fmt_f64(t);
    for x in values {
        s.push(',');
        s.push_str(&fmt_f64(*x));
    }
    s
}

/// A traced single case (CPU path).
pub struct Trace {
    /// Step times (s).
    pub t: Vec<f64>,
    /// Rows as in [`StepTrace`].
    pub rows: Vec<StepTrace>,
    /// Its metrics.
    pub metrics: crate::metrics::Metrics,
    /// Whether the case has integral action (the anti-windup columns are written).
    pub integral: bool,
}

/// Runs one case on the CPU, keeping every `every`-th step.
pub fn trace(p: &CaseParams, every: u32) -> Result<Trace, Error> {
    let c = crate::analysis::controls::resolve_to_run(p)?;
    let (mut t, mut rows) = (Vec::new(), Vec::new());
    let dt = c.dt_s;
    let mut cb = |n: u32, tr: &StepTrace| {
        if n.is_multiple_of(every) {
            t.push(n as f64 * dt);
            rows.push(*tr);
        }
    };
    let (metrics, _) = cpu::run_case_traced(&c, Some(&mut cb));
    Ok(Trace {
        t,
        rows,
        metrics,
        integral: has_integral(&c),
    })
}

/// Writes `tr` as a trace CSV (atomically).
pub fn write(path: &Path, tr: &Trace) -> Result<(), Error> {
    let mut s = header(tr.integral);
    s.push('\n');
    for (t, r) in tr.t.iter().zip(&tr.rows) {
        s.push_str(&row(*t, &values(r, tr.integral)));
        s.push('\n');
    }
    write_atomic(path, s.as_bytes())
}

/// A trace CSV read back: the step times and the 16 values of each row, in column order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TraceTable {
    /// Step times (s).
    pub t: Vec<f64>,
    /// Values per row in [`COLUMNS`] order after `t_s`.
    pub rows: Vec<[f64; VALUES_PER_STEP]>,
    /// The anti-windup values per row ([`INTEGRAL_COLUMNS`]); empty when the file has none.
    pub integral: Vec<[f64; INTEGRAL_VALUES]>,
}

impl TraceTable {
    /// Column `k` (0-based after `t_s`) over all rows.
    pub fn column(&self, k: usize) -> Vec<f64> {
        self.rows.iter().map(|r| r[k]).collect()
    }
}

/// Reads a trace CSV written by `simulate --out` (or `paper`). A file with other columns, a
/// short row or a value that is not a number is refused, naming the file and the line.
pub fn read(path: &Path) -> Result<TraceTable, Error> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let mut lines = text.lines();
    let first = lines.next().unwrap_or("");
    let integral = match first {
        f if f == COLUMNS => false,
        f if f == header(true) => true,
        _ => {
            return Err(Error::Input(format!(
                "{}: not a rotorsweep trace (its first line must be the columns {COLUMNS}, with {INTEGRAL_COLUMNS} after them for a case with integral action)",
                path.display()
            )));
        }
    };
    let n = VALUES_PER_STEP + if integral { INTEGRAL_VALUES } else { 0 };
    let mut tr = TraceTable::default();
    for (k, line) in lines.enumerate() {
        let bad = |what: &str| {
            Error::Input(format!(
                "{}: line {}: {what} (a trace row is {} numbers)",
                path.display(),
                k + 2,
                1 + n
            ))
        };
        let mut it = line.split(',').map(|v| v.parse::<f64>());
        let t = it
            .next()
            .and_then(|v| v.ok())
            .ok_or_else(|| bad("t_s is not a number"))?;
        let mut all = vec![0.0; n];
        for x in all.iter_mut() {
            *x = it
                .next()
                .ok_or_else(|| bad("too few values"))?
                .map_err(|_| bad("a value is not a number"))?;
        }
        if it.next().is_some() {
            return Err(bad("too many values"));
        }
        // a NaN or repeated time drew an empty picture with exit 0 (issue 22)
        if !t.is_finite() || tr.t.last().is_some_and(|&prev| t <= prev) {
            return Err(bad(&format!(
                "t_s = {}: the times must be finite numbers, increasing down the rows",
                line.split(',').next().unwrap_or("").trim()
            )));
        }
        tr.t.push(t);
        let mut row = [0.0; VALUES_PER_STEP];
        row.copy_from_slice(&all[..VALUES_PER_STEP]);
        tr.rows.push(row);
        if integral {
            let mut w = [0.0; INTEGRAL_VALUES];
            w.copy_from_slice(&all[VALUES_PER_STEP..]);
            tr.integral.push(w);
        }
    }
    if tr.t.is_empty() {
        return Err(Error::Input(format!(
            "{}: the trace has no rows",
            path.display()
        )));
    }
    Ok(tr)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The header names `t_s` and one column per value of a step; both headers are the
    /// names of the one table, the anti-windup columns last.
    #[test]
    fn header_has_one_column_per_value() {
        assert_eq!(COLUMNS.split(',').count(), 1 + VALUES_PER_STEP);
        let names = |integral: bool| -> Vec<&str> {
            TRACE_COLUMNS
                .iter()
                .filter(|c| integral || !c.integral)
                .map(|c| c.name)
                .collect()
        };
        assert_eq!(names(false).join(","), COLUMNS);
        assert_eq!(names(true).join(","), header(true));
        assert_eq!(
            INTEGRAL_COLUMNS.split(',').count(),
            INTEGRAL_VALUES,
            "{INTEGRAL_COLUMNS}"
        );
        let tr = StepTrace {
            s: [1.0, 2.0, 3.0, 4.0],
            f_amb: [5.0, 6.0, 7.0, 8.0],
            coil: [[9.0, 10.0], [11.0, 12.0], [13.0, 14.0], [15.0, 16.0]],
            point: Default::default(),
            ctrl_in: [0.0; 4],
            w: [0.0; 4],
            hold: [false; 4],
        };
        let r = row(0.5, &step_values(&tr));
        assert_eq!(
            r,
            "0.5,1.0,2.0,3.0,4.0,5.0,6.0,7.0,8.0,9.0,10.0,11.0,12.0,13.0,14.0,15.0,16.0"
        );
    }
}
