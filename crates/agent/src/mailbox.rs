//! The inbound mailbox: the coordination-vector instances received from in-neighbours.
//!
//! The reception rule (`rules::Receiver`) asks for one publication per neighbour per update.
//! Stepped mode waits for it ([`Mailbox`] answers `Pending` until it arrives); wall mode never
//! waits and takes the latest publication at or before it that has arrived ([`Latest`]). The
//! mailbox stores what arrived, per sender and stamp, with the sender's `sent_us`. Liveness and rejoin stamps are
//! tracked here too, because "is this value coming?" depends on them: a dead sender's missing
//! stamps never come, and a rejoined sender's stamps before its rejoin tick do not exist.

use std::collections::BTreeMap;

use rules::Lookup;
use wire::AgentId;

/// One arrived publication.
#[derive(Debug, Clone, PartialEq)]
struct Arrived {
    xi: Vec<f64>,
    /// When the sender sent it, microseconds after the run's origin.
    sent_us: u64,
}

#[derive(Debug, Default, Clone)]
struct SenderInbox {
    by_stamp: BTreeMap<u64, Arrived>,
    dead: bool,
    join_stamp: u64,
}

/// Received neighbour values of one agent, by sender.
#[derive(Debug, Clone)]
pub struct Mailbox {
    inboxes: Vec<SenderInbox>,
}

impl Mailbox {
    /// An empty mailbox for a run of `agents` agents, everyone alive and starting at stamp 0.
    pub fn new(agents: usize) -> Self {
        Self {
            inboxes: vec![SenderInbox::default(); agents],
        }
    }

    /// Stores `xi` from `sender` at `stamp` (a duplicate replaces the earlier copy: the same
    /// value arrives through a subscription and a history query).
    pub fn insert(&mut self, sender: AgentId, stamp: u64, xi: Vec<f64>, sent_us: u64) {
        if let Some(inbox) = self.inboxes.get_mut(sender.index())
            && stamp >= inbox.join_stamp
        {
            inbox.by_stamp.insert(stamp, Arrived { xi, sent_us });
        }
    }

    /// The stepped-mode question: the value of `sender` at `stamp`.
    pub fn lookup(&self, sender: AgentId, stamp: u64) -> Lookup<'_> {
        let Some(inbox) = self.inboxes.get(sender.index()) else {
            return Lookup::Absent;
        };
        if stamp < inbox.join_stamp {
            return Lookup::Absent;
        }
        match inbox.by_stamp.get(&stamp) {
            Some(arrived) => Lookup::Ready(&arrived.xi),
            None if inbox.dead => Lookup::Absent,
            None => Lookup::Pending,
        }
    }

    /// `sender`'s latest arrived publication at or before `stamp` in its current life.
    fn latest_up_to(&self, sender: AgentId, stamp: u64) -> Option<&Arrived> {
        let inbox = self.inboxes.get(sender.index())?;
        let (_, arrived) = inbox.by_stamp.range(inbox.join_stamp..=stamp).next_back()?;
        Some(arrived)
    }

    /// When `sender` sent its latest publication at or before `stamp` that has arrived — the
    /// one an update used — in microseconds after the run's origin.
    pub fn sent_us(&self, sender: AgentId, stamp: u64) -> Option<u64> {
        self.latest_up_to(sender, stamp).map(|a| a.sent_us)
    }

    /// `sender`'s newest arrived value, whatever its stamp.
    pub fn newest(&self, sender: AgentId) -> Option<&[f64]> {
        let inbox = self.inboxes.get(sender.index())?;
        inbox.by_stamp.values().next_back().map(|a| a.xi.as_slice())
    }

    /// Marks `sender` dead: its missing stamps will never come.
    pub fn mark_dead(&mut self, sender: AgentId) {
        if let Some(inbox) = self.inboxes.get_mut(sender.index()) {
            inbox.dead = true;
        }
    }

    /// Marks `sender` alive again from `join_stamp` on; what it sent before is forgotten.
    pub fn rejoin(&mut self, sender: AgentId, join_stamp: u64) {
        if let Some(inbox) = self.inboxes.get_mut(sender.index()) {
            inbox.dead = false;
            inbox.join_stamp = join_stamp;
            inbox.by_stamp.retain(|s, _| *s >= join_stamp);
        }
    }

    /// Whether `sender` is known dead.
    pub fn is_dead(&self, sender: AgentId) -> bool {
        self.inboxes.get(sender.index()).is_some_and(|i| i.dead)
    }

    /// Who is known dead, per agent.
    pub fn dead(&self) -> Vec<bool> {
        self.inboxes.iter().map(|i| i.dead).collect()
    }

    /// The first stamp of `sender`'s current life.
    pub fn join_stamp(&self, sender: AgentId) -> u64 {
        self.inboxes.get(sender.index()).map_or(0, |i| i.join_stamp)
    }

    /// The newest stamp received from `sender`.
    pub fn newest_stamp(&self, sender: AgentId) -> Option<u64> {
        self.inboxes
            .get(sender.index())?
            .by_stamp
            .keys()
            .next_back()
            .copied()
    }

    /// Forgets what no future update can ask for when it wants stamps from `oldest_needed` on:
    /// every value older than the latest one at or before `oldest_needed` (a sender publishes
    /// only when its state changes, so that one may still be in force).
    pub fn prune_before(&mut self, oldest_needed: u64) {
        for inbox in &mut self.inboxes {
            let keep_from = match inbox.by_stamp.range(..=oldest_needed).next_back() {
                Some((&latest, _)) => latest,
                None => continue,
            };
            inbox.by_stamp = inbox.by_stamp.split_off(&keep_from);
        }
    }
}

impl rules::Inbox for Mailbox {
    fn is_dead(&self, sender: AgentId) -> bool {
        Mailbox::is_dead(self, sender)
    }

    fn join_stamp(&self, sender: AgentId) -> u64 {
        Mailbox::join_stamp(self, sender)
    }

    fn lookup(&self, sender: AgentId, stamp: u64) -> Lookup<'_> {
        Mailbox::lookup(self, sender, stamp)
    }
}

/// The wall-mode view of a mailbox (docs/PROTOCOL.md §9.6): it never waits; the publication
/// asked for, or the latest one before it that has arrived, or nothing.
pub struct Latest<'a>(pub &'a Mailbox);

impl rules::Inbox for Latest<'_> {
    fn is_dead(&self, sender: AgentId) -> bool {
        self.0.is_dead(sender)
    }

    fn join_stamp(&self, sender: AgentId) -> u64 {
        self.0.join_stamp(sender)
    }

    fn lookup(&self, sender: AgentId, stamp: u64) -> Lookup<'_> {
        if self.0.is_dead(sender) {
            return Lookup::Absent;
        }
        match self.0.latest_up_to(sender, stamp) {
            Some(arrived) => Lookup::Ready(&arrived.xi),
            None => Lookup::Absent,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn id(index: usize) -> AgentId {
        AgentId::from_index(index)
    }

    #[test]
    fn a_dead_senders_missing_stamps_are_absent_but_arrived_ones_stay() {
        let mut m = Mailbox::new(3);
        m.insert(id(1), 4, vec![1.0], 0);
        assert_eq!(m.lookup(id(1), 5), Lookup::Pending);
        m.mark_dead(id(1));
        assert_eq!(m.lookup(id(1), 4), Lookup::Ready(&[1.0]));
        assert_eq!(m.lookup(id(1), 5), Lookup::Absent);
    }

    #[test]
    fn a_rejoined_sender_has_no_stamps_before_its_rejoin() {
        let mut m = Mailbox::new(2);
        m.insert(id(0), 3, vec![1.0], 0);
        m.mark_dead(id(0));
        m.rejoin(id(0), 10);
        assert_eq!(m.lookup(id(0), 3), Lookup::Absent);
        assert_eq!(m.lookup(id(0), 10), Lookup::Pending);
        m.insert(id(0), 10, vec![2.0], 0);
        assert_eq!(m.lookup(id(0), 10), Lookup::Ready(&[2.0]));
    }

    #[test]
    fn wall_mode_takes_the_latest_arrived_at_or_before_the_stamp_and_never_waits() {
        use rules::Inbox;
        let mut m = Mailbox::new(2);
        m.insert(id(0), 3, vec![3.0], 30);
        m.insert(id(0), 6, vec![6.0], 60);
        let latest = Latest(&m);
        assert_eq!(latest.lookup(id(0), 2), Lookup::Absent);
        assert_eq!(latest.lookup(id(0), 5), Lookup::Ready(&[3.0]));
        assert_eq!(latest.lookup(id(0), 9), Lookup::Ready(&[6.0]));
        assert_eq!(m.sent_us(id(0), 5), Some(30));
        m.rejoin(id(0), 5);
        assert_eq!(
            Latest(&m).lookup(id(0), 5),
            Lookup::Absent,
            "before its new life"
        );
    }

    #[test]
    fn pruning_keeps_what_future_updates_may_ask_for() {
        let mut m = Mailbox::new(1);
        for s in 0..10 {
            m.insert(id(0), s, vec![s as f64], 0);
        }
        m.prune_before(7);
        assert_eq!(m.lookup(id(0), 6), Lookup::Pending);
        assert_eq!(m.lookup(id(0), 7), Lookup::Ready(&[7.0]));
        // Publications at 0, 3, 6: wanting stamps from 5 on keeps 3, still in force at 5.
        let mut sparse = Mailbox::new(1);
        for s in [0, 3, 6] {
            sparse.insert(id(0), s, vec![s as f64], 0);
        }
        sparse.prune_before(5);
        assert_eq!(sparse.lookup(id(0), 0), Lookup::Pending);
        assert_eq!(sparse.lookup(id(0), 3), Lookup::Ready(&[3.0]));
    }
}
