//! The stress suite's cases, run once each and printed: a quick look without the whole report.

use metamer::core::report::stress::*;
fn main() {
    let cases = cases().unwrap();
    let mut agg = std::collections::BTreeMap::new();
    for c in &cases {
        for s in solvers_for(c) {
            let r = run(c, s).unwrap();
            if let Some(p) = check(&r) {
                println!("PROBLEM {} {} {}: {p}", c.group, c.name, r.solver);
            }
            let e = agg
                .entry((c.group, r.solver))
                .or_insert((0, 0, 0, 0, 0, 0usize, 0f64));
            e.0 += 1;
            match r.solution.status {
                metamer::core::solve::cycle::Status::Converged => e.1 += 1,
                metamer::core::solve::cycle::Status::Stalled => e.2 += 1,
                metamer::core::solve::cycle::Status::Infeasible => e.3 += 1,
                _ => e.4 += 1,
            }
            e.5 = e.5.max(r.solution.steps);
            e.6 = e.6.max(r.solution.elapsed.as_secs_f64());
            if c.group == "monochromatic"
                && r.solver == "newton"
                && r.solution.status != metamer::core::solve::cycle::Status::Converged
            {
                println!(
                    "newton fail {} {:?} res {}",
                    c.name, r.solution.status, r.solution.residual
                );
            }
        }
    }
    for (k, v) in agg {
        println!(
            "{k:?}: n {} conv {} stalled {} infeas {} cap {} maxsteps {} maxtime {:.4}",
            v.0, v.1, v.2, v.3, v.4, v.5, v.6
        );
    }
}
