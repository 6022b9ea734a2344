//! `appraise lsp`: the language server on standard input and output,
//! through the bounded transport (`lsp::transport`).

use std::io;

use super::Status;
use crate::lsp::transport;

/// Serve one editor over stdio until it shuts down.
pub(super) fn run() -> Status {
    let (connection, threads) = transport::connect(io::BufReader::new(io::stdin()), io::stdout());
    let served = crate::lsp::serve(connection);
    // The writer thread flushes the last response; the reader ends with
    // stdin, at `exit`, or where the stream broke.
    let broken = threads.join();
    match (served, broken) {
        (_, Some(why)) => {
            eprintln!("appraise lsp: the connection broke: {why}");
            Status::Usage
        }
        (Ok(()), None) => Status::Ok,
        (Err(e), None) => {
            eprintln!("appraise lsp: {e}");
            Status::Failure
        }
    }
}
