//! `appraise lsp`: a language server for a profile's `.motive` files and
//! TOML tables, on rust-analyzer's `lsp-server` (synchronous, one loop) and
//! `lsp-types`.
//!
//! Every answer comes from the same loader as `check`: the profile folder
//! around the document is read from disk with the open editor buffers laid
//! over it and loaded whole (about a millisecond for the default profile),
//! so diagnostics, hovers and definitions always agree with `check` and
//! `run`. Nothing is cached but the buffers. A request that cannot be
//! answered gets an error response; nothing a client sends stops the loop.

mod features;
mod hover;
pub mod text;
pub mod transport;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use lsp_server::{Connection, ErrorCode, Message, Notification, Request, RequestId, Response};
use lsp_types::notification::{
    DidChangeTextDocument, DidCloseTextDocument, DidOpenTextDocument, DidSaveTextDocument, Exit, Notification as _,
    PublishDiagnostics,
};
use lsp_types::request::{
    CodeActionRequest, Completion, DocumentSymbolRequest, Formatting, GotoDefinition, HoverRequest, Initialize,
    References, Rename, Request as _, Shutdown,
};
use lsp_types::{
    CodeActionProviderCapability, CompletionOptions, Diagnostic as LspDiagnostic, DiagnosticRelatedInformation,
    DiagnosticSeverity, HoverProviderCapability, InitializeParams, InitializeResult, Location, NumberOrString, OneOf,
    PositionEncodingKind, PublishDiagnosticsParams, ServerCapabilities, ServerInfo, TextDocumentSyncCapability,
    TextDocumentSyncKind, Url,
};

use crate::diag::{Diagnostic, Severity};
use crate::profile::{self, Loaded, ProfileFolder, ProfileSource};
use crate::source::SourceMap;
use text::Encoding;

/// The server's state: the negotiated encoding and the open buffers.
pub struct Server {
    conn: Connection,
    encoding: Encoding,
    docs: BTreeMap<Url, String>,
    /// Files last sent diagnostics that were not empty, with the profile
    /// they belong to, so they can be cleared when fixed.
    published: BTreeMap<Url, Option<PathBuf>>,
}

/// Serve a client until it shuts down or the connection ends.
pub fn serve(conn: Connection) -> Result<(), String> {
    let encoding = initialize(&conn)?;
    let mut server = Server {
        conn,
        encoding,
        docs: BTreeMap::new(),
        published: BTreeMap::new(),
    };
    server.run()
}

/// The handshake: answer `initialize` with the capabilities, in UTF-8 if
/// the client offers it, else UTF-16.
fn initialize(conn: &Connection) -> Result<Encoding, String> {
    loop {
        let msg = conn
            .receiver
            .recv()
            .map_err(|_| "the stream ended before `initialize`".to_string())?;
        match msg {
            Message::Request(req) if req.method == Initialize::METHOD => {
                let id = req.id.clone();
                let params: InitializeParams = match req.extract(Initialize::METHOD) {
                    Ok((_, p)) => p,
                    Err(e) => {
                        reply_error(conn, id, ErrorCode::InvalidParams, &format!("{e:?}"));
                        continue;
                    }
                };
                let utf8 = params
                    .capabilities
                    .general
                    .and_then(|g| g.position_encodings)
                    .is_some_and(|e| e.contains(&PositionEncodingKind::UTF8));
                let (encoding, kind) = if utf8 {
                    (Encoding::Utf8, PositionEncodingKind::UTF8)
                } else {
                    (Encoding::Utf16, PositionEncodingKind::UTF16)
                };
                let result = InitializeResult {
                    capabilities: capabilities(kind),
                    server_info: Some(ServerInfo {
                        name: "appraise".into(),
                        version: Some(env!("CARGO_PKG_VERSION").into()),
                    }),
                };
                send(conn, Message::Response(Response::new_ok(id, result)));
                return Ok(encoding);
            }
            Message::Request(req) => {
                reply_error(conn, req.id, ErrorCode::ServerNotInitialized, "initialize first");
            }
            Message::Notification(n) if n.method == "exit" => return Err("exit before initialize".into()),
            _ => {}
        }
    }
}

fn capabilities(encoding: PositionEncodingKind) -> ServerCapabilities {
    ServerCapabilities {
        position_encoding: Some(encoding),
        text_document_sync: Some(TextDocumentSyncCapability::Options(
            lsp_types::TextDocumentSyncOptions {
                open_close: Some(true),
                change: Some(TextDocumentSyncKind::FULL),
                save: Some(lsp_types::TextDocumentSyncSaveOptions::Supported(true)),
                ..lsp_types::TextDocumentSyncOptions::default()
            },
        )),
        hover_provider: Some(HoverProviderCapability::Simple(true)),
        completion_provider: Some(CompletionOptions {
            trigger_characters: Some(vec![" ".into(), "{".into(), ",".into()]),
            ..CompletionOptions::default()
        }),
        definition_provider: Some(OneOf::Left(true)),
        references_provider: Some(OneOf::Left(true)),
        rename_provider: Some(OneOf::Left(true)),
        document_symbol_provider: Some(OneOf::Left(true)),
        document_formatting_provider: Some(OneOf::Left(true)),
        code_action_provider: Some(CodeActionProviderCapability::Simple(true)),
        ..ServerCapabilities::default()
    }
}

impl Server {
    /// The loop. After `shutdown` every request is refused (as the
    /// specification asks) until `exit`; `exit` without `shutdown` is an
    /// error (the specification's exit status 1).
    fn run(&mut self) -> Result<(), String> {
        let mut shut_down = false;
        while let Ok(msg) = self.conn.receiver.recv() {
            match msg {
                Message::Request(req) if req.method == Shutdown::METHOD => {
                    shut_down = true;
                    send(&self.conn, Message::Response(Response::new_ok(req.id, ())));
                }
                Message::Request(req) if shut_down => {
                    reply_error(
                        &self.conn,
                        req.id,
                        ErrorCode::InvalidRequest,
                        "the server is shutting down: only `exit` is expected",
                    );
                }
                Message::Request(req) => {
                    let id = req.id.clone();
                    // A bug must not take the editor's server down with it.
                    let response = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| self.request(req)))
                        .unwrap_or_else(|_| {
                            Response::new_err(id, ErrorCode::InternalError as i32, "internal error".into())
                        });
                    send(&self.conn, Message::Response(response));
                }
                Message::Notification(n) if n.method == Exit::METHOD => {
                    return if shut_down {
                        Ok(())
                    } else {
                        Err("`exit` before `shutdown`".into())
                    };
                }
                Message::Notification(_) if shut_down => {}
                Message::Notification(n) => {
                    let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| self.notification(n)));
                }
                Message::Response(_) => {}
            }
        }
        Ok(())
    }

    fn request(&mut self, req: Request) -> Response {
        let id = req.id.clone();
        let answer = match req.method.as_str() {
            HoverRequest::METHOD => params(req, HoverRequest::METHOD).map(|p| ok(&id, hover::hover(self, p))),
            Completion::METHOD => params(req, Completion::METHOD).map(|p| ok(&id, features::completion(self, p))),
            GotoDefinition::METHOD => {
                params(req, GotoDefinition::METHOD).map(|p| ok(&id, features::definition(self, p)))
            }
            References::METHOD => params(req, References::METHOD).map(|p| ok(&id, features::references(self, p))),
            Rename::METHOD => params(req, Rename::METHOD).map(|p| match features::rename(self, p) {
                Ok(edit) => ok(&id, Some(edit)),
                Err(why) => Response::new_err(id.clone(), ErrorCode::InvalidParams as i32, why),
            }),
            DocumentSymbolRequest::METHOD => {
                params(req, DocumentSymbolRequest::METHOD).map(|p| ok(&id, features::symbols(self, p)))
            }
            Formatting::METHOD => params(req, Formatting::METHOD).map(|p| ok(&id, features::format(self, p))),
            CodeActionRequest::METHOD => {
                params(req, CodeActionRequest::METHOD).map(|p| ok(&id, features::code_actions(self, p)))
            }
            other => Err(format!("`{other}` is not supported")).map_err(|e| (ErrorCode::MethodNotFound, e)),
        };
        answer.unwrap_or_else(|(code, message)| Response::new_err(id, code as i32, message))
    }

    fn notification(&mut self, n: Notification) {
        let changed = match n.method.as_str() {
            DidOpenTextDocument::METHOD => n
                .extract::<lsp_types::DidOpenTextDocumentParams>(DidOpenTextDocument::METHOD)
                .ok()
                .map(|p| {
                    self.docs.insert(p.text_document.uri.clone(), p.text_document.text);
                    p.text_document.uri
                }),
            DidChangeTextDocument::METHOD => n
                .extract::<lsp_types::DidChangeTextDocumentParams>(DidChangeTextDocument::METHOD)
                .ok()
                .map(|p| {
                    // Full sync: the last change is the whole text.
                    if let Some(change) = p.content_changes.into_iter().last() {
                        self.docs.insert(p.text_document.uri.clone(), change.text);
                    }
                    p.text_document.uri
                }),
            DidSaveTextDocument::METHOD => n
                .extract::<lsp_types::DidSaveTextDocumentParams>(DidSaveTextDocument::METHOD)
                .ok()
                .map(|p| p.text_document.uri),
            DidCloseTextDocument::METHOD => n
                .extract::<lsp_types::DidCloseTextDocumentParams>(DidCloseTextDocument::METHOD)
                .ok()
                .map(|p| {
                    self.docs.remove(&p.text_document.uri);
                    p.text_document.uri
                }),
            _ => None,
        };
        if let Some(uri) = changed {
            self.publish(&uri);
        }
    }

    /// The text of a document: the editor's buffer, else the file.
    pub fn text(&self, uri: &Url) -> Option<String> {
        self.docs.get(uri).cloned().or_else(|| {
            let path = uri.to_file_path().ok()?;
            crate::files::read_text(&path, crate::files::MAX_FILE_BYTES as u64).ok()
        })
    }

    /// The profile around a document, loaded with the open buffers laid
    /// over its files; `None` for a file outside a profile folder.
    pub fn load(&self, uri: &Url) -> Option<(PathBuf, Loaded)> {
        load(&self.docs, uri, None)
    }

    /// A model for answers while the profile is being edited: the profile
    /// as loaded, or if the edit being typed breaks it (a half-written
    /// condition), the profile with that file as saved.
    pub fn model(&self, uri: &Url) -> Option<std::sync::Arc<crate::model::Model>> {
        self.load(uri)
            .and_then(|(_, l)| l.model)
            .or_else(|| load(&self.docs, uri, Some(uri)).and_then(|(_, l)| l.model))
    }

    /// Send the diagnostics of every file of the profile around `uri` (an
    /// edit in one file can change what another reports), and clear those
    /// of files that have none now.
    fn publish(&mut self, uri: &Url) {
        let mut by_file: BTreeMap<Url, Vec<LspDiagnostic>> = BTreeMap::new();
        let loaded = self.load(uri);
        let root = loaded.as_ref().map(|(r, _)| r.clone());
        match loaded {
            Some((_, loaded)) => {
                for (_, file) in loaded.sources.iter() {
                    if let Ok(u) = Url::from_file_path(&file.path) {
                        by_file.entry(u).or_default();
                    }
                }
                for d in &loaded.diagnostics {
                    let (target, lsp) = convert(d, &loaded.sources, self.encoding);
                    by_file
                        .entry(target.unwrap_or_else(|| uri.clone()))
                        .or_default()
                        .push(lsp);
                }
            }
            None => {
                // A file outside a profile: its own syntax, alone.
                let text = self.text(uri).unwrap_or_default();
                let mut sources = SourceMap::default();
                sources.add(crate::source::SourceFile::new(uri.path(), text.as_str()));
                let open = self.docs.contains_key(uri);
                let list = if open && uri.path().ends_with(".motive") {
                    crate::syntax::parse(crate::source::FileId(0), &text).1
                } else {
                    Vec::new()
                };
                let list = list.iter().map(|d| convert(d, &sources, self.encoding).1).collect();
                by_file.insert(uri.clone(), list);
            }
        }
        // Files of this profile that had problems and have none now.
        for (u, of) in &self.published {
            if *of == root && !by_file.contains_key(u) {
                by_file.insert(u.clone(), Vec::new());
            }
        }
        for (u, diagnostics) in by_file {
            if diagnostics.is_empty() {
                self.published.remove(&u);
            } else {
                self.published.insert(u.clone(), root.clone());
            }
            let params = PublishDiagnosticsParams {
                uri: u,
                diagnostics,
                version: None,
            };
            send(
                &self.conn,
                Message::Notification(Notification::new(PublishDiagnostics::METHOD.into(), params)),
            );
        }
    }

    /// The negotiated column encoding.
    pub fn encoding(&self) -> Encoding {
        self.encoding
    }
}

/// Load the profile around `uri` with the buffers in `docs` over its files,
/// all but `skip` (read as saved).
fn load(docs: &BTreeMap<Url, String>, uri: &Url, skip: Option<&Url>) -> Option<(PathBuf, Loaded)> {
    let path = uri.to_file_path().ok()?;
    let root = profile_root(&path)?;
    let mut source = ProfileSource::from_dir(&root);
    for (doc, text) in docs.iter().filter(|(d, _)| Some(*d) != skip) {
        let Ok(p) = doc.to_file_path() else { continue };
        if let Some(rel) = relative(&root, &p) {
            source = source.with_file(&rel, text);
        }
    }
    Some((root, profile::load(source)))
}

/// A diagnostic for the protocol, and the file it belongs to (`None`: it
/// has no place, such as a missing folder).
pub fn convert(d: &Diagnostic, sources: &SourceMap, enc: Encoding) -> (Option<Url>, LspDiagnostic) {
    let place = d.span.and_then(|s| sources.get(s.file).map(|f| (s, f)));
    let range = place.map_or_else(lsp_types::Range::default, |(s, f)| {
        text::range(&f.text, s.start as usize, s.end as usize, enc)
    });
    let uri = place.and_then(|(_, f)| Url::from_file_path(&f.path).ok());
    let mut message = d.message.clone();
    if let Some(label) = &d.label {
        message.push_str(&format!(" ({label})"));
    }
    if let Some(help) = &d.help {
        message.push_str(&format!("\nhelp: {help}"));
    }
    let related: Vec<DiagnosticRelatedInformation> = d
        .secondary
        .iter()
        .filter_map(|(s, label)| {
            let f = sources.get(s.file)?;
            Some(DiagnosticRelatedInformation {
                location: Location {
                    uri: Url::from_file_path(&f.path).ok()?,
                    range: text::range(&f.text, s.start as usize, s.end as usize, enc),
                },
                message: label.clone(),
            })
        })
        .collect();
    let lsp = LspDiagnostic {
        range,
        severity: Some(match d.severity {
            Severity::Error => DiagnosticSeverity::ERROR,
            Severity::Warning => DiagnosticSeverity::WARNING,
        }),
        code: Some(NumberOrString::String(d.code.as_str().into())),
        source: Some("appraise".into()),
        message,
        related_information: (!related.is_empty()).then_some(related),
        ..LspDiagnostic::default()
    };
    (uri, lsp)
}

/// The profile a file belongs to: the folder above its `motives/`,
/// `emotions/` or `behaviours/`.
pub fn profile_root(path: &Path) -> Option<PathBuf> {
    let folder = path.parent()?;
    let name = folder.file_name()?.to_str()?;
    ProfileFolder::ALL
        .iter()
        .any(|f| f.name() == name)
        .then(|| folder.parent().map(Path::to_path_buf))
        .flatten()
}

/// `motives/x.motive` for a file of the profile at `root`.
fn relative(root: &Path, path: &Path) -> Option<String> {
    let rel = path.strip_prefix(root).ok()?;
    let parts: Vec<&str> = rel.iter().filter_map(|p| p.to_str()).collect();
    match parts.as_slice() {
        [folder, file] => {
            let f = ProfileFolder::ALL.into_iter().find(|f| f.name() == *folder)?;
            file.ends_with(&format!(".{}", f.ext()))
                .then(|| format!("{folder}/{file}"))
        }
        _ => None,
    }
}

type Failed = (ErrorCode, String);

fn params<P: serde::de::DeserializeOwned>(req: Request, method: &str) -> Result<P, Failed> {
    req.extract(method)
        .map(|(_, p)| p)
        .map_err(|e| (ErrorCode::InvalidParams, format!("{e:?}")))
}

fn ok(id: &RequestId, result: impl serde::Serialize) -> Response {
    Response::new_ok(id.clone(), result)
}

fn reply_error(conn: &Connection, id: RequestId, code: ErrorCode, message: &str) {
    send(
        conn,
        Message::Response(Response::new_err(id, code as i32, message.into())),
    );
}

/// Send a message; a closed connection ends the loop at the next receive.
fn send(conn: &Connection, msg: Message) {
    let _ = conn.sender.send(msg);
}
