//! The key numbers of the nine-spacecraft runs beside the dissertation's statements, printed for
//! a report: `cargo test -p reference --test spacecraft_report -- --ignored --nocapture`.
//! (Not a check: the claims are asserted in `spacecraft_cases.rs`.)

use crate::spacecraft_support::*;

#[test]
#[ignore]
fn print_the_key_numbers_of_every_spacecraft_scenario() {
    for file in [
        "spacecraft-nine-case1.toml",
        "spacecraft-nine-case2.toml",
        "spacecraft-nine-case3.toml",
        "spacecraft-nine-case4.toml",
        "spacecraft-nine.toml",
    ] {
        let started = std::time::Instant::now();
        let r = run_file(file);
        let wall = started.elapsed().as_secs_f64();
        let dt = r.scenario.run.dt();
        let done: Vec<String> = r
            .outcome
            .patterns
            .iter()
            .map(|p| {
                let end = p
                    .complete_tick
                    .map_or("-".into(), |t| format!("{:.1}", t as f64 * dt));
                format!("{} [{:.1}, {end}] s", p.index + 1, p.start_tick as f64 * dt)
            })
            .collect();
        println!("{file} ({wall:.2} s wall): patterns {}", done.join(", "));
        let c = coordination(&r);
        println!(
            "  Fig 4.6 coordination error: max {:.3e}, final {:.1e}",
            max_of(c.iter().map(|x| x.1)),
            c.last().unwrap().1
        );
        for a in [0, 3, 6] {
            let t = tracking(&r, a);
            let pos: Vec<(f64, f64)> = t.iter().map(|x| (x.0, x.1)).collect();
            let att: Vec<(f64, f64)> = t.iter().map(|x| (x.0, x.2)).collect();
            println!(
                "  Fig 4.7 #{}: |r-r^d| max {:.2} m, integral {:.0} m s; |q-q^d| max {:.4}, integral {:.2} s",
                a + 1,
                max_of(pos.iter().map(|x| x.1)),
                integral(&pos),
                max_of(att.iter().map(|x| x.1)),
                integral(&att)
            );
        }
        let rel = relative(&r);
        let names = [
            "|r1-r2|-|r1-r6|",
            "|r3-r7|-|r5-r9|",
            "|q1-q4|",
            "|q4-q7|",
            "|q7-q1|",
        ];
        let parts: Vec<String> = (0..5)
            .map(|k| {
                let s: Vec<(f64, f64)> = rel.iter().map(|x| (x.0, x.1[k])).collect();
                format!(
                    "{} max {:.3} int {:.1}",
                    names[k],
                    max_of(s.iter().map(|x| x.1)),
                    integral(&s)
                )
            })
            .collect();
        println!("  Fig 4.8: {}", parts.join("; "));
        let u = controls(&r, 0);
        let at_limit = u
            .windows(2)
            .filter(|w| w[0].1[5].abs() >= 0.0006 * (1.0 - 1e-12))
            .map(|w| w[1].0 - w[0].0)
            .sum::<f64>();
        println!(
            "  Fig 4.9 #1: max |f| {:.2} N, max |tau_z| {:.2e} N m, |tau_z| >= 0.0006 for {at_limit:.0} s, final |f| {:.1e}, |tau| {:.1e}",
            max_of(u.iter().flat_map(|x| x.1[..3].iter().map(|v| v.abs()))),
            max_of(u.iter().map(|x| x.1[5].abs())),
            max_of(u.last().unwrap().1[..3].iter().map(|v| v.abs())),
            max_of(u.last().unwrap().1[3..].iter().map(|v| v.abs()))
        );
    }
}
