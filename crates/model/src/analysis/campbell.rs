//! Campbell diagram of one case (issue 10 item 4): the whirl frequency `Im(lambda)/2pi` and the
//! damping ratio `-Re(lambda)/|lambda|` of every mode of the 12-state closed loop of
//! [`crate::analysis::linear`] against the spin speed, forward and backward whirl told apart, and
//! the crossings of the synchronous line `f = rpm/60` (the critical speeds an unbalance excites).
//!
//! **Whirl direction.** For a mode `lambda` with `Im > 0` and right eigenvector `v`, the sensor
//! motions are `x_l = Re(x^_l e^{lambda t})`, `y_l = Re(y^_l e^{lambda t})` at bearings
//! l = A, B. Rotation is from +x towards +y (MODEL.md §6), so a forward circle has
//! `y^ = -j x^` and a backward one `y^ = +j x^`. The forward and backward contents are
//! `F = sum_l |x^_l + j y^_l|^2` and `B = sum_l |x^_l - j y^_l|^2`; the mode whirls forward when
//! `F > B`. Two modes with the same eigenvalue (within 1e-9 relative; the translational modes of
//! a rotor with `b = -a` are untouched by gyroscopics, and every mode at standstill) span both
//! circular motions: one is labelled forward, the other backward. At 0 rpm every mode is such a
//! pair. An eigenvalue with `|Im| <= 1e-9 |lambda|` counts as real (not a mode). `v` comes from two steps of inverse iteration at `lambda (1 + 1e-10)`.
//!
//! **Critical speeds.** Within each whirl class the modes are ranked by frequency (1 = lowest)
//! at every speed. A branch is followed from one speed to the next by the nearest eigenvalue of
//! the same whirl (nearest both ways); where `f(rpm) - rpm/60` changes sign along a branch, the
//! crossing is interpolated linearly (its rank is the one at the lower speed).

use crate::analysis::gains::small_signal_gains;
use crate::analysis::linear_model::Model;
use crate::case::Case;
use crate::physics::flywheel::rpm_to_rad_s;
use nalgebra::{Complex, DMatrix, DVector};
use std::f64::consts::PI;

/// Whirl direction of a mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Whirl {
    /// Forward (with the spin).
    Forward,
    /// Backward (against the spin).
    Backward,
}

impl Whirl {
    /// `forward` or `backward`.
    pub fn name(self) -> &'static str {
        match self {
            Whirl::Forward => "forward",
            Whirl::Backward => "backward",
        }
    }
}

/// One oscillating mode at one speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode {
    /// Rank by frequency within its whirl class (1 = lowest).
    pub rank: usize,
    /// Whirl direction.
    pub whirl: Whirl,
    /// Whirl frequency `Im(lambda)/2pi` (Hz).
    pub freq_hz: f64,
    /// Damping ratio `-Re/|lambda|` (-).
    pub damping_ratio: f64,
    /// Real part (1/s).
    pub re_per_s: f64,
}

/// The modes at one speed.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedPoint {
    /// Speed (rpm).
    pub rpm: f64,
    /// Oscillating modes (Im > 0), forward then backward, each by rank.
    pub modes: Vec<Mode>,
    /// Real (non-oscillating) eigenvalues (1/s).
    pub real_eig_per_s: Vec<f64>,
    /// Whether the eigenvalues were found ([`crate::analysis::linear::eigenvalues`], bounded
    /// iterations): an unsolved speed has no modes.
    pub solved: bool,
}

/// A crossing of the synchronous line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Critical {
    /// Speed (rpm).
    pub rpm: f64,
    /// Frequency there, `rpm/60` (Hz).
    pub freq_hz: f64,
    /// Whirl of the crossing mode.
    pub whirl: Whirl,
    /// Its rank.
    pub rank: usize,
    /// Its damping ratio there (interpolated) (-).
    pub damping_ratio: f64,
}

/// A Campbell diagram.
#[derive(Debug, Clone, PartialEq)]
pub struct Campbell {
    /// The modes at each speed, in the order given.
    pub points: Vec<SpeedPoint>,
    /// Crossings of the 1x line.
    pub criticals: Vec<Critical>,
}

/// Right eigenvector of `a` for `lambda` (inverse iteration).
fn eigenvector(a: &DMatrix<f64>, lambda: Complex<f64>) -> DVector<Complex<f64>> {
    let n = a.nrows();
    let shift = lambda * (1.0 + 1e-10) + Complex::new(1e-300, 0.0);
    let mut m = a.map(|v| Complex::new(v, 0.0));
    for d in 0..n {
        m[(d, d)] -= shift;
    }
    let lu = m.lu();
    let mut v = DVector::from_fn(n, |k, _| Complex::new(1.0 + 0.1 * k as f64, 0.3));
    for _ in 0..2 {
        if let Some(x) = lu.solve(&v) {
            let norm = x.norm();
            if norm > 0.0 && norm.is_finite() {
                v = x / Complex::new(norm, 0.0);
            }
        }
    }
    v
}

/// The modes of `case` at `rpm` (both planes whatever the speed: 12 states, and the chain's
/// when it has any, solved as the linear analysis solves them, [`Model::eigenvalues`]).
pub fn modes_at(case: &Case, rpm: f64) -> SpeedPoint {
    let omega = rpm_to_rad_s(rpm);
    let model = Model::new(case, small_signal_gains(case), omega, 2);
    let a = model.a(None);
    let Some(eig) = model.eigenvalues(a.clone()) else {
        return SpeedPoint {
            rpm,
            modes: Vec::new(),
            real_eig_per_s: Vec::new(),
            solved: false,
        };
    };
    let (r_a, r_b) = (case.rotor.a_m, case.rotor.b_m);
    // |Im| <= 1e-9 |lambda|: a real eigenvalue (a repeated real pair may come out of the QR
    // iteration with an Im of rounding size)
    let real = |l: &Complex<f64>| l.im.abs() <= 1e-9 * l.norm();
    let mut osc: Vec<Complex<f64>> = eig
        .iter()
        .copied()
        .filter(|l| l.im > 0.0 && !real(l))
        .collect();
    osc.sort_by(|x, y| x.im.total_cmp(&y.im));
    let real_eig_per_s = eig.iter().filter(|l| real(l)).map(|l| l.re).collect();
    let mut whirls = vec![None; osc.len()];
    for k in 0..osc.len() {
        if whirls[k].is_some() {
            continue;
        }
        // a degenerate pair spans both circular motions
        if k + 1 < osc.len() && (osc[k + 1] - osc[k]).norm() <= 1e-9 * osc[k].norm() {
            whirls[k] = Some(Whirl::Forward);
            whirls[k + 1] = Some(Whirl::Backward);
            continue;
        }
        let v = eigenvector(&a, osc[k]);
        let j = Complex::new(0.0, 1.0);
        let (mut fw, mut bw) = (0.0, 0.0);
        for lever in [r_a, r_b] {
            let x = v[1] + v[0] * lever;
            let y = v[3] + v[2] * lever;
            fw += (x + j * y).norm_sqr();
            bw += (x - j * y).norm_sqr();
        }
        whirls[k] = Some(if fw >= bw {
            Whirl::Forward
        } else {
            Whirl::Backward
        });
    }
    let mut modes = Vec::with_capacity(osc.len());
    for whirl in [Whirl::Forward, Whirl::Backward] {
        let mut rank = 0;
        for (l, w) in osc.iter().zip(&whirls) {
            if *w == Some(whirl) {
                rank += 1;
                modes.push(Mode {
                    rank,
                    whirl,
                    freq_hz: l.im / (2.0 * PI),
                    damping_ratio: -l.re / l.norm(),
                    re_per_s: l.re,
                });
            }
        }
    }
    SpeedPoint {
        rpm,
        modes,
        real_eig_per_s,
        solved: true,
    }
}

/// Step of [`default_rpms`] (rpm).
pub(crate) const DEFAULT_RPM_STEP: f64 = 250.0;

/// The default speeds of a Campbell diagram: 0 to the rotor's maximum speed in steps of
/// [`DEFAULT_RPM_STEP`], the maximum speed itself last.
pub fn default_rpms(case: &Case) -> Vec<f64> {
    let max = crate::physics::flywheel::rad_s_to_rpm(case.design.omega_max);
    let n = (max / DEFAULT_RPM_STEP).floor() as usize;
    let mut v: Vec<f64> = (0..=n).map(|k| k as f64 * DEFAULT_RPM_STEP).collect();
    if max - v[n] > 1e-9 * max {
        v.push(max);
    }
    v
}

/// The Campbell diagram of `case` at the speeds `rpms` (rpm, increasing).
pub fn campbell(case: &Case, rpms: &[f64]) -> Campbell {
    let case = &*crate::analysis::linear_controls::with_auto_phase(case);
    let points: Vec<SpeedPoint> = rpms.iter().map(|&r| modes_at(case, r)).collect();
    let mut criticals = Vec::new();
    let lam = |m: &Mode| Complex::new(m.re_per_s, 2.0 * PI * m.freq_hz);
    // the mode of `to` (same whirl) nearest to `m` in the complex plane
    let nearest = |m: &Mode, to: &SpeedPoint| -> Option<usize> {
        (0..to.modes.len())
            .filter(|&k| to.modes[k].whirl == m.whirl)
            .min_by(|&a, &b| {
                (lam(&to.modes[a]) - lam(m))
                    .norm()
                    .total_cmp(&(lam(&to.modes[b]) - lam(m)).norm())
            })
    };
    for pair in points.windows(2) {
        let (p0, p1) = (&pair[0], &pair[1]);
        for (i0, m0) in p0.modes.iter().enumerate() {
            // a branch continues where the nearest neighbours agree both ways
            let Some(i1) = nearest(m0, p1) else { continue };
            let m1 = &p1.modes[i1];
            if nearest(m1, p0) != Some(i0) {
                continue;
            }
            let d0 = m0.freq_hz - p0.rpm / 60.0;
            let d1 = m1.freq_hz - p1.rpm / 60.0;
            if d0 == 0.0 || (d0 > 0.0 && d1 < 0.0) || (d0 < 0.0 && d1 > 0.0) {
                let t = if d0 == 0.0 { 0.0 } else { d0 / (d0 - d1) };
                let rpm = p0.rpm + t * (p1.rpm - p0.rpm);
                criticals.push(Critical {
                    rpm,
                    freq_hz: rpm / 60.0,
                    whirl: m0.whirl,
                    rank: m0.rank,
                    damping_ratio: m0.damping_ratio + t * (m1.damping_ratio - m0.damping_ratio),
                });
            }
        }
    }
    criticals.sort_by(|a, b| a.rpm.total_cmp(&b.rpm));
    Campbell { points, criticals }
}

impl Campbell {
    /// The CSV of the modes: `rpm,whirl,rank,freq_hz,damping_ratio,re_per_s`, one row per mode
    /// and speed.
    pub fn modes_csv(&self) -> String {
        use crate::util::fmt_f64 as f;
        let mut s = String::from("rpm,whirl,rank,freq_hz,damping_ratio,re_per_s\n");
        for p in &self.points {
            for m in &p.modes {
                s.push_str(&format!(
                    "{},{},{},{},{},{}\n",
                    f(p.rpm),
                    m.whirl.name(),
                    m.rank,
                    f(m.freq_hz),
                    f(m.damping_ratio),
                    f(m.re_per_s)
                ));
            }
        }
        s
    }

    /// The CSV of the critical speeds: `rpm,freq_hz,whirl,rank,damping_ratio`.
    pub fn criticals_csv(&self) -> String {
        use crate::util::fmt_f64 as f;
        let mut s = String::from("rpm,freq_hz,whirl,rank,damping_ratio\n");
        for c in &self.criticals {
            s.push_str(&format!(
                "{},{},{},{},{}\n",
                f(c.rpm),
                f(c.freq_hz),
                c.whirl.name(),
                c.rank,
                f(c.damping_ratio)
            ));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::{CaseParams, MaterialKind, Scenario};

    fn paper(material: MaterialKind) -> Case {
        let mut p = CaseParams::new(Scenario::Step);
        p.material = material;
        p.resolve().unwrap()
    }

    /// With the sensor and amplifier chain (MODEL.md §3b) the Campbell modes are the linear
    /// analysis's eigenvalues: the largest real part over the modes and real eigenvalues at the
    /// case's own speed equals `max_re_eig_per_s` of [`crate::analysis::linear::analyse`]
    /// (both balance the extended matrix; unbalanced, the QR iteration put spurious modes of
    /// microhertz and the wrong real parts there), within 1e-9 relative.
    #[test]
    fn chain_modes_are_the_linear_analysis_eigenvalues() {
        let mut p = CaseParams::new(Scenario::Unbalance);
        p.material = MaterialKind::Linear;
        p.sensor_cutoff_hz = 1e4;
        p.delay_s = 5e-5;
        p.amp_bandwidth_hz = 1.5e3;
        let c = p.resolve().unwrap();
        let rpm = crate::physics::flywheel::rad_s_to_rpm(c.omega);
        let pt = modes_at(&c, rpm);
        assert!(pt.solved);
        let campbell = pt
            .modes
            .iter()
            .map(|m| m.re_per_s)
            .chain(pt.real_eig_per_s.iter().copied())
            .fold(f64::NEG_INFINITY, f64::max);
        let linear = crate::analysis::linear::analyse(&c, &Default::default()).max_re_eig_per_s;
        let rel = (campbell - linear).abs() / linear.abs();
        println!(
            "{rpm:.0} rpm, realistic chain: Campbell max Re {campbell:.9} 1/s, linear analysis {linear:.9} 1/s (relative {rel:.2e}, bar 1e-9)"
        );
        assert!(rel < 1e-9);
    }

    /// Gyroscopics of a rigid rotor (eq. 12): the forward conical (tilt) mode stiffens with
    /// speed towards the nutation frequency `Omega I_p / I_t`, the backward one softens towards
    /// 0; the translational pair is untouched (b = -a decouples it).
    #[test]
    fn forward_tilt_mode_rises_to_nutation_and_backward_falls() {
        let c = paper(MaterialKind::Linear);
        let (rest, top) = (modes_at(&c, 0.0), modes_at(&c, 18_000.0));
        let f = |p: &SpeedPoint, w: Whirl| -> Vec<f64> {
            p.modes
                .iter()
                .filter(|m| m.whirl == w)
                .map(|m| m.freq_hz)
                .collect()
        };
        let (fw0, fw1, bw1) = (
            f(&rest, Whirl::Forward),
            f(&top, Whirl::Forward),
            f(&top, Whirl::Backward),
        );
        let nut = 18_000.0 / 60.0 * c.rotor.ip_kgm2 / c.rotor.it_kgm2;
        println!(
            "0 rpm forward {fw0:?} Hz; 18,000 rpm forward {fw1:?} Hz, backward {bw1:?} Hz; Omega I_p/I_t = {nut:.2} Hz"
        );
        let top_fw = fw1.iter().copied().fold(0.0, f64::max);
        let top_rest = fw0.iter().copied().fold(0.0, f64::max);
        assert!(
            top_fw > nut && top_fw < 1.15 * nut,
            "forward nutation {top_fw} Hz"
        );
        assert!(top_fw > 2.0 * top_rest);
        let low_bw = bw1.iter().copied().fold(f64::INFINITY, f64::min);
        assert!(low_bw < 0.5 * fw0.iter().copied().fold(f64::INFINITY, f64::min));
        // the translational pair: same frequency at rest and at speed, forward and backward
        let fc = fw0[0];
        let pair: Vec<&Mode> = top
            .modes
            .iter()
            .filter(|m| ((m.freq_hz - fc) / fc).abs() < 1e-9)
            .collect();
        assert_eq!(pair.len(), 2, "translational pair at 18,000 rpm: {pair:?}");
        assert_ne!(pair[0].whirl, pair[1].whirl);
    }

    /// At 0 rpm the 12-state modes are the 6-state plane model's, each twice; critical speeds
    /// of the speed-independent translational mode lie at 60 f_c.
    #[test]
    fn standstill_modes_and_translational_critical_speed() {
        for material in [MaterialKind::Linear, MaterialKind::Ja] {
            let c = paper(material);
            let plane = Model::new(&c, small_signal_gains(&c), 0.0, 1).solve();
            let mut im: Vec<f64> = plane
                .eig
                .iter()
                .filter(|l| l.im > 0.0)
                .map(|l| l.im / (2.0 * PI))
                .collect();
            im.sort_by(|a, b| a.total_cmp(b));
            let rest = modes_at(&c, 0.0);
            let mut f: Vec<f64> = rest.modes.iter().map(|m| m.freq_hz).collect();
            f.sort_by(|a, b| a.total_cmp(b));
            let twice: Vec<f64> = im.iter().flat_map(|&x| [x, x]).collect();
            println!("{material:?}: plane model {im:?} Hz, 12 states at 0 rpm {f:?} Hz");
            assert_eq!(f.len(), twice.len());
            for (a, b) in f.iter().zip(&twice) {
                assert!((a - b).abs() <= 1e-9 * b);
            }
            let rpms: Vec<f64> = (0..=80).map(|k| 250.0 * k as f64).collect();
            let cb = campbell(&c, &rpms);
            let fc = im[0];
            println!(
                "{material:?}: translational mode {fc:.3} Hz -> 60 f_c = {:.1} rpm; criticals {:?}",
                60.0 * fc,
                cb.criticals
            );
            let hit = cb
                .criticals
                .iter()
                .filter(|k| ((k.rpm - 60.0 * fc) / (60.0 * fc)).abs() < 1e-6)
                .count();
            assert_eq!(
                hit, 2,
                "forward and backward translational crossings at 60 f_c"
            );
        }
    }
}
