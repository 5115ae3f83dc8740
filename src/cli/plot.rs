//! `sphflume plot DIR`: the run directory's charts (`sphflume::plot`), the files written listed.

use super::args::PlotArgs;
use super::error::fail;
use std::process::ExitCode;

pub fn plot(a: PlotArgs) -> ExitCode {
    match sphflume::plot::plot_run_dir(&a.dir, a.out.as_deref()) {
        Ok(files) => {
            for f in &files {
                outln!("{}", f.display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => fail(e, 2),
    }
}
