//! Options keep IPOPT's names and defaults, and (with the `serde` feature) read from text with
//! unknown names rejected.

use sturdy_nlp::Options;

#[test]
fn ipopt_defaults() {
    let o = Options::default();
    assert_eq!(
        (o.tol, o.acceptable_tol, o.acceptable_iter, o.max_iter),
        (1e-8, 1e-6, 15, 3000)
    );
    assert_eq!(
        (o.mu_init, o.bound_push, o.bound_frac, o.bound_mult_init_val),
        (0.1, 1e-2, 1e-2, 1.0)
    );
    assert_eq!(o.nlp_scaling_max_gradient, 100.0);
}

#[cfg(feature = "serde")]
#[test]
fn options_read_from_json_with_defaults_and_typo_detection() {
    let o: Options = serde_json::from_str(r#"{"tol": 1e-10, "max_iter": 50}"#).unwrap();
    assert_eq!((o.tol, o.max_iter, o.mu_init), (1e-10, 50, 0.1));
    let e = serde_json::from_str::<Options>(r#"{"tolerance": 1e-10}"#).unwrap_err();
    assert!(e.to_string().contains("unknown field `tolerance`"), "{e}");
}

mod common;
use common::Parabola;

/// `acceptable_iter` counts consecutive acceptable iterates, and 0 turns the acceptable stop
/// off, as in IPOPT. With an acceptable tolerance every iterate meets, 1 stops at once and 0
/// runs to the optimum.
#[test]
fn acceptable_iter_zero_turns_the_acceptable_stop_off() {
    use sturdy_nlp::{solve, Status};
    let loose = |acceptable_iter| Options {
        print_level: 0,
        acceptable_tol: 1e10,
        acceptable_iter,
        ..Options::default()
    };
    let once = solve(&mut Parabola::default(), &loose(1));
    assert_eq!((once.status, once.iterations), (Status::Acceptable, 0));
    let off = solve(&mut Parabola::default(), &loose(0));
    assert_eq!(off.status, Status::Optimal);
    assert!((off.x[0] - 3.0).abs() < 1e-6, "x = {}", off.x[0]);
}

/// Every numeric option is checked against its domain (NaN fails each), and the defaults pass.
#[test]
fn each_option_is_checked_against_its_domain() {
    assert_eq!(Options::default().validate(), Ok(()));
    type Break = fn(&mut Options);
    let cases: [(&str, Break); 10] = [
        ("tol", |o| o.tol = 0.0),
        ("mu_init", |o| o.mu_init = f64::NAN),
        ("bound_push", |o| o.bound_push = -1e-2),
        ("bound_frac", |o| o.bound_frac = 0.6),
        ("constr_mult_init_max", |o| o.constr_mult_init_max = -1.0),
        ("pivtol", |o| o.pivtol = 1.0),
        ("pivtolmax", |o| o.pivtolmax = 1e-9),
        ("mu_min", |o| o.mu_min = f64::INFINITY),
        ("sigma_min", |o| o.sigma_min = 1e3),
        ("adaptive_mu_kkterror_red_fact", |o| {
            o.adaptive_mu_kkterror_red_fact = f64::NAN
        }),
    ];
    for (name, break_it) in cases {
        let mut o = Options::default();
        break_it(&mut o);
        let e = o.validate().expect_err(name);
        assert_eq!(e.name, name, "{e}");
        assert!(e.to_string().starts_with(&format!("{name}: ")), "{e}");
    }
}

/// An invalid option, a NaN or crossed bound, or a starting value that is not finite where no
/// bound pins it, ends the solve before its first iteration, with the status saying which
/// (IPOPT's `Invalid_Option` and `Invalid_Problem_Definition`) and the start as the iterate.
#[test]
fn invalid_options_and_problems_end_the_solve_before_it_starts() {
    use sturdy_nlp::{solve, Status};
    let quiet = Options {
        print_level: 0,
        ..Options::default()
    };
    let bad_option = solve(
        &mut Parabola::default(),
        &Options {
            mu_init: 0.0,
            ..quiet.clone()
        },
    );
    assert_eq!(
        (bad_option.status, bad_option.iterations),
        (Status::InvalidOption, 0)
    );
    assert_eq!(bad_option.x.len(), 1);
    for (lower, upper, start) in [
        (f64::NAN, f64::INFINITY, 0.0),
        (1.0, 0.0, 0.5),
        (f64::INFINITY, f64::INFINITY, 0.0),
        (f64::NEG_INFINITY, f64::INFINITY, f64::NAN),
    ] {
        let mut p = Parabola {
            lower,
            upper,
            start,
        };
        let s = solve(&mut p, &quiet);
        assert_eq!(
            (s.status, s.iterations),
            (Status::InvalidProblem, 0),
            "[{lower}, {upper}] from {start}"
        );
    }
    // A NaN start inside a bound is pushed into it, as IPOPT does: the solve goes on.
    let mut pushed = Parabola {
        start: f64::NAN,
        ..Parabola::default()
    };
    assert_eq!(solve(&mut pushed, &quiet).status, Status::Optimal);
}
