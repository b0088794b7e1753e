//! The vehicle process runtime: transport, mailbox, link impairments, clock and loop.
