//! The inbound mailbox: the coordination-vector instances received from in-neighbours.
//!
//! Stepped mode asks for one exact stamp per neighbour per update (the stamp the link's delay
//! names); wall mode asks for the newest value whose holding time has passed. The mailbox
//! stores what arrived, per sender and stamp, and answers both. Liveness and rejoin stamps are
//! tracked here too, because "is this value coming?" depends on them: a dead sender's missing
//! stamps never come, and a rejoined sender's stamps before its rejoin tick do not exist.

use std::collections::BTreeMap;

/// What the mailbox can say about one (sender, stamp).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Lookup<'a> {
    /// The value arrived.
    Ready(&'a [f64]),
    /// Not yet arrived; it will come unless the sender dies.
    Pending,
    /// It will never come: the sender is dead, or the stamp precedes the sender's rejoin.
    Absent,
}

#[derive(Debug, Default, Clone)]
struct Inbox {
    by_stamp: BTreeMap<u64, Vec<f64>>,
    /// Wall mode: (release time in wall seconds, stamp) of arrived, not-dropped values.
    arrivals: Vec<(f64, u64)>,
    dead: bool,
    join_stamp: u64,
}

/// Received neighbour values of one agent, indexed by sender (0-based).
#[derive(Debug, Clone)]
pub struct Mailbox {
    inboxes: Vec<Inbox>,
}

impl Mailbox {
    /// An empty mailbox for a run of `agents` agents, everyone alive and starting at stamp 0.
    pub fn new(agents: usize) -> Self {
        Self {
            inboxes: vec![Inbox::default(); agents],
        }
    }

    /// Stores `xi` from `sender` at `stamp` (a duplicate replaces the earlier copy: the same
    /// value arrives through a subscription and a history query).
    pub fn insert(&mut self, sender: usize, stamp: u64, xi: Vec<f64>) {
        if let Some(inbox) = self.inboxes.get_mut(sender) {
            inbox.by_stamp.insert(stamp, xi);
        }
    }

    /// Stores a wall-mode arrival that becomes visible at `release_wall_secs`.
    pub fn insert_held(&mut self, sender: usize, stamp: u64, xi: Vec<f64>, release_wall_secs: f64) {
        if let Some(inbox) = self.inboxes.get_mut(sender) {
            inbox.by_stamp.insert(stamp, xi);
            inbox.arrivals.push((release_wall_secs, stamp));
        }
    }

    /// The stepped-mode question: the value of `sender` at `stamp`.
    pub fn lookup(&self, sender: usize, stamp: u64) -> Lookup<'_> {
        let Some(inbox) = self.inboxes.get(sender) else {
            return Lookup::Absent;
        };
        if stamp < inbox.join_stamp {
            return Lookup::Absent;
        }
        match inbox.by_stamp.get(&stamp) {
            Some(xi) => Lookup::Ready(xi),
            None if inbox.dead => Lookup::Absent,
            None => Lookup::Pending,
        }
    }

    /// The wall-mode question: `sender`'s newest value (highest stamp) released by `now`, with
    /// its stamp.
    pub fn latest_released(&self, sender: usize, now_wall_secs: f64) -> Option<(u64, &[f64])> {
        let inbox = self.inboxes.get(sender)?;
        if inbox.dead {
            return None;
        }
        let stamp = inbox
            .arrivals
            .iter()
            .filter(|(release, s)| *release <= now_wall_secs && *s >= inbox.join_stamp)
            .map(|(_, s)| *s)
            .max()?;
        inbox.by_stamp.get(&stamp).map(|xi| (stamp, xi.as_slice()))
    }

    /// Marks `sender` dead: its missing stamps will never come.
    pub fn mark_dead(&mut self, sender: usize) {
        if let Some(inbox) = self.inboxes.get_mut(sender) {
            inbox.dead = true;
        }
    }

    /// Marks `sender` alive again from `join_stamp` on; what it sent before is forgotten.
    pub fn rejoin(&mut self, sender: usize, join_stamp: u64) {
        if let Some(inbox) = self.inboxes.get_mut(sender) {
            inbox.dead = false;
            inbox.join_stamp = join_stamp;
            inbox.by_stamp.retain(|s, _| *s >= join_stamp);
            inbox.arrivals.retain(|(_, s)| *s >= join_stamp);
        }
    }

    /// Whether `sender` is known dead.
    pub fn is_dead(&self, sender: usize) -> bool {
        self.inboxes.get(sender).is_some_and(|i| i.dead)
    }

    /// The first stamp of `sender`'s current life.
    pub fn join_stamp(&self, sender: usize) -> u64 {
        self.inboxes.get(sender).map_or(0, |i| i.join_stamp)
    }

    /// The newest stamp received from `sender`.
    pub fn newest_stamp(&self, sender: usize) -> Option<u64> {
        self.inboxes
            .get(sender)?
            .by_stamp
            .keys()
            .next_back()
            .copied()
    }

    /// Forgets every value older than `oldest_needed` (stepped mode) — stamps that no future
    /// update can ask for. In wall mode it keeps each sender's newest released value.
    pub fn prune_before(&mut self, oldest_needed: u64) {
        for inbox in &mut self.inboxes {
            let keep_from = match inbox.by_stamp.keys().next_back() {
                Some(&newest) => oldest_needed.min(newest),
                None => continue,
            };
            inbox.by_stamp = inbox.by_stamp.split_off(&keep_from);
            inbox.arrivals.retain(|(_, s)| *s >= keep_from);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dead_senders_missing_stamps_are_absent_but_arrived_ones_stay() {
        let mut m = Mailbox::new(3);
        m.insert(1, 4, vec![1.0]);
        assert_eq!(m.lookup(1, 5), Lookup::Pending);
        m.mark_dead(1);
        assert_eq!(m.lookup(1, 4), Lookup::Ready(&[1.0]));
        assert_eq!(m.lookup(1, 5), Lookup::Absent);
    }

    #[test]
    fn a_rejoined_sender_has_no_stamps_before_its_rejoin() {
        let mut m = Mailbox::new(2);
        m.insert(0, 3, vec![1.0]);
        m.mark_dead(0);
        m.rejoin(0, 10);
        assert_eq!(m.lookup(0, 3), Lookup::Absent);
        assert_eq!(m.lookup(0, 10), Lookup::Pending);
        m.insert(0, 10, vec![2.0]);
        assert_eq!(m.lookup(0, 10), Lookup::Ready(&[2.0]));
    }

    #[test]
    fn wall_mode_sees_the_newest_released_value() {
        let mut m = Mailbox::new(2);
        m.insert_held(0, 1, vec![1.0], 0.5);
        m.insert_held(0, 2, vec![2.0], 2.0);
        assert_eq!(m.latest_released(0, 0.1), None);
        assert_eq!(m.latest_released(0, 1.0), Some((1, &[1.0][..])));
        assert_eq!(m.latest_released(0, 3.0), Some((2, &[2.0][..])));
    }

    #[test]
    fn pruning_keeps_what_future_updates_may_ask_for() {
        let mut m = Mailbox::new(1);
        for s in 0..10 {
            m.insert(0, s, vec![s as f64]);
        }
        m.prune_before(7);
        assert_eq!(m.lookup(0, 6), Lookup::Pending);
        assert_eq!(m.lookup(0, 7), Lookup::Ready(&[7.0]));
    }
}
