//! The centralized reference simulator: the same laws for all agents in one loop.
