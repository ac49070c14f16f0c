//! The CPU reference path: f64 (the sweep engine runs one case per rayon task through
//! [`crate::backend::CpuBackend`]).
//!
//! [`run_case`] runs MODEL.md §7's steps n = 0..N-1 and, for a step-scenario case that reached
//! its end, the settling pass (see [`crate::metrics`]). The GPU driver does the same passes.

pub mod step;

use crate::case::Case;
use crate::metrics::{Metrics, RawMetrics, finish};
use crate::physics::rotation::element_under;
pub use step::{CaseState, StepTrace, step};

/// A per-step observer: step index and what the step computed.
pub type StepObserver<'a> = &'a mut dyn FnMut(u32, &StepTrace);

/// Runs all steps of one pass; `on_step` sees each completed step's trace.
pub fn run_pass(
    case: &Case,
    settle: Option<(f64, f64)>,
    mut on_step: Option<StepObserver<'_>>,
) -> RawMetrics {
    let mut st = CaseState::default();
    if let Some((centre, band)) = settle {
        st.acc.settle_center = centre;
        st.acc.settle_band = band;
    }
    let mut tr = StepTrace::default();
    let n_steps = case.n_steps;
    for n in 0..n_steps {
        let want = on_step.is_some();
        if !step(case, &mut st, n, if want { Some(&mut tr) } else { None }) {
            break;
        }
        if let Some(f) = on_step.as_mut() {
            f(n, &tr);
        }
    }
    for (k, p) in [0u32, 2].into_iter().enumerate() {
        st.acc.fig13_final[k] = st.ring[0][element_under(p, st.hops, case.n_cells) as usize];
    }
    st.acc
}

/// Runs one case to its metrics (both passes where needed).
pub fn run_case(case: &Case) -> (Metrics, RawMetrics) {
    run_case_traced(case, None)
}

/// [`run_case`] with a per-step trace callback (called during the first pass only).
pub fn run_case_traced(case: &Case, on_step: Option<StepObserver<'_>>) -> (Metrics, RawMetrics) {
    let mut raw = run_pass(case, None, on_step);
    if raw.needs_settling_pass(case) {
        let centre = raw.final_x_a();
        let second = run_pass(case, Some((centre, RawMetrics::band_for(centre))), None);
        raw.last_exceed_step = second.last_exceed_step;
        raw.settle_center = second.settle_center;
        raw.settle_band = second.settle_band;
    }
    (finish(case, &raw), raw)
}
