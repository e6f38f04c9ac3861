//! `rrs`: Rational Reward Shaping of a reward stream, and its statistics, from the command line.
//!
//! * `rrs shape [OPTIONS] [FILE]`: one reward per line (stdin without FILE); for each reward in
//!   order, observe it, then shape it; print `step,reward,shaped,alpha` per line.
//! * `rrs stats [FILE]`: count, mean, population std, min and max of the rewards.
//!
//! Both stream their input. A line that is not a finite number stops the run with an error that
//! names the line, after everything before it was written. The commands are
//! [`rrs_std::cli`]'s; this file connects them to files and stdio.

use std::io::{self, BufWriter};
use std::process::ExitCode;

use clap::Parser;
use rrs_std::cli::{self, Cli, Command};

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Shape(args) => cli::open_input(args.file.as_ref()).and_then(|mut input| {
            let mut out = BufWriter::with_capacity(1 << 16, io::stdout().lock());
            cli::shape(args, &mut input, &mut out)
        }),
        Command::Stats(args) => cli::open_input(args.file.as_ref())
            .and_then(|mut input| cli::stats(&mut input, &mut io::stdout().lock())),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // A closed pipe (`rrs shape big.txt | head`) is not an error worth a message.
            if e.downcast_ref::<io::Error>()
                .is_some_and(|io| io.kind() == io::ErrorKind::BrokenPipe)
            {
                return ExitCode::SUCCESS;
            }
            eprintln!("rrs: {e:#}");
            ExitCode::FAILURE
        }
    }
}
