use clap::{CommandFactory, Parser};

use ocrtol::app::montecarlo::{McOptions, montecarlo, summary_table};
use ocrtol::app::spans::{SpansOptions, spans, spans_table};
use ocrtol::app::tolerance::{TolOptions, tolerance, tolerance_table};
use ocrtol::app::{self, AppError};
use ocrtol::cli::{Cli, Command, Method, TolMethod};
use ocrtol::surrogate;

fn set_threads(threads: Option<usize>) -> Result<(), AppError> {
    if let Some(t) = threads {
        if t == 0 {
            return Err(AppError::BadInput(
                "--threads = 0: must be at least 1".into(),
            ));
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build_global()
            .map_err(|e| AppError::Failed(e.to_string()))?;
    }
    Ok(())
}

/// The study file a command reads (errors about its keys name it).
fn study_path(c: &Command) -> Option<&std::path::Path> {
    match c {
        Command::Simulate { study, .. }
        | Command::Tolerance { study, .. }
        | Command::Montecarlo { study, .. }
        | Command::Spans { study, .. }
        | Command::Asbuilt { study, .. }
        | Command::Check { study } => Some(study),
        Command::Report { .. } | Command::Completions { .. } => None,
    }
}

fn run(cli: Cli) -> Result<(), AppError> {
    let quiet = cli.quiet;
    match cli.command {
        Command::Check { study } => {
            let s = app::load_study(&study)?;
            let r = app::check::check(&s)?;
            if !quiet {
                print!("{}", app::check::check_text(&study, &r));
            }
            Ok(())
        }
        Command::Completions { shell } => {
            clap_complete::generate(shell, &mut Cli::command(), "ocrtol", &mut std::io::stdout());
            Ok(())
        }
        Command::Simulate {
            study,
            offsets_mm,
            out,
            json,
            force,
        } => {
            let s = app::load_study(&study)?;
            let offsets = offsets_mm
                .as_deref()
                .map(app::read_offsets_file)
                .transpose()?;
            let r = app::simulate(&s, offsets, out.as_deref(), force, !json && !quiet)?;
            if json {
                println!("{}", serde_json::to_string(&r).expect("report serialises"));
            } else if !quiet {
                print!("{}", app::indicator_table(&r));
                if let Some(d) = out {
                    println!("wrote {}", d.display());
                }
            }
            Ok(())
        }
        Command::Tolerance {
            study,
            samples,
            method,
            out,
            json,
            threads,
            force,
            no_report,
        } => {
            set_threads(threads)?;
            let s = app::load_study(&study)?;
            let opts = TolOptions {
                force,
                samples,
                method: match method {
                    TolMethod::Exact => app::tolerance::TolMethod::Exact,
                    TolMethod::Search => app::tolerance::TolMethod::Search,
                },
                out,
                progress: !json && !quiet,
            };
            let (r, dir) = tolerance(&s, &opts)?;
            if json {
                println!("{}", serde_json::to_string(&r).expect("report serialises"));
            } else if !quiet {
                print!("{}", tolerance_table(&r));
                println!("wrote {}", dir.display());
            }
            report_unless(no_report, json || quiet, &dir)?;
            Ok(())
        }
        Command::Spans {
            study,
            samples,
            out,
            json,
            threads,
            force,
            no_report,
        } => {
            set_threads(threads)?;
            let s = app::load_study(&study)?;
            let opts = SpansOptions {
                force,
                samples,
                out,
                progress: !json && !quiet,
            };
            let (r, dir) = spans(&s, &opts)?;
            if json {
                println!("{}", serde_json::to_string(&r).expect("report serialises"));
            } else if !quiet {
                print!("{}", spans_table(&r));
                println!("wrote {}", dir.display());
            }
            report_unless(no_report, json || quiet, &dir)?;
            Ok(())
        }
        Command::Montecarlo {
            study,
            samples,
            sigma_mm,
            method,
            out,
            inputs,
            json,
            threads,
            force,
            resume,
            rare_events,
            is_samples,
            no_report,
        } => {
            set_threads(threads)?;
            let s = app::load_study(&study)?;
            let opts = McOptions {
                force,
                resume,
                rare_events: rare_events.then_some(is_samples),
                samples,
                sigma_mm,
                method: match method {
                    Method::Surrogate => surrogate::Method::Surrogate,
                    Method::Direct => surrogate::Method::Direct,
                },
                out,
                progress: !json && !quiet,
                inputs,
            };
            let (summary, dir) = montecarlo(&s, &opts)?;
            if json {
                println!(
                    "{}",
                    serde_json::to_string(&summary).expect("summary serialises")
                );
            } else if !quiet {
                print!("{}", summary_table(&summary));
                println!("wrote {}", dir.display());
            }
            report_unless(no_report, json || quiet, &dir)?;
            Ok(())
        }
        Command::Asbuilt {
            study,
            offsets_mm,
            plan,
            margin,
            max_adjust_mm,
            max_supports,
            out,
            json,
            force,
        } => {
            let s = app::load_study(&study)?;
            let opts = app::asbuilt::AsbuiltOptions {
                survey: offsets_mm,
                plan,
                settings: ocrtol::plan::PlanSettings {
                    margin_n: margin,
                    max_adjust_mm,
                    max_supports,
                },
                out,
                force,
            };
            let r = app::asbuilt::asbuilt(&s, &opts)?;
            if json {
                println!(
                    "{}",
                    serde_json::to_string(&r.report).expect("report serialises")
                );
            } else if !quiet {
                print!("{}", app::asbuilt::asbuilt_text(&r.report));
                if let Some(d) = &r.out {
                    println!("wrote {}", d.display());
                }
            }
            match &r.report.plan {
                Some(p) if !p.feasible => Err(app::AppError::NoAnswer(format!(
                    "no plan: {}",
                    p.why.as_deref().unwrap_or("infeasible")
                ))),
                Some(p) if !p.valid => Err(app::AppError::Failed(
                    "the plan is not confirmed by the direct simulation of the corrected section \
                     (see the table above)"
                        .into(),
                )),
                _ => Ok(()),
            }
        }
        Command::Report { dir, open } => {
            let rep = app::report::report(&dir)?;
            if !quiet {
                println!(
                    "wrote {} and {} figures in {}",
                    rep.page.display(),
                    rep.figures.len(),
                    dir.display()
                );
            }
            if open {
                let status = std::process::Command::new("xdg-open")
                    .arg(&rep.page)
                    .status();
                if !status.is_ok_and(|s| s.success()) {
                    eprintln!(
                        "could not open a browser (xdg-open); open {} by hand",
                        rep.page.display()
                    );
                }
            }
            Ok(())
        }
    }
}

/// The report at the end of a command that writes results, unless `--no-report`.
fn report_unless(
    no_report: bool,
    silent: bool,
    dir: &std::path::Path,
) -> Result<(), app::AppError> {
    if !no_report {
        let rep = app::report::report(dir)?;
        if !silent {
            println!("report: {}", rep.page.display());
        }
    }
    Ok(())
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let path = study_path(&cli.command).map(std::path::Path::to_path_buf);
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
