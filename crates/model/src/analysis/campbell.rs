//! Campbell diagram of one case (issue 10 item 4): the whirl frequency `Im(lambda)/2pi` and the
//! damping ratio `-Re(lambda)/|lambda|` of every mode of the 12-state closed loop of
//! [`crate::analysis::linear`] against the spin speed, forward and backward whirl told apart, and
//! the crossings of the engine-order lines `f = k rpm/60` (1x: the critical speeds an unbalance
//! excites). The modes are solved in [`crate::analysis::campbell_modes`].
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
//! **Rotor participation.** With the left eigenvector `w` (`w^T A = lambda w^T`, inverse
//! iteration on `A^T`) the participation factor of state k is `p_k = |w_k v_k|` (Perez-Arriaga
//! et al. 1982; unchanged by any scaling of the states, so the units of the chain's states do
//! not enter). The rotor participation is `sum of p_k over q and q' / sum of p_k over all
//! states`; a mode with at least [`ROTOR_MODE_MIN`] = 0.5 is a rotor mode, the others are the
//! controller's, the chain's (sensor, delay, amplifier) or the filters' poles. The shape is
//! cylindrical when the bearing motions of `v` are in phase (`sum_planes |x_A + x_B|^2 >=
//! |x_A - x_B|^2`), conical otherwise.
//!
//! **Critical speeds** (engine-order crossings, [`crate::analysis::crossings`]): for the
//! orders `k` of [`ENGINE_ORDERS`] (1x, 2x, 4x), the speeds where a rotor mode's branch or a
//! shell mode's stationary-frame branch meets `f = k rpm/60`, bracketed on the speed grid and
//! solved by Brent's zero finder between the grid points (the speed does not depend on the
//! grid).

pub use crate::analysis::campbell_modes::{
    DEFAULT_RPM_STEP, Mode, ROTOR_MODE_MIN, Shape, SpeedPoint, Whirl, default_rpms, modes_at,
    modes_with,
};
pub use crate::analysis::crossings::{Critical, ENGINE_ORDERS, Source};
use crate::case::Case;

/// A Campbell diagram.
#[derive(Debug, Clone, PartialEq)]
pub struct Campbell {
    /// The modes at each speed, in the order given.
    pub points: Vec<SpeedPoint>,
    /// The engine orders searched (-).
    pub orders: Vec<u32>,
    /// Crossings of the engine-order lines by the rotor modes, then by the shell modes
    /// ([`crate::analysis::crossings`]), each by order and speed.
    pub criticals: Vec<Critical>,
}

/// The Campbell diagram of `case` at the speeds `rpms` (rpm, increasing), with the crossings
/// of the [`ENGINE_ORDERS`] lines.
pub fn campbell(case: &Case, rpms: &[f64]) -> Campbell {
    campbell_orders(case, rpms, &ENGINE_ORDERS)
}

/// [`campbell`] with the engine orders `orders`.
pub fn campbell_orders(case: &Case, rpms: &[f64], orders: &[u32]) -> Campbell {
    let case = &*crate::analysis::linear_controls::with_auto_phase(case);
    let gains = crate::analysis::gains::small_signal_gains(case);
    let points: Vec<SpeedPoint> = rpms.iter().map(|&r| modes_with(case, gains, r)).collect();
    let mut criticals = crate::analysis::crossings::rotor_crossings(case, gains, &points, orders);
    criticals.extend(crate::analysis::crossings::shell_crossings(
        case, rpms, orders,
    ));
    Campbell {
        points,
        orders: orders.to_vec(),
        criticals,
    }
}

impl Campbell {
    /// The CSV of the modes:
    /// `rpm,whirl,rank,freq_hz,damping_ratio,re_per_s,rotor_participation,shape`, one row per
    /// mode and speed.
    pub fn modes_csv(&self) -> String {
        use crate::util::fmt_f64 as f;
        let mut s = String::from(
            "rpm,whirl,rank,freq_hz,damping_ratio,re_per_s,rotor_participation,shape\n",
        );
        for p in &self.points {
            for m in &p.modes {
                s.push_str(&format!(
                    "{},{},{},{},{},{},{},{}\n",
                    f(p.rpm),
                    m.whirl.name(),
                    m.rank,
                    f(m.freq_hz),
                    f(m.damping_ratio),
                    f(m.re_per_s),
                    f(m.rotor_participation),
                    m.shape.name()
                ));
            }
        }
        s
    }

    /// The CSV of the engine-order crossings:
    /// `source,mode,whirl,engine_order,speed_rpm,frequency_hz,damping_ratio,rotor_participation`
    /// (the last two NaN for a shell mode).
    pub fn criticals_csv(&self) -> String {
        use crate::util::fmt_f64 as f;
        let mut s = String::from(
            "source,mode,whirl,engine_order,speed_rpm,frequency_hz,damping_ratio,rotor_participation\n",
        );
        for c in &self.criticals {
            s.push_str(&format!(
                "{},{},{},{},{},{},{},{}\n",
                c.source.name(),
                c.mode,
                c.whirl.name(),
                c.order,
                f(c.rpm),
                f(c.freq_hz),
                f(c.damping_ratio),
                f(c.rotor_participation)
            ));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::gains::small_signal_gains;
    use crate::analysis::linear_model::Model;
    use crate::case::{CaseParams, MaterialKind, Scenario};
    use std::f64::consts::PI;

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

    fn grid(step: f64, max: f64) -> Vec<f64> {
        let n = (max / step).round() as usize;
        (0..=n).map(|k| k as f64 * step).collect()
    }

    /// Issue 30: the engine-order crossings of the paper's design point (JA bias state,
    /// 0-18,000 rpm) on a 250 rpm grid and on a 10 rpm grid: the same count, each within 1 rpm
    /// (printed); the backward conical mode's 1x crossing near 434 rpm, which the old
    /// interpolation on the 250 rpm grid missed, is among them.
    #[test]
    fn crossings_do_not_depend_on_the_grid() {
        let c = CaseParams::new(Scenario::Unbalance).resolve().unwrap();
        let (coarse, fine) = (
            campbell(&c, &grid(250.0, 18_000.0)),
            campbell(&c, &grid(10.0, 18_000.0)),
        );
        let show = |k: &Critical| {
            format!(
                "{} {} {} {}x {:.3} rpm {:.3} Hz zeta {:.4} rotor {:.3}",
                k.source.name(),
                k.mode,
                k.whirl.name(),
                k.order,
                k.rpm,
                k.freq_hz,
                k.damping_ratio,
                k.rotor_participation
            )
        };
        let mut worst = 0.0f64;
        for (a, b) in coarse.criticals.iter().zip(&fine.criticals) {
            println!("250 rpm grid: {}\n 10 rpm grid: {}", show(a), show(b));
            assert_eq!(
                (a.source, &a.mode, a.whirl, a.order),
                (b.source, &b.mode, b.whirl, b.order)
            );
            worst = worst.max((a.rpm - b.rpm).abs());
        }
        println!(
            "{} crossings on the 250 rpm grid, {} on the 10 rpm grid; largest difference {worst:.2e} rpm (bar 1 rpm)",
            coarse.criticals.len(),
            fine.criticals.len()
        );
        assert_eq!(coarse.criticals.len(), fine.criticals.len());
        assert!(worst < 1.0);
        let bw = coarse
            .criticals
            .iter()
            .find(|k| k.order == 1 && k.whirl == Whirl::Backward && k.mode == "conical")
            .expect("a backward conical 1x crossing");
        println!(
            "backward conical 1x: {:.2} rpm (issue 30: 434 on a 10 rpm grid)",
            bw.rpm
        );
        assert!((bw.rpm - 434.0).abs() < 10.0);
    }

    /// Closed forms. The cylindrical (translational) mode of the paper rotor (b = -a) keeps its
    /// standstill frequency f_c (the 6-state plane model, solved independently) at every speed,
    /// so it meets the k x line at 60 f_c / k rpm, forward and backward. A shell branch of
    /// MODEL.md §10 meets it where `sqrt(w0^2 + c^2 W^2) -+ c W = k W`, i.e.
    /// `W = w0 / sqrt(k (k +- 2c))` (backward +, forward - when k > 2c). Measured on a 250 rpm
    /// grid against these, to 1e-3 rpm, each printed.
    #[test]
    fn crossings_match_closed_forms() {
        let c = paper(MaterialKind::Linear);
        let cb = campbell(&c, &grid(250.0, 18_000.0));
        let plane = Model::new(&c, small_signal_gains(&c), 0.0, 1).solve();
        let fc = plane
            .eig
            .iter()
            .filter(|l| l.im > 0.0)
            .map(|l| l.im / (2.0 * PI))
            .fold(f64::INFINITY, f64::min);
        for k in ENGINE_ORDERS {
            let want = 60.0 * fc / f64::from(k);
            for whirl in [Whirl::Forward, Whirl::Backward] {
                let got: Vec<f64> = cb
                    .criticals
                    .iter()
                    .filter(|x| x.order == k && x.whirl == whirl && x.mode == "cylindrical")
                    .map(|x| x.rpm)
                    .collect();
                println!(
                    "cylindrical {} {k}x: measured {got:?} rpm, expected 60 f_c / k = {want:.4} rpm",
                    whirl.name()
                );
                assert!(got.iter().any(|r| (r - want).abs() < 1e-3), "{got:?}");
            }
        }
        let mut n_shell = 0;
        for sm in crate::physics::shell::shell_modes(&c.design, c.youngs_modulus_pa) {
            for k in ENGINE_ORDERS {
                let kf = f64::from(k);
                for (whirl, den) in [
                    (Whirl::Backward, kf * (kf + 2.0 * sm.c)),
                    (Whirl::Forward, kf * (kf - 2.0 * sm.c)),
                ] {
                    let want = (den > 0.0).then(|| sm.w0_rad_s / den.sqrt() * 60.0 / (2.0 * PI));
                    let want = want.filter(|&r| r <= 18_000.0);
                    let got: Vec<f64> = cb
                        .criticals
                        .iter()
                        .filter(|x| {
                            x.source == Source::Shell
                                && x.order == k
                                && x.whirl == whirl
                                && x.mode.starts_with(&format!("n{}_", sm.n))
                                && x.mode.ends_with(match sm.kind {
                                    crate::physics::shell::ShellKind::A => "pure_radial",
                                    crate::physics::shell::ShellKind::B => "radial_shearing",
                                })
                        })
                        .map(|x| x.rpm)
                        .collect();
                    println!(
                        "shell n = {} {:?} {} {k}x: measured {got:?} rpm, expected {want:?} rpm",
                        sm.n,
                        sm.kind,
                        whirl.name()
                    );
                    match want {
                        Some(w) => {
                            assert_eq!(got.len(), 1);
                            assert!((got[0] - w).abs() < 1e-3);
                            n_shell += 1;
                        }
                        None => assert!(got.is_empty()),
                    }
                }
            }
        }
        assert!(n_shell >= 3);
    }

    /// Rotor participation with the realistic chain (sensor 10 kHz, delay 50 us, amplifier
    /// 1.5 kHz) at 9000 rpm: the modes below 400 Hz (the rotor's) have participation above
    /// 0.5, the chain's poles above 1 kHz below it (printed).
    #[test]
    fn chain_poles_are_not_rotor_modes() {
        let mut p = CaseParams::new(Scenario::Unbalance);
        p.sensor_cutoff_hz = 1e4;
        p.delay_s = 5e-5;
        p.amp_bandwidth_hz = 1.5e3;
        let c = p.resolve().unwrap();
        let pt = modes_at(&c, 9000.0);
        for m in &pt.modes {
            println!(
                "{:.2} Hz {} {} zeta {:.4} rotor participation {:.4}",
                m.freq_hz,
                m.whirl.name(),
                m.shape.name(),
                m.damping_ratio,
                m.rotor_participation
            );
        }
        for m in &pt.modes {
            if m.freq_hz < 400.0 && m.damping_ratio < 0.9 {
                assert!(m.is_rotor(), "{m:?}");
            }
            if m.freq_hz > 1000.0 {
                assert!(!m.is_rotor(), "{m:?}");
            }
        }
        assert!(pt.modes.iter().filter(|m| m.is_rotor()).count() >= 4);
    }
}
