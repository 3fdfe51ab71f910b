//! `grancasimir bench md`: collisions per CPU-second of the event-driven engine, one thread (the systems, the
//! timing and the machine's memory profile: [`crate::study::bench`]).

use crate::md::scheduler::QueueKind;
use crate::md::{KickSchedule, MdSettings};
use crate::study::bench::{
    bar_summary, cpu_model, load_average, median_row, memory_latency_profile, memory_profile_line,
    systems,
};

/// Arguments of `grancasimir bench`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// What to benchmark (only `md`).
    #[arg(value_parser = ["md"])]
    pub target: String,
    /// Fewer collisions and a shorter scaling series (about 10 s instead of a few minutes).
    #[arg(long)]
    pub quick: bool,
    /// Only the two reference systems.
    #[arg(long)]
    pub reference_only: bool,
    /// Repetitions per system (1 to 1000); the median rate is printed.
    #[arg(long, default_value_t = 1)]
    pub repeat: usize,
    /// Kick rate (kicks per disk per Enskog collision time).
    #[arg(long, default_value_t = 1.0)]
    pub kick_rate: f64,
    /// Cell width in r.
    #[arg(long, default_value_t = 2.0)]
    pub cell_width: f64,
    /// Kick schedule.
    #[arg(long, value_enum, default_value_t = KickSchedule::PerDisk)]
    pub schedule: KickSchedule,
    /// Event queue.
    #[arg(long, value_enum, default_value_t = QueueKind::Calendar)]
    pub queue: QueueKind,
    /// Packing fractions of the scaling series, comma-separated (default 0.66).
    #[arg(long, value_delimiter = ',', default_value = "0.66")]
    pub phi: Vec<f64>,
    /// Restitution of every system (default 0.8; 1 runs elastic disks without driving).
    #[arg(long, default_value_t = 0.8)]
    pub alpha: f64,
    /// Sizes of the scaling series (default 1000, 3000, 10000, 30000, 100000; quick: 1000, 10000, 30000).
    #[arg(long, value_delimiter = ',')]
    pub sizes: Option<Vec<usize>>,
    /// Print the event counts to stderr.
    #[arg(long)]
    pub verbose: bool,
    /// Skip the memory-latency profile of the machine printed before the rows (about one second).
    #[arg(long)]
    pub no_memory_profile: bool,
}

/// The most repetitions per system (`--repeat`).
pub const MAX_REPEAT: usize = 1000;

/// Run `grancasimir bench`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if !(1..=MAX_REPEAT).contains(&args.repeat) {
        return Err(crate::Error::out_of_range(
            "--repeat",
            args.repeat as f64,
            format!("1 <= repeat <= {MAX_REPEAT} (repetitions per system)"),
        )
        .into());
    }
    let settings = MdSettings {
        kick_rate: args.kick_rate,
        cell_width: args.cell_width,
        schedule: args.schedule,
        queue: args.queue,
        samples: 0,
        ..MdSettings::default()
    };
    let spans = if args.quick {
        (20.0, 60.0)
    } else {
        (50.0, 300.0)
    };
    let systems = systems(
        args.sizes.as_deref(),
        args.quick,
        args.reference_only,
        &args.phi,
        args.alpha,
    )?;
    eprintln!(
        "# machine: {}; load average {}; schedule {}, kick rate {} per Enskog collision time, one thread",
        cpu_model().unwrap_or_else(|| "unknown processor".to_string()),
        load_average().unwrap_or_else(|| "unknown".to_string()),
        clap::ValueEnum::to_possible_value(&args.schedule)
            .map(|v| v.get_name().to_string())
            .unwrap_or_default(),
        args.kick_rate
    );
    if !args.no_memory_profile {
        eprintln!("{}", memory_profile_line(&memory_latency_profile()));
    }
    println!("n,phi,alpha,collisions,cpu_seconds,collisions_per_cpu_second");
    let mut rates: Vec<(usize, f64, f64)> = Vec::new();
    for system in systems {
        let r = median_row(system, &settings, spans, args.repeat, args.verbose)?;
        println!(
            "{},{},{},{},{:.4},{:.0}",
            r.n,
            r.phi,
            r.alpha,
            r.collisions,
            r.cpu_seconds,
            r.collisions as f64 / r.cpu_seconds
        );
        rates.push((r.n, r.phi, r.collisions as f64 / r.cpu_seconds));
    }
    for line in bar_summary(&rates) {
        eprintln!("{line}");
    }
    Ok(())
}
