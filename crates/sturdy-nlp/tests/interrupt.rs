//! A stop request ends every solve at its next iteration with `UserStop` and its last
//! iterate. (A file of its own: the request is process-wide, and the tests of one file run in
//! one process at the same time.)

mod common;
use common::Parabola;
use sturdy_nlp::{clear_stop_request, request_stop, solve, Options, Status};

#[test]
fn a_stop_request_ends_the_solve_at_once_and_clearing_it_lets_solves_run() {
    let options = Options {
        print_level: 0,
        ..Options::default()
    };
    let free = solve(&mut Parabola::default(), &options);
    assert_eq!(free.status, Status::Optimal);
    assert!(free.iterations > 1, "{} iterations", free.iterations);

    request_stop();
    let stopped = solve(&mut Parabola::default(), &options);
    assert_eq!((stopped.status, stopped.iterations), (Status::UserStop, 0));
    // The last iterate is returned: the start, pushed into its bound.
    assert_eq!(stopped.x.len(), 1);
    assert!(stopped.x[0] > 0.0 && stopped.x[0].is_finite());

    clear_stop_request();
    let again = solve(&mut Parabola::default(), &options);
    assert_eq!(
        (again.status, again.iterations),
        (Status::Optimal, free.iterations)
    );
}
