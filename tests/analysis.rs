//! Cross-checks of the analysis against the models themselves.

use platoon_lab::analysis::stability;
use platoon_lab::models::{
    step_acceleration_model, AccelerationModel, Idm, IdmParams, LeaderCommand, Ovm, OvmParams,
    PlatoonState,
};

/// Drives a platoon at the equilibrium of `v0` with the leader's speed
/// v0 + ε·sin(ωt) (ε = 1 mm/s, linear regime) and returns each car's steady-state amplitude,
/// from a least-squares sine/cosine fit over the last 20 periods.
fn amplitudes<M: AccelerationModel>(model: &M, v0: f64, omega: f64, cars: usize) -> Vec<f64> {
    let eps = 1e-3;
    let dt = 0.005;
    let spacing = stability::equilibrium_spacing(model, v0).unwrap();
    let mut p = PlatoonState::at_rest(cars, spacing);
    p.v.iter_mut().for_each(|v| *v = v0);
    let period = 2.0 * std::f64::consts::PI / omega;
    let settle = 60.0 * period;
    let steps = ((settle + 20.0 * period) / dt).round() as usize;
    let first = (settle / dt).round() as usize;
    let (mut s, mut c) = (vec![0.0; cars], vec![0.0; cars]);
    for k in 0..steps {
        let t = (k + 1) as f64 * dt;
        let cmd = LeaderCommand {
            target: v0 + eps * (omega * t).sin(),
            exact: true,
        };
        step_acceleration_model(model, dt, &mut p, cmd);
        if k >= first {
            for i in 0..cars {
                s[i] += (p.v[i] - v0) * (omega * t).sin();
                c[i] += (p.v[i] - v0) * (omega * t).cos();
            }
        }
    }
    let n = (steps - first) as f64;
    (0..cars)
        .map(|i| 2.0 / n * (s[i] * s[i] + c[i] * c[i]).sqrt())
        .collect()
}

/// Eq. (10): a sine of frequency ω grows by |H(jω)| from one car to the next. At the peak
/// frequency that is ‖H‖∞ per car, ‖H‖∞ⁿ after n cars. The simulation with ballistic steps of
/// 0.005 s must agree within 0.5 % per car: its error is first order in dt (0.01 % to 0.26 %
/// here; twice that with dt = 0.01 s).
fn check_transfer_function<M: AccelerationModel>(name: &str, model: &M) {
    let v0 = 38.0 / 3.6;
    let st = stability::stability(model, v0).unwrap();
    // At the peak over 15 cars; at 3× the peak, where |H| < 1, over the first 3 (further back
    // the amplitude sinks below the transients).
    for (omega, n) in [(st.omega, 15), (3.0 * st.omega, 3)] {
        let amp = amplitudes(model, v0, omega, n + 1);
        let per_car = (amp[n] / amp[0]).powf(1.0 / n as f64);
        let predicted = st.magnitude(omega);
        assert!(
            (per_car / predicted - 1.0).abs() < 5e-3,
            "{name} at ω = {omega:.4}: simulated {per_car:.5} per car, |H| = {predicted:.5}"
        );
        if n == 15 {
            let ratio = st.amplitude_ratio(15.0) / (amp[15] / amp[0]);
            assert!((ratio - 1.0).abs() < 0.02, "{name}: ‖H‖∞¹⁵ off by {ratio}");
        }
    }
}

#[test]
fn simulated_growth_per_car_is_the_transfer_function_ovm() {
    check_transfer_function("ovm", &Ovm::new(OvmParams::default()));
}

#[test]
fn simulated_growth_per_car_is_the_transfer_function_idm() {
    check_transfer_function("idm", &Idm::new(IdmParams::default()));
}
