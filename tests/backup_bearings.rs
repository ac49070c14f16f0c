//! The backup bearings and the failure scenario (MODEL.md §11, crates/model/src/physics/backup.rs)
//! obey their laws on the CPU path: a frictionless impact rebounds with the restitution of the
//! spring-damper; the total energy never increases without friction; friction opposes the
//! slip of the contact point; friction drives a forward whirl for the seed's bore layout and a
//! backward one for a journal; halving dt leaves the peak contact force within 2%; results do
//! not depend on thread count or chunking; bad inputs are refused naming the parameter.
//!
//! "Magnets off": bias i0 = 0 and gains P = D = 0 make every coil command 0, and with linear
//! material the operating point of a magnet with no current is B = 0, so every bearing force
//! is 0 (asserted at every step). The machine is vertical: no radial gravity.

mod common;

use rotorsweep::case::{Case, CaseParams, MaterialKind, Scenario};
use rotorsweep::cpu::{self, CaseState, StepTrace};
use rotorsweep::physics::backup::{Backup, Layout};
use rotorsweep::physics::material::SolveWork;

/// A case with the magnets off (module doc) and backup bearings, spinning at `rpm`.
fn magnets_off(rpm: f64, mu: f64, damping: f64) -> CaseParams {
    let mut p = CaseParams::new(Scenario::Unbalance);
    p.rpm = Some(rpm);
    p.i0_a = 0.0;
    p.p_a_per_m = 0.0;
    p.d_as_per_m = 0.0;
    p.material = MaterialKind::Linear;
    p.backup = true;
    p.backup_mu = mu;
    p.backup_damping_ns_per_m = damping;
    p.t_end_s = Some(0.05);
    p
}

/// Runs `case` from the centred rotor with rates `qd0`, calling `f(n, state, trace)` after
/// each step until it returns false or the case ends; asserts the bearings pull with 0 N.
fn drive(case: &Case, qd0: [f64; 4], mut f: impl FnMut(u32, &CaseState, &StepTrace) -> bool) {
    let mut st = CaseState::new(case);
    st.qd = qd0;
    let mut tr = StepTrace::default();
    let mut work = SolveWork::default();
    for n in 0..case.n_steps {
        if !cpu::step(case, &mut st, n, Some(&mut tr), &mut work) {
            break;
        }
        assert_eq!(tr.f_amb, [0.0; 4], "magnets off: no bearing force");
        if !f(n, &st, &tr) {
            break;
        }
    }
}

/// `[x_A, x_B, y_A, y_B]` of `q` (or of its rates).
fn planes(c: &Case, q: &[f64; 4]) -> [f64; 4] {
    let (a, b) = (c.rotor.a_m, c.rotor.b_m);
    [
        q[1] + a * q[0],
        q[1] + b * q[0],
        q[3] + a * q[2],
        q[3] + b * q[2],
    ]
}

/// The rebound speed of plane A after its first contact, over the approach speed `v0`.
fn measured_restitution(c: &Case, qd0: [f64; 4], v0: f64) -> f64 {
    let (mut touched, mut e) = (false, f64::NAN);
    drive(c, qd0, |_, st, _| {
        let s = planes(c, &st.q);
        let r = (s[0] * s[0] + s[2] * s[2]).sqrt();
        if r > c.backup.clearance_m {
            touched = true;
            return true;
        }
        if touched {
            e = -planes(c, &st.qd)[0] / v0;
            return false;
        }
        true
    });
    e
}

/// `m x'' = -max(0, k x + c x')` from x = 0, x' = v0, integrated independently (RK4 at 1e-8
/// s) to the exit x = 0: the rebound speed over v0 of the clamped spring-damper.
fn clamped_restitution(m: f64, k: f64, c: f64, v0: f64) -> f64 {
    let acc = |x: f64, v: f64| -(k * x + c * v).max(0.0) / m;
    let (mut x, mut v, h) = (0.0f64, v0, 1e-8);
    loop {
        let (k1x, k1v) = (v, acc(x, v));
        let (k2x, k2v) = (v + 0.5 * h * k1v, acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v));
        let (k3x, k3v) = (v + 0.5 * h * k2v, acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v));
        let (k4x, k4v) = (v + h * k3v, acc(x + h * k3x, v + h * k3v));
        x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        if x < 0.0 {
            return -v / v0;
        }
    }
}

/// Law: Omega = 0, mu = 0, magnets off; a rotor moving radially towards its ring at v0 leaves
/// it at e v0, e = exp(-pi zeta / sqrt(1 - zeta^2)), zeta = c_k / (2 sqrt(k_b m_eff)):
/// m_eff = m / 2 = 30.6 kg per ring when both planes arrive together (translation), m_eff =
/// 1 / (1/m + a^2 / I_t) = 27.8 kg when plane A arrives alone (B at rest: x' = -b eta',
/// eta' = v0 / (a - b)). The closed form is the unclamped spring-damper's; F_n = max(0, ...)
/// releases the rotor a little before d = 0, so the exact value is the clamped oscillator's
/// (integrated independently): the step must match that within 0.3%, and the closed form
/// within 1.5% at zeta = 0.01 (the default damping) and 4% at zeta = 0.1.
#[test]
fn frictionless_impact_rebounds_with_the_spring_damper_restitution() {
    let v0 = 0.05;
    for damping in [1e3, 1.1e4] {
        let c = magnets_off(0.0, 0.0, damping).resolve().unwrap();
        let (m, a, b) = (c.rotor.m_kg, c.rotor.a_m, c.rotor.b_m);
        let k = c.backup.stiffness_n_per_m;
        let one = Backup::plane_mass_kg(&c.rotor);
        let eta_d = v0 / (a - b);
        for (what, m_eff, qd0) in [
            ("both planes", 0.5 * m, [0.0, v0, 0.0, 0.0]),
            ("plane A alone", one, [eta_d, -b * eta_d, 0.0, 0.0]),
        ] {
            let zeta = damping / (2.0 * (k * m_eff).sqrt());
            let closed = (-std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
            let clamped = clamped_restitution(m_eff, k, damping, v0);
            let e = measured_restitution(&c, qd0, v0);
            println!(
                "{what}: c_k {damping} N s/m, m_eff {m_eff:.3} kg, zeta {zeta:.5}: e measured {e:.6}, clamped spring-damper {clamped:.6}, closed form {closed:.6}"
            );
            assert!(
                (e - clamped).abs() < 3e-3 * clamped,
                "{what}: {e} vs {clamped}"
            );
            let bar = if zeta < 0.02 { 0.015 } else { 0.04 };
            assert!((e - closed).abs() < bar * closed, "{what}: {e} vs {closed}");
        }
    }
    let c = magnets_off(0.0, 0.0, 1e3).resolve().unwrap();
    let one = Backup::plane_mass_kg(&c.rotor);
    println!("m = {} kg, single-plane m_eff = {one} kg", c.rotor.m_kg);
    assert!((one - 27.8).abs() < 0.05 && (0.5 * c.rotor.m_kg - 30.6).abs() < 0.05);
}

/// Law: without friction and magnets, at Omega = 0, the total energy
/// `1/2 m (x'^2 + y'^2) + 1/2 I_t (eta'^2 + psi'^2) + sum 1/2 k_b d^2` never increases over
/// a run of oblique impacts in both planes with the default damper (which only takes
/// energy): no step raises it by more than 1e-9 E0. Without the damper it is conserved: the
/// RK4 error moves it by at most 1e-4 E0 within an impact (measured 1.4e-5 in one step at the
/// kink of the force law) and 1e-5 E0 over the run.
#[test]
fn energy_never_increases_without_friction() {
    for damping in [1e3, 0.0] {
        let c = magnets_off(0.0, 0.0, damping).resolve().unwrap();
        let energy = |st: &CaseState| {
            let (r, q, qd) = (&c.rotor, &st.q, &st.qd);
            0.5 * r.m_kg * (qd[1] * qd[1] + qd[3] * qd[3])
                + 0.5 * r.it_kgm2 * (qd[0] * qd[0] + qd[2] * qd[2])
                + c.backup.elastic_energy_j(r, q)
        };
        let qd0 = [0.07, 0.03, -0.05, 0.04];
        let e0 = energy(&CaseState {
            qd: qd0,
            ..CaseState::new(&c)
        });
        let (mut last, mut worst_rise, mut contacts) = (e0, f64::MIN, 0u32);
        let mut worst_dev = 0.0f64;
        drive(&c, qd0, |_, st, _| {
            let e = energy(st);
            worst_rise = worst_rise.max((e - last) / e0);
            worst_dev = worst_dev.max((e - e0).abs() / e0);
            if c.backup.elastic_energy_j(&c.rotor, &st.q) > 0.0 {
                contacts += 1;
            }
            last = e;
            true
        });
        println!(
            "c_k {damping}: E0 {e0:.6e} J, final {last:.6e} J ({:.7} of E0), largest rise in a step {worst_rise:.3e} E0, largest |E - E0| {worst_dev:.3e} E0, {contacts} steps in contact",
            last / e0
        );
        assert!(contacts > 500, "the run must have impacts");
        if damping > 0.0 {
            assert!(
                worst_rise < 1e-9,
                "energy rose by {worst_rise} E0 in a step"
            );
            assert!(last < 0.9 * e0, "the damper takes energy");
        } else {
            assert!(worst_dev < 1e-4, "no damper: conserved within an impact");
            assert!(
                (last - e0).abs() < 1e-5 * e0,
                "no damper: conserved over the run"
            );
        }
    }
}

/// Law: at speed (18,000 rpm, mu = 0.1, magnets off, the rotor pushed into both rings at
/// 0.05 m/s), the friction force on the rotor opposes the slip of its contact point, found
/// here from the geometry (the bore's point at -R_b n moves at v + Omega z x (-R_b n)): the
/// mean over the contact steps of the tangential force along the slip direction is -mu F_n
/// (the slip is far above v_reg = 1 mm/s), and it does negative work on every contact step.
#[test]
fn friction_opposes_the_slip() {
    let c = magnets_off(18_000.0, 0.1, 1e3).resolve().unwrap();
    let (omega, r_b) = (c.omega, c.backup.radius_m);
    let (mut sum_t, mut sum_n, mut steps, mut positive_work) = (0.0, 0.0, 0u32, 0u32);
    drive(&c, [0.0, 0.05, 0.0, 0.0], |_, st, _| {
        let (f, contacts) = c.backup.forces(&c.rotor, &st.q, &st.qd, omega);
        let (s, sd) = (planes(&c, &st.q), planes(&c, &st.qd));
        for p in 0..2 {
            if contacts[p].penetration_m <= 0.0 {
                continue;
            }
            let r = (s[p] * s[p] + s[p + 2] * s[p + 2]).sqrt();
            let (nx, ny) = (s[p] / r, s[p + 2] / r);
            // contact point velocity: v + Omega z x (-R_b n) = v - Omega R_b (-ny, nx)
            let (vx, vy) = (sd[p] + omega * r_b * ny, sd[p + 2] - omega * r_b * nx);
            let v_t = -ny * vx + nx * vy; // along t = (-ny, nx)
            let f_t = -ny * f[p] + nx * f[p + 2];
            sum_t += f_t * v_t.signum();
            sum_n += contacts[p].normal_n;
            steps += 1;
            if f_t * v_t > 0.0 {
                positive_work += 1;
            }
        }
        true
    });
    let (mean_t, mean_n) = (sum_t / steps as f64, sum_n / steps as f64);
    println!(
        "{steps} plane-steps in contact: mean tangential force along the slip {mean_t:.3} N, expected -mu F_n = {:.3} N; steps with positive friction work: {positive_work}",
        -0.1 * mean_n
    );
    assert!(steps > 100);
    assert!(mean_t < 0.0 && (mean_t + 0.1 * mean_n).abs() < 1e-3 * 0.1 * mean_n);
    assert_eq!(positive_work, 0);
}

/// The failure scenario at the defaults (18,000 rpm, power lost at 0.05 s, t_end 0.5 s) with
/// friction `mu` and layout `layout`.
fn failure(mu: f64, layout: Layout) -> rotorsweep::metrics::Metrics {
    let mut p = CaseParams::new(Scenario::Failure);
    p.backup_mu = mu;
    p.backup_layout = layout;
    cpu::run_case(&p.resolve().unwrap()).0
}

/// Law (bore, the seed's layout): dry friction on the rotor's bore drives a forward whirl,
/// whirl_ratio > 0, growing with mu (0.05, 0.1, 0.2), above the frictionless failure's.
#[test]
fn bore_friction_drives_a_forward_whirl_growing_with_mu() {
    let w0 = failure(0.0, Layout::Bore).whirl_ratio;
    let mut last = w0;
    for mu in [0.05, 0.1, 0.2] {
        let m = failure(mu, Layout::Bore);
        println!(
            "bore mu {mu}: whirl_ratio {:.4} (outcome {}, contact_fraction {:.3}, peak_contact_force {:.0} N, spin_loss_fraction {:.2e}); mu = 0: {w0:.4}",
            m.whirl_ratio,
            m.outcome.name(),
            m.contact_fraction,
            m.peak_contact_force_n,
            m.spin_loss_fraction
        );
        assert!(m.whirl_ratio > 0.0 && m.whirl_ratio > last, "mu {mu}");
        last = m.whirl_ratio;
    }
}

/// Law (journal): friction on a journal inside its ring drives a backward whirl,
/// whirl_ratio < 0, more negative with mu (0.1, 0.3).
#[test]
fn journal_friction_drives_a_backward_whirl() {
    let mut last = 0.0;
    for mu in [0.1, 0.3] {
        let m = failure(mu, Layout::Journal);
        println!(
            "journal mu {mu}: whirl_ratio {:.4} (outcome {}, contact_fraction {:.3})",
            m.whirl_ratio,
            m.outcome.name(),
            m.contact_fraction
        );
        assert!(m.whirl_ratio < last, "mu {mu}");
        last = m.whirl_ratio;
    }
}

/// After a failure with mu = 0 the rotor bounces in its ring with no friction to drive a
/// whirl: |whirl_ratio| stays below 0.06, against 0.13 with the default mu = 0.1 (what is
/// left is the unbalance forcing's drift of the bouncing rotor around the ring, close to the
/// contact resonance sqrt(k_b / m_eff) = 1808 rad/s at Omega = 1885 rad/s).
#[test]
fn frictionless_failure_has_no_friction_whirl() {
    let m = failure(0.0, Layout::Bore);
    let d = failure(0.1, Layout::Bore);
    println!(
        "mu 0: whirl_ratio {:.4}, outcome {}, contact_fraction {:.3}, final_contact_fraction {:.3}, spin_loss {}; mu 0.1: whirl_ratio {:.4}",
        m.whirl_ratio,
        m.outcome.name(),
        m.contact_fraction,
        m.final_contact_fraction,
        m.spin_loss_fraction,
        d.whirl_ratio
    );
    assert_eq!(m.outcome.name(), "contact");
    assert!(m.whirl_ratio.abs() < 0.06 && d.whirl_ratio > 2.0 * m.whirl_ratio.abs());
    assert_eq!(m.spin_loss_fraction, 0.0);
}

/// The largest normal force of the first impact (from the first contact to the first step
/// with neither plane in contact) of `case` started with rates `qd0`, and the step it began.
fn first_impact_peak(case: &Case, qd0: [f64; 4]) -> (f64, u32) {
    let mut st = CaseState::new(case);
    st.qd = qd0;
    let mut work = SolveWork::default();
    let (mut peak, mut start) = (0.0f64, None);
    for n in 0..case.n_steps {
        if !cpu::step(case, &mut st, n, None, &mut work) {
            break;
        }
        let (_, c) = case.backup.forces(&case.rotor, &st.q, &st.qd, case.omega);
        let touching = c[0].penetration_m > 0.0 || c[1].penetration_m > 0.0;
        if touching {
            start.get_or_insert(n);
            peak = peak.max(c[0].normal_n).max(c[1].normal_n);
        } else if start.is_some() {
            break;
        }
    }
    (peak, start.unwrap_or(u32::MAX))
}

/// Step size (MODEL.md §11): the peak force of an impact converges in dt. Magnets off, 18,000
/// rpm, mu = 0.1, the rotor pushed into its ring at 0.3 m/s (about the speed of a failing
/// rotor's first impact); halving dt from 1e-5 s changes the peak force by less than 2% for
/// every stiffness whose contact period spans >= 50 steps (the rule `resolve` enforces:
/// MIN_STEPS_PER_CONTACT), and by less than 0.1% at the default (330 steps).
///
/// Not a law but a fact the failure study must state: the failure case's contacts are not
/// converged in dt pointwise. Its first impact comes at the same time (0.237 s, the slow
/// fall from the unstable centre under the remanence) but grazes the ring, and a grazing
/// impact's peak force is sensitive (printed, 538 N vs 835 N); the later bouncing is
/// sensitive to its start as rub is, so one case's whirl_ratio moves with dt (0.129 at 1e-5 s,
/// 0.106 at 5e-6 s at the defaults) and a study reads the trend of a map, not one case.
#[test]
fn halving_dt_changes_the_peak_contact_force_by_less_than_2_percent() {
    let period = |k: f64| {
        let c = magnets_off(0.0, 0.0, 1e3).resolve().unwrap();
        Backup {
            stiffness_n_per_m: k,
            ..c.backup
        }
        .contact_period_s(&c.rotor)
    };
    for (k, bar) in [(1e8, 1e-3), (1e9, 2e-2), (4.3e9, 2e-2)] {
        let mut peaks = Vec::new();
        for dt in [1e-5, 5e-6] {
            let mut p = magnets_off(18_000.0, 0.1, 1e3);
            p.backup_stiffness_n_per_m = k;
            p.dt_s = dt;
            p.t_end_s = Some(0.01);
            peaks.push(first_impact_peak(&p.resolve().unwrap(), [0.0, 0.3, 0.0, 0.0]).0);
        }
        let change = (peaks[1] - peaks[0]).abs() / peaks[1];
        println!(
            "k_b {k:e} N/m: {:.0} steps of 1e-5 s per contact period; peak force {:.2} N (dt 1e-5), {:.2} N (dt 5e-6): change {change:.2e} (bar {bar})",
            period(k) / 1e-5,
            peaks[0],
            peaks[1]
        );
        assert!(change < bar, "k_b {k}: {change}");
    }
    let mut first = Vec::new();
    for dt in [1e-5, 5e-6] {
        let mut p = CaseParams::new(Scenario::Failure);
        p.dt_s = dt;
        first.push(first_impact_peak(&p.resolve().unwrap(), [0.0; 4]));
    }
    let change = (first[1].0 - first[0].0).abs() / first[1].0;
    let (t0, t1) = (first[0].1 as f64 * 1e-5, first[1].1 as f64 * 5e-6);
    println!(
        "failure case, first impact: peak {:.2} N at {t0:.5} s (dt 1e-5), {:.2} N at {t1:.5} s (dt 5e-6): change {change:.2e}",
        first[0].0, first[1].0
    );
    assert!((t0 - t1).abs() < 1e-3, "the fall takes the same time");
}

/// The step rule (MODEL.md §11): a contact period of fewer than 50 steps is refused, naming
/// the parameter set and the bound; at the bound the case resolves. Bad inputs: negative
/// stiffness, c_b >= clearance_m, the failure scenario without backup bearings, t_fail_s at
/// or after t_end_s, a backup parameter without backup bearings (sweep file and flag).
#[test]
fn bad_backup_inputs_are_refused_naming_the_parameter() {
    let mut p = CaseParams::new(Scenario::Failure);
    p.backup_stiffness_n_per_m = 1e10;
    let e = p.resolve().unwrap_err().to_string();
    println!("{e}");
    assert!(
        e.starts_with("backup_stiffness_n_per_m = 1e10: must be <= 4.3"),
        "{e}"
    );
    p.backup_stiffness_n_per_m = 4.3e9;
    assert!(p.resolve().is_ok(), "below the bound");
    p.dt_s = 2e-5;
    p.backup_stiffness_n_per_m = 2e9;
    let e = p.resolve().unwrap_err().to_string();
    println!("{e}");
    assert!(e.starts_with("dt_s = 2e-5: must be <= "), "{e}");
    let mut p = CaseParams::new(Scenario::Failure);
    for (set, want) in [
        (
            (|p: &mut CaseParams| p.backup_stiffness_n_per_m = -1e8) as fn(&mut CaseParams),
            "backup_stiffness_n_per_m = -1e8: must be in (0, 1e12]",
        ),
        (
            |p| p.backup_clearance_m = Some(0.79e-3),
            "backup_clearance_m = 7.9e-4: must be < clearance_m = 7.9e-4 m",
        ),
        (
            |p| p.clearance_m = Some(0.3e-3),
            "clearance_m = 3e-4: must be > backup_clearance_m = 4e-4 m",
        ),
        (
            |p| p.backup = false,
            "backup = false: must be true in the failure scenario",
        ),
        (
            |p| p.t_fail_s = 0.5,
            "t_fail_s = 0.5: must be < t_end_s = 0.5 s",
        ),
        (
            |p| p.backup_mu = -0.1,
            "backup_mu = -0.1: must be in [0, 2]",
        ),
    ] {
        let mut q = p.clone();
        set(&mut q);
        let e = q.resolve().unwrap_err().to_string();
        println!("{e}");
        assert!(e.starts_with(want), "{e}");
    }
    p.backup_clearance_m = Some(0.3e-3);
    assert!(p.resolve().is_ok());
    // the command line and a sweep file refuse a backup parameter no case reads
    let out = common::bin()
        .args(["simulate", "--backup-mu", "0.2", "--backend", "cpu"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    println!("{err}");
    assert_eq!(out.status.code(), Some(2));
    assert!(
        err.contains("--backup-mu") && err.contains("--backup true"),
        "{err}"
    );
}

/// Results do not depend on the thread count or the chunking: a sweep of failure cases run
/// with 1 thread in chunks of 1 and with 2 threads in one chunk writes the same `cases.csv`.
#[test]
fn failure_sweep_is_independent_of_threads_and_chunks() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("f.toml");
    std::fs::write(
        &file,
        "name = \"f\"\nscenario = \"failure\"\nlinear = false\n[[axis]]\nparam = \"backup_mu\"\nvalues = [0.0, 0.1, 0.2]\n[[axis]]\nparam = \"backup_layout\"\nvalues = [\"bore\", \"journal\"]\n",
    )
    .unwrap();
    let mut texts = Vec::new();
    for (threads, chunk) in [("1", "1"), ("2", "6")] {
        let out = tmp.path().join(format!("out{threads}"));
        let o = common::bin()
            .args([
                "sweep",
                file.to_str().unwrap(),
                "--backend",
                "cpu",
                "--threads",
                threads,
            ])
            .args(["--chunk", chunk, "--out", out.to_str().unwrap()])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        println!("{threads} threads, chunk {chunk}: {}", err.trim());
        assert!(o.status.success(), "{err}");
        texts.push(std::fs::read(out.join("cases.csv")).unwrap());
    }
    assert_eq!(texts[0], texts[1], "cases.csv differs");
    let text = String::from_utf8_lossy(&texts[0]);
    assert!(
        text.matches(",contact,").count() >= 3,
        "the cases reach their rings"
    );
    println!("cases.csv identical ({} bytes)", texts[0].len());
}
