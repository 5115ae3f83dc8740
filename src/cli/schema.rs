//! `sphflume schema`: the scene file's JSON Schema on stdout, or with `--all DIR` every schema written into DIR.

use super::args::SchemaArgs;
use super::error::fail;
use std::process::ExitCode;

pub fn schema(a: SchemaArgs) -> ExitCode {
    match a.all {
        None => {
            use std::io::Write;
            let _ = write!(std::io::stdout(), "{}", sphflume::scene::schema_json());
            ExitCode::SUCCESS
        }
        Some(dir) => match sphflume::wire::write_schemas(&dir) {
            Ok(files) => {
                for f in files {
                    outln!("{}", f.display());
                }
                ExitCode::SUCCESS
            }
            Err(e) => fail(e, 2),
        },
    }
}
