//! Flotilla transport: publish/subscribe, liveliness and queries over Zenoh or in memory.
