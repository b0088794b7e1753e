//! `[chaos]` expanded into the fault schedule (scenario's `Chaos::expand`), and the freeze and
//! partition rules of the schedule (`rules::Schedule::frozen_at`, `cut_at`) with the reception
//! rule over a cut link.

use laws::Scenario;
use proptest::prelude::*;
use rules::{Gathered, Inbox, Lookup, Receiver, Schedule};
use scenario::{FaultKind, FaultName};
use wire::AgentId;

/// A ring of `agents` with `chaos` as the body of its `[chaos]` table.
fn text(mode: &str, agents: usize, duration: f64, seed: u64, chaos: &str) -> String {
    let initial: Vec<String> = (0..agents).map(|i| i.to_string()).collect();
    format!(
        "name = \"c\"\n[run]\nmode = \"{mode}\"\ndt = 0.1\nduration = {duration:?}\nseed = {seed}\n\
         [topology]\nkind = \"bidirectional-ring\"\nagents = {agents}\n\
         [consensus]\ninitial = [{}]\n[chaos]\n{chaos}\n",
        initial.join(", ")
    )
}

fn read(text: &str) -> Scenario {
    Scenario::from_toml_str(text, "c.toml").unwrap_or_else(|e| panic!("{e}\n{text}"))
}

/// Per process (agent index, or `agents` for the supervisor), the stretches of simulated time
/// it is down, from the scenario's faults.
fn down(s: &Scenario) -> Vec<(usize, f64, f64)> {
    let n = s.topology.agents();
    let mut out = Vec::new();
    let mut killed: Vec<Option<f64>> = vec![None; n + 1];
    for f in &s.faults {
        let slot = f.kind().agent().map_or(n, |a| a.index());
        match (f.kind(), f.end()) {
            (_, Some((_, end))) => out.push((slot, f.at(), end)),
            (FaultKind::Kill(_) | FaultKind::KillSupervisor, None) => killed[slot] = Some(f.at()),
            (_, None) => out.push((slot, killed[slot].take().expect("a kill first"), f.at())),
        }
    }
    assert!(killed.iter().all(Option::is_none), "every kill restarted");
    out
}

/// The most agents down at any one time.
fn most_down_at_once(stretches: &[(usize, f64, f64)], agents: usize) -> usize {
    stretches
        .iter()
        .map(|&(_, from, _)| {
            stretches
                .iter()
                .filter(|&&(slot, f, u)| slot < agents && f <= from && from <= u)
                .count()
        })
        .max()
        .unwrap_or(0)
}

#[test]
fn the_same_seed_gives_the_same_schedule_and_another_seed_another() {
    let chaos = "kills_per_minute = 2.0\nfreezes_per_minute = 3.0\npartitions_per_minute = 1.0\nsupervisor_kills_per_minute = 0.5";
    let one = read(&text("wall", 5, 300.0, 11, chaos));
    let again = read(&text("wall", 5, 300.0, 11, chaos));
    let other = read(&text("wall", 5, 300.0, 12, chaos));
    assert!(one.faults.len() > 10, "{} faults", one.faults.len());
    assert_eq!(one.faults, again.faults);
    assert_ne!(one.faults, other.faults);
    // The chaos seed, when given, replaces the run's.
    let seeded = read(&text("wall", 5, 300.0, 12, &format!("{chaos}\nseed = 11")));
    assert_eq!(seeded.faults, one.faults);
    let names: Vec<FaultName> = one.faults.iter().map(|f| *f.kind).collect();
    for name in [
        FaultName::Kill,
        FaultName::Restart,
        FaultName::Freeze,
        FaultName::Partition,
        FaultName::KillSupervisor,
        FaultName::RestartSupervisor,
    ] {
        assert!(names.contains(&name), "{name:?} in {names:?}");
    }
}

#[test]
fn the_resolved_scenario_holds_the_faults_and_no_chaos_and_reads_back_the_same() {
    let s = read(&text(
        "stepped",
        4,
        120.0,
        3,
        "kills_per_minute = 3.0\nfreezes_per_minute = 3.0\nfreeze_for = 0.5",
    ));
    let resolved = s.to_resolved_toml();
    assert!(!resolved.contains("[chaos]"), "{resolved}");
    assert!(resolved.contains("kind = \"freeze\""), "{resolved}");
    let back = read(&resolved);
    assert_eq!(back, s);
    assert_eq!(back.to_resolved_toml(), resolved);
    // Stepped: every fault on a tick.
    for f in &s.faults {
        let ticks = f.at() / 0.1;
        assert!((ticks - ticks.round()).abs() < 1e-9, "{} s", f.at());
    }
}

#[test]
fn chaos_keeps_away_from_the_files_own_faults_and_counts_them_as_down() {
    let own = "[[fault]]\nkind = \"kill\"\nagent = 1\nat = 10.0\n[[fault]]\nkind = \"restart\"\nagent = 1\nat = 100.0\n";
    let body = format!("kills_per_minute = 6.0\nfreezes_per_minute = 6.0\nmax_down = 1\n{own}");
    // The file's faults follow [chaos] in this text, as keys of the document.
    let body = body.replace("[[fault]]", "\n[[fault]]");
    let s = read(&text("wall", 5, 200.0, 5, &body));
    let stretches = down(&s);
    assert!(stretches.contains(&(0, 10.0, 100.0)), "{stretches:?}");
    for &(_, from, until) in stretches.iter().filter(|d| d.0 < 5) {
        let inside = from < 100.0 && until > 10.0;
        assert!(
            !inside || (from, until) == (10.0, 100.0),
            "nothing else is down while agent 1 is (max_down = 1): {from}..{until}"
        );
    }
}

#[test]
fn a_chaos_section_that_cannot_be_is_refused_with_its_place() {
    let cases = [
        ("max_down = 4", "would let chaos take down all 4 agents"),
        ("until = 500.0", "is outside the run"),
        (
            "from = 50.0\nuntil = 40.0",
            "the window of [chaos] is empty",
        ),
        ("agents = [5]", "is not an agent"),
        ("agents = []", "leaves chaos nobody to hit"),
        ("kills_per_minute = 1e9", "MAX_CHAOS_FAULTS"),
        ("freezes_per_minute = -1", "is negative"),
        ("kils_per_minute = 1", "kils_per_minute"),
    ];
    for (body, wanted) in cases {
        let e = Scenario::from_toml_str(&text("wall", 4, 100.0, 1, body), "c.toml")
            .expect_err(body)
            .to_string();
        assert!(e.contains(wanted), "{body}: {e}");
        assert!(e.starts_with("c.toml:"), "{body}: {e}");
    }
}

#[test]
fn a_fault_during_a_freeze_or_a_stretch_past_the_end_is_refused() {
    let base = text("wall", 3, 10.0, 1, "");
    let with = |faults: &str| format!("{base}\n{faults}");
    let cases = [
        (
            "[[fault]]\nkind = \"freeze\"\nagent = 2\nat = 1.0\nfor = 2.0\n[[fault]]\nkind = \"kill\"\nagent = 2\nat = 2.0\n",
            "during its freeze from 1 s to 3 s",
        ),
        (
            "[[fault]]\nkind = \"partition\"\nagent = 2\nat = 9.0\nfor = 2.0\n",
            "ends at 11 s, after the run's end",
        ),
        (
            "[[fault]]\nkind = \"freeze\"\nagent = 2\nat = 1.0\n",
            "needs `for = seconds`",
        ),
        (
            "[[fault]]\nkind = \"kill\"\nagent = 2\nat = 1.0\nfor = 1.0\n",
            "takes no `for`",
        ),
    ];
    for (faults, wanted) in cases {
        let e = Scenario::from_toml_str(&with(faults), "c.toml")
            .expect_err(faults)
            .to_string();
        assert!(e.contains(wanted), "{faults}: {e}");
    }
    // One after the other is fine.
    read(&with(
        "[[fault]]\nkind = \"freeze\"\nagent = 2\nat = 1.0\nfor = 2.0\n[[fault]]\nkind = \"kill\"\nagent = 2\nat = 3.0\n",
    ));
}

#[test]
fn a_wall_freeze_and_partition_are_stretches_of_ticks_a_stepped_one_is_none() {
    let faults = "[[fault]]\nkind = \"freeze\"\nagent = 2\nat = 1.0\nfor = 0.5\n[[fault]]\nkind = \"partition\"\nagent = 3\nat = 2.0\nfor = 0.3\n";
    let scenario = |mode: &str| read(&format!("{}\n{faults}", text(mode, 3, 10.0, 1, "")));
    let wall = Schedule::of(&scenario("wall"));
    let (two, three) = (AgentId::from_index(1), AgentId::from_index(2));
    let ticks = |f: &dyn Fn(u64) -> bool| (0..100).filter(|&k| f(k)).collect::<Vec<u64>>();
    assert_eq!(
        ticks(&|k| wall.frozen_at(two, k)),
        (10..15).collect::<Vec<_>>()
    );
    assert_eq!(
        ticks(&|k| wall.cut_at(three, k)),
        (20..23).collect::<Vec<_>>()
    );
    assert!(ticks(&|k| wall.frozen_at(three, k) || wall.cut_at(two, k)).is_empty());
    let ends: Vec<(u64, FaultKind)> = wall.faults().iter().map(|f| (f.tick, f.kind)).collect();
    assert_eq!(
        ends,
        [
            (10, FaultKind::Freeze(two)),
            (15, FaultKind::Thaw(two)),
            (20, FaultKind::Partition(three)),
            (23, FaultKind::Heal(three)),
        ]
    );
    let stepped = Schedule::of(&scenario("stepped"));
    assert!(ticks(&|k| stepped.frozen_at(two, k) || stepped.cut_at(three, k)).is_empty());
    assert_eq!(
        stepped.fault_groups(),
        [
            (10, vec![FaultKind::Freeze(two), FaultKind::Thaw(two)]),
            (
                20,
                vec![FaultKind::Partition(three), FaultKind::Heal(three)]
            ),
        ]
    );
}

/// Every sender alive, every value 1.
struct Everyone;

impl Inbox for Everyone {
    fn is_dead(&self, _: AgentId) -> bool {
        false
    }
    fn join_stamp(&self, _: AgentId) -> u64 {
        0
    }
    fn lookup(&self, _: AgentId, _: u64) -> Lookup<'_> {
        Lookup::Ready(&[1.0])
    }
}

#[test]
fn a_cut_link_carries_nothing_either_way() {
    let s = read(&format!(
        "{}\n[[fault]]\nkind = \"partition\"\nagent = 2\nat = 1.0\nfor = 1.0\n",
        text("wall", 3, 10.0, 1, "")
    ));
    let schedule = Schedule::of(&s);
    let graph = &s.topology.graphs()[0];
    let heard = |me: usize, k: u64| {
        let receiver = Receiver {
            me: AgentId::from_index(me),
            seed: 1,
            dt: 0.1,
            links: &s.links,
            schedule: &schedule,
        };
        let mut got = Gathered::default();
        receiver
            .gather(k, graph.in_neighbours(me), &Everyone, &mut got)
            .expect("nothing to wait for");
        got.heard()
            .iter()
            .map(|h| h.sender.get())
            .collect::<Vec<u32>>()
    };
    assert_eq!(heard(0, 5), [2, 3]);
    assert_eq!(heard(0, 15), [3], "agent 2 is cut off at tick 15");
    assert!(
        heard(1, 15).is_empty(),
        "agent 2 hears nobody while cut off"
    );
    assert_eq!(heard(1, 20), [1, 3], "healed at tick 20");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Never more than `max_down` agents down at once, every fault and its end inside the window
    /// and the run, every fault on an agent chaos may hit.
    #[test]
    fn chaos_keeps_its_bounds(
        seed in 0u64..1_000_000,
        agents in 3usize..9,
        max_down in 1usize..3,
        kills in 0.0f64..12.0,
        freezes in 0.0f64..12.0,
        partitions in 0.0f64..12.0,
        from in 0.0f64..30.0,
        span in 10.0f64..150.0,
        lasts in 0.1f64..8.0,
    ) {
        let max_down = max_down.min(agents - 1);
        let until = from + span;
        let body = format!(
            "kills_per_minute = {kills}\nfreezes_per_minute = {freezes}\npartitions_per_minute = {partitions}\n\
             restart_after = {lasts}\nfreeze_for = {lasts}\npartition_for = {lasts}\n\
             max_down = {max_down}\nfrom = {from}\nuntil = {until}\nagents = [2, 3]"
        );
        let s = read(&text("wall", agents, 200.0, seed, &body));
        let stretches = down(&s);
        prop_assert!(most_down_at_once(&stretches, agents) <= max_down, "{stretches:?}");
        for &(slot, f, u) in &stretches {
            prop_assert!(from - 0.05 <= f && f < u && u <= until + 1e-9, "{f}..{u} in {from}..{until}");
            prop_assert!(slot == 1 || slot == 2, "agent {} is not in agents = [2, 3]", slot + 1);
        }
    }
}

#[test]
fn the_rates_are_kept_on_average() {
    // Short stretches on many agents: hardly a candidate is dropped, so the counts are Poisson.
    let (runs, window_s) = (60, 600.0);
    let mut counts = [0usize; 3];
    for seed in 0..runs {
        let body = "kills_per_minute = 2.0\nfreezes_per_minute = 1.0\npartitions_per_minute = 3.0\n\
                    restart_after = 0.2\nfreeze_for = 0.2\npartition_for = 0.2\nmax_down = 19";
        let s = read(&text("wall", 20, window_s, seed, body));
        for f in &s.faults {
            match *f.kind {
                FaultName::Kill => counts[0] += 1,
                FaultName::Freeze => counts[1] += 1,
                FaultName::Partition => counts[2] += 1,
                _ => {}
            }
        }
    }
    for (count, per_minute) in counts.into_iter().zip([2.0, 1.0, 3.0]) {
        let expected = per_minute * window_s / 60.0;
        let mean = count as f64 / runs as f64;
        // Poisson: the mean of 60 runs has a standard deviation of sqrt(expected / 60).
        let sd = (expected / runs as f64).sqrt();
        assert!(
            (mean - expected).abs() < 4.0 * sd + 0.5,
            "{per_minute}/min over {window_s} s: {mean} faults per run on average, {expected} expected"
        );
    }
}
