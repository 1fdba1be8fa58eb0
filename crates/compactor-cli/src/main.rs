//! The `compactor` binary; its code is the `compactor_cli` library's (see its docs).

use std::process::ExitCode;

fn main() -> ExitCode {
    compactor_cli::main()
}
