//! `ocrtol`: parses the command line, dispatches to one command of [`ocrtol::app`], and turns
//! its error into the exit code (in one place, [`AppError::exit_code`]).

use clap::{CommandFactory, Parser};

use ocrtol::app::{self, AppError};
use ocrtol::cli::{Cli, Command};

fn run(cli: Cli) -> Result<(), AppError> {
    let quiet = cli.quiet;
    match cli.command {
        Command::Check { study } => app::check::command(&study, quiet),
        Command::Completions { shell } => {
            clap_complete::generate(shell, &mut Cli::command(), "ocrtol", &mut std::io::stdout());
            Ok(())
        }
        Command::Simulate(a) => app::simulate::command(&a, quiet),
        Command::Tolerance(a) => app::tolerance::command(&a, quiet),
        Command::Spans(a) => app::spans::command(&a, quiet),
        Command::Montecarlo(a) => app::montecarlo::command(&a, quiet),
        Command::Asbuilt(a) => app::asbuilt::command(&a, quiet),
        Command::ErrorsFit(a) => app::errors_fit::command(&a, quiet),
        Command::Report { dir, open } => app::report::command(&dir, open, quiet),
    }
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    // Ctrl-C / SIGTERM: say what is kept, release the folder's lock, exit 130
    app::interrupt::install();
    let path = cli.command.study().map(std::path::Path::to_path_buf);
    let result = run(cli).map_err(|e| match &path {
        Some(p) => e.in_file(p),
        None => e,
    });
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::from(e.exit_code() as u8)
        }
    }
}
