//! Flotilla's messages, their one codec and the key expressions.
