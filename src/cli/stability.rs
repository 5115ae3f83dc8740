//! `sphflume stability`: the stability map (`sphflume::studies::stability`), a line per cell as it runs, then
//! the chart at `--out` and its cells as JSON beside it.

use super::args::StabilityArgs;
use super::error::fail;
use sphflume::studies::stability;
use std::process::ExitCode;

pub fn stability(a: StabilityArgs) -> ExitCode {
    let StabilityArgs {
        out,
        quiet,
        threads,
        scenes,
        reference,
    } = a;
    let pool = match super::pool(threads) {
        Ok(p) => p,
        Err(code) => return code,
    };
    let progress = super::Progress::new(quiet, "stability map");
    let r = pool.install(|| {
        stability::map(
            &sphflume::scene::ShippedScenes::new(scenes),
            reference.as_deref(),
            |c| {
                progress.line(&format!(
                    "{:<24} {:<8} {}",
                    c.axis,
                    c.setting,
                    serde_json::to_string(&c.outcome).expect("serialises")
                ))
            },
        )
    });
    progress.finish();
    let written = r.and_then(|cells| {
        stability::chart(&cells, &out)?;
        let json = out.with_extension("json");
        sphflume::run::write_atomic(
            &json,
            &serde_json::to_vec_pretty(&cells).expect("serialises"),
        )
        .map_err(|e| e.to_string())?;
        Ok(json)
    });
    match written {
        Ok(json) => {
            outln!("wrote {} and {}", out.display(), json.display());
            ExitCode::SUCCESS
        }
        Err(e) => fail(e, 2),
    }
}
