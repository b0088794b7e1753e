//! Standard output for the commands. Writing to a closed pipe (`flotilla topology S | head -3`)
//! ends the command quietly ([`Failure::Closed`]) instead of panicking as `println!` does.

use std::fmt;
use std::io::{ErrorKind, Write};

use anyhow::Context;

use crate::exit::Failure;

/// Writes `args` to standard output at once.
pub fn write(args: fmt::Arguments<'_>) -> Result<(), Failure> {
    let mut out = std::io::stdout().lock();
    match out.write_fmt(args).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == ErrorKind::BrokenPipe => Err(Failure::Closed),
        Err(e) => Err(e)
            .context("cannot write to standard output")
            .map_err(Failure::Runtime),
    }
}

/// `println!` that returns [`Failure::Closed`] when standard output is a closed pipe.
macro_rules! say {
    ($($arg:tt)*) => {
        $crate::out::write(format_args!("{}\n", format_args!($($arg)*)))
    };
}

pub(crate) use say;
