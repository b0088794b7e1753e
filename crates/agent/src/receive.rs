//! The stepped-mode reception rule (docs/PROTOCOL.md §9.1), shared by every law: for each
//! in-link in sender order, the link's pure delay and dropout decisions, then the value from the
//! mailbox with the link's noise.

use control::links::{LinkId, Reception};
use scenario::Links;

use crate::graph_view::GraphView;
use crate::law::Waiting;
use crate::mailbox::{Lookup, Mailbox};

/// The neighbour values one update uses, with what it counted.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Received {
    /// `(weight, ξ_j as received)`, in sender order.
    pub values: Vec<(f64, Vec<f64>)>,
    /// The sender (0-based) of each of `values`.
    pub senders: Vec<usize>,
    /// Values lost to dropout.
    pub dropped: u64,
}

/// What a receiver needs to apply the rule.
#[derive(Debug, Clone, Copy)]
pub struct Receiver<'a> {
    /// The receiving agent, 0-based.
    pub me: usize,
    /// The run's seed.
    pub seed: u64,
    /// The tick length, seconds.
    pub dt: f64,
    /// The link models.
    pub links: &'a Links,
}

impl Receiver<'_> {
    /// The values of tick `k` from this agent's in-links on `view`'s graph of tick `k`, healed
    /// around the agents the mailbox knows to be dead.
    pub fn gather_live(
        &self,
        k: u64,
        view: &mut GraphView,
        mailbox: &Mailbox,
    ) -> Result<Received, Waiting> {
        let dead: Vec<bool> = (0..view.agents()).map(|j| mailbox.is_dead(j)).collect();
        let links = view.in_links(k, &dead);
        self.gather(k, &links, mailbox)
    }

    /// The values of `in_links` at tick `k`, or the first one still missing.
    pub fn gather(
        &self,
        k: u64,
        in_links: &[(usize, f64)],
        mailbox: &Mailbox,
    ) -> Result<Received, Waiting> {
        let mut out = Received::default();
        for &(j, weight) in in_links {
            if mailbox.is_dead(j) {
                continue;
            }
            let link = LinkId {
                from: j,
                to: self.me,
            };
            let model = self.links.model(link);
            match model.reception(self.seed, link, k, self.dt) {
                Reception::Use { stamp } if stamp >= mailbox.join_stamp(j) => {
                    match mailbox.lookup(j, stamp) {
                        Lookup::Ready(xi) => {
                            let mut value = xi.to_vec();
                            model.add_noise(self.seed, link, k, &mut value);
                            out.values.push((weight, value));
                            out.senders.push(j);
                        }
                        Lookup::Pending => return Err(Waiting { sender: j, stamp }),
                        Lookup::Absent => {}
                    }
                }
                Reception::Dropped { stamp } if stamp >= mailbox.join_stamp(j) => out.dropped += 1,
                _ => {}
            }
        }
        Ok(out)
    }
}
