//! Pure control laws and vehicle models of Ren (2004): consensus, virtual structure, spacecraft, trackers.
