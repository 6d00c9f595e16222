//! files
mod csv_formats;
mod folder_guarantees;
mod report_from_results;
mod result_files;
mod runs_lose_nothing;
