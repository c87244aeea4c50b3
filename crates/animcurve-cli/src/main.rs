//! `animcurve`: inspect, evaluate and plot animation channels from the command line.
//!
//! Thin over `animcurve` (evaluation) and `animcurve-io` (formats): argument parsing,
//! output layout and error reporting live here, nothing else.

mod commands;
mod plot;
mod view;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Animation channels and keyframes: inspect, evaluate and plot them.
#[derive(Parser, Debug)]
#[command(name = "animcurve", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Summarize a file: channels, keys, rules, extrapolation, key range.
    Info {
        /// The file to read (any clip the project reads; `walk.glb#Run` picks a glTF animation).
        file: PathBuf,
        /// Print the summary as one JSON object (for scripts), not as tables.
        #[arg(long)]
        json: bool,
    },
    /// Evaluate channels at given times; one line per time: the time, then each value.
    Eval(commands::EvalArgs),
    /// Fit keyframes to sampled channels (BVH motion capture, any clip) under a tolerance.
    Fit(commands::FitArgs),
    /// Compress sampled channels under a tolerance into a .acz file.
    Compress(commands::CompressArgs),
    /// Sample a clip at a frame rate into a .csv (or a .bvh, given a template hierarchy).
    Bake(commands::BakeArgs),
    /// Convert a clip between formats: the output's extension picks the writer (.anim, glTF, .usda, .csv, .bvh, .acz).
    Convert(commands::ConvertCommand),
    /// Fit, compress or convert a whole motion library: files, folders and list files, in
    /// parallel, resumable, with a report; the exit status is the number of failed clips.
    Batch(commands::BatchArgs),
    /// Plot one channel (curve, keys, tangents), optionally over another file's samples.
    Plot(commands::PlotArgs),
    /// Remove 360-degree wraps and 180-degree flips from a BVH's rotation channels.
    EulerFilter(commands::EulerFilterArgs),
    /// World positions of a rig's joints (a .skel or a BVH's hierarchy), posed by a clip.
    Pose(commands::PoseArgs),
    /// Open a file in the browser viewer and editor, served on 127.0.0.1.
    View(view::ViewArgs),
    /// Run the bundled example: print a summary table and write a PNG plot.
    Demo {
        /// Folder for the outputs.
        #[arg(long, default_value = "out/demo")]
        out: PathBuf,
    },
}

/// A reader that stops early (`animcurve eval walk.anim ... | head`) ends the command
/// quietly, as it ends other Unix tools, instead of failing a print ("internal error").
/// Rust ignores SIGPIPE so that writes report an error; this restores the default action.
/// Not for `view`, whose server must outlive a browser that hangs up.
fn quiet_on_closed_pipe() {
    #[cfg(unix)]
    // SAFETY: setting a signal's action to the default, before any thread is started.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() -> ExitCode {
    // A bug must still end in one line on stderr, never a backtrace.
    std::panic::set_hook(Box::new(|info| {
        eprintln!("animcurve: internal error ({info}); please report it with the command you ran");
    }));
    let cli = Cli::parse();
    if !matches!(cli.command, Command::View(_)) {
        quiet_on_closed_pipe();
    }
    if let Command::Batch(args) = &cli.command {
        return match commands::batch(args) {
            Ok(0) => ExitCode::SUCCESS,
            Ok(failed) => ExitCode::from(failed.min(100) as u8),
            Err(e) => {
                eprintln!("animcurve: {e}");
                ExitCode::FAILURE
            }
        };
    }
    let result = match cli.command {
        Command::Info { file, json } => commands::info(&file, json),
        Command::Eval(args) => commands::eval(&args),
        Command::Pose(args) => commands::pose(&args),
        Command::Fit(args) => commands::fit(&args),
        Command::Compress(args) => commands::compress(&args),
        Command::Bake(args) => commands::bake(&args),
        Command::Convert(args) => commands::convert(args),
        Command::EulerFilter(args) => commands::euler_filter(&args),
        Command::Plot(args) => commands::plot(&args),
        Command::View(args) => view::view(&args),
        Command::Demo { out } => commands::demo(&out),
        Command::Batch(_) => unreachable!("handled above"),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("animcurve: {e}");
            ExitCode::FAILURE
        }
    }
}
