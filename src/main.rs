use clap::Parser;

use ocrtol::app::{self, AppError};
use ocrtol::cli::{Cli, Command};

fn run(cli: Cli) -> Result<(), AppError> {
    match cli.command {
        Command::Simulate {
            study,
            offsets_mm,
            out,
            json,
        } => {
            let s = app::load_study(&study)?;
            let offsets = offsets_mm
                .as_deref()
                .map(app::read_offsets_mm)
                .transpose()?;
            let r = app::simulate(&s, offsets, out.as_deref())?;
            if json {
                println!("{}", serde_json::to_string(&r).expect("report serialises"));
            } else {
                print!("{}", app::indicator_table(&r));
                if let Some(d) = out {
                    println!("wrote {}", d.display());
                }
            }
            Ok(())
        }
        Command::Montecarlo { .. } => Err(AppError::Failed("montecarlo: not built yet".into())),
    }
}

fn main() {
    let cli = Cli::parse();
    if let Err(e) = run(cli) {
        eprintln!("error: {e}");
        std::process::exit(e.exit_code());
    }
}
