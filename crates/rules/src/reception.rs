//! **The reception rule** of a stepped update (docs/PROTOCOL.md §9.1): which neighbour values
//! agent i hears at tick k.
//!
//! Nothing is heard while i's link is cut (a partition, [`crate::Schedule::cut_at`]). For
//! each in-link j → i of the graph in force, in increasing j:
//! - if j is dead, or its link is cut: skip it;
//! - d = the link's delay in ticks at k ([`control::links::LinkModel::delay_ticks`]); if d > k:
//!   skip (before the start); s = k − d is the stamp wanted; if s precedes j's join stamp (0,
//!   or its rejoin tick): skip;
//! - p = the tick of j's latest publication at or before s ([`crate::Schedule::publication_for`]:
//!   j publishes only when its state changes, at the tick after each of its updates);
//! - if message p is dropped: count one **dropped** and skip;
//! - otherwise use ξ_j[p] — waiting for it if it has not arrived ([`Waiting`]) — with the link's
//!   noise added, and count one **received**.
//!
//! The reference simulator asks its history of published states; a stepped agent asks its
//! mailbox, which may still be waiting for a value; a wall-mode agent asks a view of its
//! mailbox that never waits and answers with the latest publication at or before the one
//! named that has arrived (§9.6). All implement [`Inbox`].

use std::ops::Range;

use control::law::Heard;
use control::links::LinkId;
use scenario::Links;
use topology::Edge;
use wire::AgentId;

use crate::Schedule;

/// What an inbox can say about one sender's value at one stamp.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Lookup<'a> {
    /// The value is there.
    Ready(&'a [f64]),
    /// Not there yet; it will come unless the sender dies.
    Pending,
    /// It will never come.
    Absent,
}

/// The published states a receiver can look up.
pub trait Inbox {
    /// Whether `sender` is known dead.
    fn is_dead(&self, sender: AgentId) -> bool;
    /// The first stamp of `sender`'s current life (0, or its rejoin tick).
    fn join_stamp(&self, sender: AgentId) -> u64;
    /// `sender`'s value at `stamp`.
    fn lookup(&self, sender: AgentId, stamp: u64) -> Lookup<'_>;
}

/// An update that cannot complete yet: it waits for `sender`'s message of tick `stamp`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Waiting {
    /// The sender.
    pub sender: AgentId,
    /// The stamp wanted.
    pub stamp: u64,
}

/// The neighbour values one update heard, with what it counted; reusable from update to
/// update.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Gathered {
    values: Vec<f64>,
    entries: Vec<(AgentId, f64, Range<usize>, u64)>,
    /// Values the update wanted but dropout lost.
    pub dropped: u64,
}

impl Gathered {
    /// Empties it for the next update.
    pub fn clear(&mut self) {
        self.values.clear();
        self.entries.clear();
        self.dropped = 0;
    }

    /// The values heard, in sender order, for [`control::law::Law::update`].
    pub fn heard(&self) -> Vec<Heard<'_>> {
        self.entries
            .iter()
            .map(|(sender, weight, range, _)| Heard {
                sender: *sender,
                weight: *weight,
                value: &self.values[range.clone()],
            })
            .collect()
    }

    /// Each value heard as (sender, the stamp of the publication the rule named): what a
    /// receiver measures a value's age by.
    pub fn stamps(&self) -> impl Iterator<Item = (AgentId, u64)> + '_ {
        self.entries
            .iter()
            .map(|(sender, _, _, stamp)| (*sender, *stamp))
    }

    /// The number of values heard: what the update adds to `received`.
    pub fn received(&self) -> u64 {
        self.entries.len() as u64
    }

    fn push(&mut self, sender: AgentId, weight: f64, stamp: u64, value: &[f64]) -> &mut [f64] {
        let start = self.values.len();
        self.values.extend_from_slice(value);
        self.entries
            .push((sender, weight, start..self.values.len(), stamp));
        &mut self.values[start..]
    }
}

/// What a receiver needs to apply the rule.
#[derive(Debug, Clone, Copy)]
pub struct Receiver<'a> {
    /// The receiving agent.
    pub me: AgentId,
    /// The run's seed.
    pub seed: u64,
    /// The tick length, seconds.
    pub dt: f64,
    /// The link models.
    pub links: &'a Links,
    /// When each sender publishes.
    pub schedule: &'a Schedule,
}

impl Receiver<'_> {
    /// The values of tick `k` from `in_links` (the in-links of the graph in force, in sender
    /// order) into `out`, or the first one still missing. `out` is cleared first.
    ///
    /// ```
    /// use rules::{Gathered, Inbox, Lookup, Receiver};
    /// use wire::AgentId;
    /// struct Everyone;
    /// impl Inbox for Everyone {
    ///     fn is_dead(&self, _: AgentId) -> bool { false }
    ///     fn join_stamp(&self, _: AgentId) -> u64 { 0 }
    ///     fn lookup(&self, _: AgentId, _: u64) -> Lookup<'_> { Lookup::Ready(&[0.5]) }
    /// }
    /// # let text = "name = \"s\"\n[run]\nduration = 1.0\n[consensus]\ninitial = [0.0, 1.0]\n";
    /// let scenario = laws::Scenario::from_toml_str(text, "s.toml").unwrap();
    /// let graph = &scenario.topology.graphs()[0];
    /// let me = AgentId::from_index(0);
    /// let schedule = rules::Schedule::of(&scenario);
    /// let receiver = Receiver { me, seed: 0, dt: 0.01, links: &scenario.links, schedule: &schedule };
    /// let mut got = Gathered::default();
    /// receiver.gather(3, graph.in_neighbours(0), &Everyone, &mut got).unwrap();
    /// assert_eq!(got.heard()[0].value, [0.5]);
    /// ```
    pub fn gather(
        &self,
        k: u64,
        in_links: &[Edge],
        inbox: &impl Inbox,
        out: &mut Gathered,
    ) -> Result<(), Waiting> {
        out.clear();
        // The partition rule: a cut link carries nothing, either way.
        if self.schedule.cut_at(self.me, k) {
            return Ok(());
        }
        for edge in in_links {
            let sender = AgentId::from_index(edge.from);
            if inbox.is_dead(sender) || self.schedule.cut_at(sender, k) {
                continue;
            }
            let link = LinkId {
                from: edge.from,
                to: self.me.index(),
            };
            let model = self.links.model(link);
            let Some(wanted) = k.checked_sub(model.delay_ticks(self.seed, link, k, self.dt)) else {
                continue; // before the start
            };
            let join = inbox.join_stamp(sender);
            let Some(stamp) = self.schedule.publication_for(sender, wanted, join) else {
                continue; // before the sender's current life
            };
            if model.is_dropped(self.seed, link, stamp) {
                out.dropped += 1;
                continue;
            }
            match inbox.lookup(sender, stamp) {
                Lookup::Ready(value) => {
                    let value = out.push(sender, edge.weight, stamp, value);
                    model.add_noise(self.seed, link, k, value);
                }
                Lookup::Pending => return Err(Waiting { sender, stamp }),
                Lookup::Absent => {}
            }
        }
        Ok(())
    }
}

/// The longest delay, in ticks, of any link model of the run — the default and every override,
/// since healing can create links no graph has: how far back an update may reach, and so how
/// much history a replay or a rejoin can need.
pub fn longest_delay_ticks(links: &Links, dt: f64) -> u64 {
    links
        .overrides()
        .iter()
        .map(|(_, m)| m.max_delay_ticks(dt))
        .chain([links.default_model().max_delay_ticks(dt)])
        .max()
        .unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use laws::Scenario;

    /// Values `10·sender + stamp`, with `dead` senders, and `pending` stamps from `pending_from`.
    struct Fake {
        dead: Vec<bool>,
        join: Vec<u64>,
        pending_from: u64,
        buf: Vec<Vec<f64>>,
    }

    impl Inbox for Fake {
        fn is_dead(&self, s: AgentId) -> bool {
            self.dead[s.index()]
        }
        fn join_stamp(&self, s: AgentId) -> u64 {
            self.join[s.index()]
        }
        fn lookup(&self, s: AgentId, stamp: u64) -> Lookup<'_> {
            if stamp >= self.pending_from {
                Lookup::Pending
            } else {
                Lookup::Ready(&self.buf[s.index() * 100 + stamp as usize])
            }
        }
    }

    fn fake(n: usize) -> Fake {
        let buf = (0..n * 100)
            .map(|x| vec![(10 * (x / 100) + x % 100) as f64])
            .collect();
        Fake {
            dead: vec![false; n],
            join: vec![0; n],
            pending_from: u64::MAX,
            buf,
        }
    }

    fn scenario(links: &str) -> Scenario {
        let text = format!(
            "name = \"r\"\n[run]\ndt = 0.1\nduration = 5.0\n[topology]\nkind = \"complete\"\nagents = 4\n[links]\n{links}\n[consensus]\ninitial = [0.0, 1.0, 2.0, 3.0]\n"
        );
        Scenario::from_toml_str(&text, "r.toml").expect("valid")
    }

    #[test]
    fn a_delay_picks_the_older_stamp_and_skips_the_dead_and_the_unborn() {
        let s = scenario("delay = 0.2");
        let me = AgentId::from_index(0);
        let schedule = Schedule::of(&s);
        let r = Receiver {
            me,
            seed: 1,
            dt: 0.1,
            links: &s.links,
            schedule: &schedule,
        };
        let mut inbox = fake(4);
        inbox.dead[2] = true;
        inbox.join[3] = 9;
        let mut got = Gathered::default();
        r.gather(
            10,
            s.topology.graphs()[0].in_neighbours(0),
            &inbox,
            &mut got,
        )
        .expect("all there");
        let heard: Vec<(u32, f64)> = got
            .heard()
            .iter()
            .map(|h| (h.sender.get(), h.value[0]))
            .collect();
        // Agent 2's stamp 8; agent 3 is dead; agent 4's stamp 8 precedes its rejoin at 9.
        assert_eq!(heard, [(2, 18.0)]);
        // Before the start nothing is heard.
        r.gather(1, s.topology.graphs()[0].in_neighbours(0), &inbox, &mut got)
            .expect("nothing to wait for");
        assert_eq!(got.received(), 0);
    }

    #[test]
    fn a_missing_value_is_waited_for_and_a_dropped_one_counted() {
        let s = scenario("dropout = 1.0");
        let schedule = Schedule::of(&s);
        let r = Receiver {
            me: AgentId::from_index(1),
            seed: 3,
            dt: 0.1,
            links: &s.links,
            schedule: &schedule,
        };
        let mut got = Gathered::default();
        r.gather(
            5,
            s.topology.graphs()[0].in_neighbours(1),
            &fake(4),
            &mut got,
        )
        .expect("dropped values are not waited for");
        assert_eq!((got.received(), got.dropped), (0, 3));
        let perfect = scenario("");
        let r = Receiver {
            links: &perfect.links,
            ..r
        };
        let mut inbox = fake(4);
        inbox.pending_from = 5;
        let waiting = r
            .gather(
                5,
                perfect.topology.graphs()[0].in_neighbours(1),
                &inbox,
                &mut got,
            )
            .expect_err("stamp 5 has not arrived");
        assert_eq!(
            waiting,
            Waiting {
                sender: AgentId::from_index(0),
                stamp: 5
            }
        );
    }

    #[test]
    fn the_longest_delay_counts_every_override() {
        let s = scenario("delay = 0.1\n[[links.override]]\nfrom = 1\nto = 2\ndelay = 0.4\n");
        assert_eq!(longest_delay_ticks(&s.links, 0.1), 4);
    }
}
