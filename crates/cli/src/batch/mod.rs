//! `illum batch`: render whole asset libraries, one process per shard of a manifest, on one
//! machine or under a scheduler's job array (Slurm, Kubernetes Indexed Jobs, AWS Batch).
//!
//! `plan` lists the inputs as a manifest (JSON lines), `run` renders one shard of it (item j
//! belongs to shard j mod N) idempotently (outputs published whole, existing ones skipped) and
//! writes the shard's report, `status` reads the reports. `docs/batch.md` is the user's guide.

pub mod args;
mod item;
mod manifest;
mod plan;
mod report;
mod run;
mod shard;
mod staging;
mod status;

use std::io::Write as _;

use crate::error::CliError;
use args::{BatchArgs, BatchCommand};

/// Runs `illum batch ...`; a run's exit code other than 0 (1 or 3, see `run`) and a status
/// that is not complete (1) end the process here.
pub fn batch(a: &BatchArgs) -> Result<(), CliError> {
    let code = match &a.command {
        Some(BatchCommand::Plan(p)) => plan::plan(p).map(|()| 0),
        Some(BatchCommand::Status(s)) => status::status(&s.reports),
        None => {
            // A panic in a loader fails its item (caught in `item`), not the process: no message
            // here, the item's report line carries it.
            std::panic::set_hook(Box::new(|_| {}));
            run::run(&a.run)
        }
    }?;
    if code != 0 {
        let _ = std::io::stdout().flush();
        std::process::exit(i32::from(code));
    }
    Ok(())
}
