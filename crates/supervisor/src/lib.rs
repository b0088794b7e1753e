//! The supervisor process: start semaphore, discrete-event pattern sequencer, end of run.
