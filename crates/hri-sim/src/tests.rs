use super::*;

/// Harmonic oscillator ẏ0 = y1, ẏ1 = −y0 (exact: cos, −sin).
struct Osc {
    after: u64,
    last_rhs: (f64, [f64; 2]),
    contract_ok: bool,
}

impl Osc {
    fn new() -> Self {
        Self {
            after: 0,
            last_rhs: (f64::NAN, [0.0; 2]),
            contract_ok: true,
        }
    }
}

impl OdeSystem for Osc {
    type Fault = &'static str;
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Self::Fault> {
        self.last_rhs = (t, [y[0], y[1]]);
        dy[0] = y[1];
        dy[1] = -y[0];
        Ok(())
    }
    fn after_step(&mut self, t: f64, y: &[f64]) -> Result<(), Self::Fault> {
        self.after += 1;
        if self.last_rhs.0 != t || self.last_rhs.1 != [y[0], y[1]] {
            self.contract_ok = false;
        }
        Ok(())
    }
}

impl Recorder for Osc {
    fn record(&mut self, t: f64, y: &[f64], row: &mut [f64]) {
        row[0] = t;
        row[1] = y[0];
    }
}

fn rk4_error(dt: f64) -> f64 {
    let mut i = Rk4::new(2, dt).unwrap();
    let mut y = [1.0, 0.0];
    i.advance(&mut Osc::new(), 0.0, &mut y, 2.0).unwrap();
    ((y[0] - 2.0f64.cos()).powi(2) + (y[1] + 2.0f64.sin()).powi(2)).sqrt()
}

#[test]
fn rk4_converges_with_order_four() {
    let e1 = rk4_error(0.1);
    let e2 = rk4_error(0.05);
    let e3 = rk4_error(0.025);
    let p1 = (e1 / e2).log2();
    let p2 = (e2 / e3).log2();
    assert!(
        (p1 - 4.0).abs() < 0.15 && (p2 - 4.0).abs() < 0.15,
        "orders {p1}, {p2}"
    );
}

#[test]
fn rk4_keeps_the_after_step_contract_and_counts_evals() {
    let mut sys = Osc::new();
    let mut i = Integrator::Rk4(Rk4::new(2, 0.01).unwrap());
    let mut y = [1.0, 0.0];
    let mut trace = Trace::new(&[("t", "s"), ("y", "1")], 200);
    let cfg = RunTimes {
        t0_s: 0.0,
        t_final_s: 1.0,
        output_interval_s: 0.1,
    };
    let r = run_continuous(&mut sys, &mut i, &mut y, &cfg, &mut trace);
    assert!(r.status.is_ok());
    assert!(sys.contract_ok);
    assert_eq!(sys.after, 100);
    assert_eq!(r.stats.accepted, 100);
    // 4 evaluations a step plus the very first one.
    assert_eq!(r.stats.rhs_evals, 401);
    assert_eq!(trace.rows(), 11);
    assert!((trace.row(10)[0] - 1.0).abs() < 1e-15);
    assert!((trace.row(5)[1] - 0.5f64.cos()).abs() < 1e-9);
}

#[test]
fn dopri5_meets_its_tolerance_and_contract() {
    for rtol in [1e-4, 1e-6, 1e-8, 1e-10] {
        let mut sys = Osc::new();
        let mut i = Dopri5::new(2, Dopri5Config::with_tolerances(rtol, rtol * 1e-2)).unwrap();
        let mut y = [1.0, 0.0];
        i.advance(&mut sys, 0.0, &mut y, 10.0).unwrap();
        let err = ((y[0] - 10.0f64.cos()).powi(2) + (y[1] + 10.0f64.sin()).powi(2)).sqrt();
        assert!(err < 200.0 * rtol, "rtol {rtol}: error {err}");
        assert!(sys.contract_ok);
        let s = i.stats();
        assert!(s.accepted > 0);
    }
}

#[test]
fn dopri5_is_fifth_order_at_fixed_steps() {
    // With huge tolerances and h_max forcing the step, the global error scales like h⁵.
    let run = |h: f64| {
        let mut cfg = Dopri5Config::with_tolerances(1.0, 1.0);
        cfg.h_init_s = Some(h);
        cfg.h_max_s = Some(h);
        let mut i = Dopri5::new(2, cfg).unwrap();
        let mut y = [1.0, 0.0];
        i.advance(&mut Osc::new(), 0.0, &mut y, 2.0).unwrap();
        ((y[0] - 2.0f64.cos()).powi(2) + (y[1] + 2.0f64.sin()).powi(2)).sqrt()
    };
    let p = (run(0.2) / run(0.1)).log2();
    assert!((p - 5.0).abs() < 0.3, "order {p}");
}

/// ẏ = y²: blows up at t = 1 from y(0) = 1.
struct Blowup;
impl OdeSystem for Blowup {
    type Fault = &'static str;
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Self::Fault> {
        dy[0] = y[0] * y[0];
        Ok(())
    }
}
impl Recorder for Blowup {
    fn record(&mut self, t: f64, y: &[f64], row: &mut [f64]) {
        row[0] = t;
        row[1] = y[0];
    }
}

#[test]
fn non_finite_state_stops_the_run_and_keeps_the_trace() {
    let mut i = Integrator::Rk4(Rk4::new(1, 0.05).unwrap());
    let mut y = [1.0];
    let mut trace = Trace::new(&[("t", "s"), ("y", "1")], 100);
    let cfg = RunTimes {
        t0_s: 0.0,
        t_final_s: 3.0,
        output_interval_s: 0.1,
    };
    let r = run_continuous(&mut Blowup, &mut i, &mut y, &cfg, &mut trace);
    match r.status {
        Err(SimError::NonFinite { t, index: 0, .. }) => assert!(t > 1.0 && t < 3.0, "t = {t}"),
        other => panic!("expected NonFinite, got {other:?}"),
    }
    assert!(trace.rows() >= 10, "rows before the fault are kept");
    assert!(r.t_end > 1.0);
}

/// Faults whenever y0 > 0.5 (a barrier on the state).
struct Barrier;
impl OdeSystem for Barrier {
    type Fault = f64;
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Self::Fault> {
        if y[0] > 0.5 {
            return Err(y[0]);
        }
        dy[0] = 1.0;
        Ok(())
    }
}

#[test]
fn faults_carry_the_time() {
    let mut i = Rk4::new(1, 0.01).unwrap();
    let mut y = [0.0];
    match i.advance(&mut Barrier, 0.0, &mut y, 1.0) {
        Err(SimError::Fault { t, fault }) => {
            assert!(fault > 0.5);
            assert!((t - 0.5).abs() < 0.02, "t = {t}");
        }
        other => panic!("{other:?}"),
    }
    let mut d = Dopri5::new(1, Dopri5Config::with_tolerances(1e-6, 1e-9)).unwrap();
    let mut y = [0.0];
    assert!(matches!(
        d.advance(&mut Barrier, 0.0, &mut y, 1.0),
        Err(SimError::Fault { .. })
    ));
    assert!(y[0] <= 0.5 + 1e-9, "y holds the last accepted state");
}

/// A sampled system: ẏ = u with u = −y sampled and held (discrete-time decay).
struct Zoh {
    u: f64,
    samples: u32,
}
impl OdeSystem for Zoh {
    type Fault = &'static str;
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, _y: &[f64], dy: &mut [f64]) -> Result<(), Self::Fault> {
        dy[0] = self.u;
        Ok(())
    }
}
impl SampledSystem for Zoh {
    fn sample(&mut self, _t: f64, y: &[f64]) -> Result<(), Self::Fault> {
        self.u = -y[0];
        self.samples += 1;
        Ok(())
    }
}
impl Recorder for Zoh {
    fn record(&mut self, t: f64, y: &[f64], row: &mut [f64]) {
        row[0] = t;
        row[1] = y[0];
    }
}

#[test]
fn sampled_loop_holds_inputs_between_samples() {
    let mut sys = Zoh { u: 0.0, samples: 0 };
    let mut i = Integrator::Rk4(Rk4::new(1, 0.01).unwrap());
    let mut y = [1.0];
    let cfg = RunTimes {
        t0_s: 0.0,
        t_final_s: 1.0,
        output_interval_s: 0.2,
    };
    let mut trace = Trace::new(&[("t", "s"), ("y", "1")], cfg.output_rows());
    let r = run_sampled(&mut sys, &mut i, &mut y, &cfg, 0.1, &mut trace).unwrap();
    assert!(r.status.is_ok());
    assert_eq!(sys.samples, 10);
    // Exact discrete solution: y_{k+1} = (1 − T) y_k.
    assert!((y[0] - 0.9f64.powi(10)).abs() < 1e-12);
    assert_eq!(trace.rows(), 6);
    assert!(run_sampled(&mut sys, &mut i, &mut y, &cfg, 0.15, &mut trace).is_err());
}

#[test]
fn loop_config_is_validated() {
    let bad = [
        (0.0, 0.0, 0.1, "t_final_s"),
        (0.0, 1.0, 0.0, "output_interval_s"),
        (0.0, 1.0, 2.0, "output_interval_s"),
        (0.0, f64::NAN, 0.1, "t_final_s"),
    ];
    for (t0, tf, dt, field) in bad {
        let c = RunTimes {
            t0_s: t0,
            t_final_s: tf,
            output_interval_s: dt,
        };
        let e = c.validate().unwrap_err().to_string();
        assert!(e.contains(field), "{e}");
    }
    // More rows than a trace may hold: refused before any allocation.
    let c = RunTimes {
        t0_s: 0.0,
        t_final_s: 1e9,
        output_interval_s: 0.01,
    };
    match c.validate().unwrap_err() {
        SimConfigError::TooManyRows { rows, limit, .. } => {
            assert!(rows > limit);
            assert_eq!(limit, RunTimes::MAX_OUTPUT_ROWS);
        }
        other => panic!("{other:?}"),
    }
    let c = RunTimes {
        t0_s: 0.0,
        t_final_s: 1e300,
        output_interval_s: 1e-300,
    };
    assert_eq!(c.output_rows(), usize::MAX, "saturates");
    assert!(c.validate().unwrap_err().to_string().contains("trace rows"));
    let c = RunTimes {
        t0_s: 0.0,
        t_final_s: 3.9e4,
        output_interval_s: 0.01,
    };
    assert!(c.validate().is_ok(), "11 h at 10 ms is allowed");
    assert!(Rk4::new(1, -1.0).unwrap_err().to_string().contains("dt_s"));
    assert!(Dopri5::new(1, Dopri5Config::with_tolerances(0.0, 1e-9)).is_err());
}

#[test]
fn full_trace_drops_rows_instead_of_allocating() {
    let mut t = Trace::new(&[("a", "1")], 2);
    assert!(t.next_row().is_some());
    assert!(t.next_row().is_some());
    assert!(t.next_row().is_none());
    assert_eq!(t.dropped(), 1);
    assert_eq!(t.rows(), 2);
}

#[test]
fn nonfinite_flag_is_set_exactly_for_nan_and_infinities() {
    let finite = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        f64::MAX,
        f64::MIN,
        f64::MIN_POSITIVE,
        5e-324,
        -5e-324,
        1e300,
    ];
    for v in finite {
        assert_eq!(nonfinite_flag(v), 0, "{v:e}");
    }
    for v in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN, -f64::NAN] {
        assert_ne!(nonfinite_flag(v), 0, "{v}");
    }
    let e = check_finite::<String>(2.0, &[1.0, f64::NAN, 3.0]).unwrap_err();
    assert!(matches!(e, SimError::NonFinite { index: 1, .. }), "{e}");
    assert!(check_finite::<String>(2.0, &[1.0, f64::MAX, -0.0]).is_ok());
}

/// ẏ = a·y: with a huge rate the state overflows within a few steps.
struct Exploding {
    rate: f64,
    accepted: Vec<f64>,
}

impl OdeSystem for Exploding {
    type Fault = &'static str;
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Self::Fault> {
        dy[0] = self.rate * y[0];
        Ok(())
    }
    fn after_step(&mut self, _t: f64, y: &[f64]) -> Result<(), Self::Fault> {
        self.accepted.push(y[0]);
        Ok(())
    }
}

#[test]
fn a_step_that_overflows_leaves_the_last_accepted_state() {
    for mut integ in [
        Integrator::Rk4(Rk4::new(1, 0.01).unwrap()),
        Integrator::Dopri5(Dopri5::new(1, Dopri5Config::with_tolerances(1e300, 1e300)).unwrap()),
    ] {
        let mut sys = Exploding {
            rate: 1e30,
            accepted: vec![],
        };
        let mut y = [1.0];
        let e = integ.advance(&mut sys, 0.0, &mut y, 1.0).unwrap_err();
        // RK4 takes the step and finds it non-finite; DOPRI5 rejects it on its error estimate
        // until the step is too small. Either way `y` is the last accepted state.
        if matches!(integ, Integrator::Rk4(_)) {
            assert!(matches!(e, SimError::NonFinite { index: 0, .. }), "{e}");
        }
        assert!(y[0].is_finite(), "y = {}", y[0]);
        let last = sys.accepted.last().copied().unwrap_or(1.0);
        assert_eq!(y[0], last, "the last accepted state");
    }
}
