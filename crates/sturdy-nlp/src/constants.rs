//! The constants of the method under the paper's names (Wächter & Biegler 2006), in one place
//! because the main iteration, the line search and the restoration driver all read them: the
//! barrier update, the fraction to the boundary, the multiplier safeguard, the filter's
//! acceptance test and the scaling of the optimality error.

/// Constants of the algorithm (the paper's names).
pub(crate) struct Constants {
    pub(crate) kappa_eps: f64,
    pub(crate) kappa_mu: f64,
    pub(crate) theta_mu: f64,
    pub(crate) tau_min: f64,
    pub(crate) kappa_sigma: f64,
    pub(crate) gamma_theta: f64,
    pub(crate) gamma_phi: f64,
    pub(crate) delta: f64,
    pub(crate) s_theta: f64,
    pub(crate) s_phi: f64,
    pub(crate) eta_phi: f64,
    pub(crate) gamma_alpha: f64,
    pub(crate) s_max: f64,
}

pub(crate) const C: Constants = Constants {
    kappa_eps: 10.0,
    kappa_mu: 0.2,
    theta_mu: 1.5,
    tau_min: 0.99,
    kappa_sigma: 1e10,
    gamma_theta: 1e-5,
    gamma_phi: 1e-8,
    delta: 1.0,
    s_theta: 1.1,
    s_phi: 2.3,
    eta_phi: 1e-4,
    gamma_alpha: 0.05,
    s_max: 100.0,
};
