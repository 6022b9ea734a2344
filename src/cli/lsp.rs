//! `appraise lsp`: the language server on standard input and output.

use super::Status;

/// Serve one editor over stdio until it shuts down.
pub fn run() -> Status {
    let (connection, threads) = lsp_server::Connection::stdio();
    let served = crate::lsp::serve(connection);
    // The writer thread flushes the last response; the reader ends with stdin.
    let _ = threads.join();
    match served {
        Ok(()) => Status::Ok,
        Err(e) => {
            eprintln!("appraise lsp: {e}");
            Status::Usage
        }
    }
}
