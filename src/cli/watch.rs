//! `run --watch`: rebuild the profile when its files change.
//!
//! The profile's three folders are watched (not the files: an editor's
//! atomic save replaces the file, which ends a watch on it). A background
//! thread waits for changes, lets a burst of events settle, then loads and
//! checks the whole profile: a clean one is handed to the replay loop,
//! which swaps it in between two frames; a broken one is reported on
//! stderr and the running profile stays.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, channel};
use std::time::Duration;

use notify::{RecursiveMode, Watcher};

use super::human;
use crate::model::Model;
use crate::profile::{self, ProfileFolder, ProfileSource};

/// How long a burst of file events may take before the profile is rebuilt.
const SETTLE: Duration = Duration::from_millis(100);

/// One rebuild of the profile after an edit.
pub struct Reloaded {
    /// The new model, if the edited profile is clean.
    pub model: Option<Arc<Model>>,
    /// Its diagnostics as `check` prints them (the errors that kept it out,
    /// or the warnings of a clean one); empty if none. Shown by the
    /// dashboard (stderr has them already).
    #[cfg_attr(not(feature = "serve"), allow(dead_code))]
    pub diagnostics: String,
}

/// A running watch.
pub struct Watch {
    models: Receiver<Reloaded>,
    _watcher: notify::RecommendedWatcher,
}

impl Watch {
    /// Watch a profile directory.
    pub fn start(root: &Path) -> notify::Result<Watch> {
        let (events_tx, events) = channel();
        let mut watcher = notify::recommended_watcher(events_tx)?;
        for folder in ProfileFolder::ALL.map(ProfileFolder::name) {
            watcher.watch(&root.join(folder), RecursiveMode::NonRecursive)?;
        }
        let (models_tx, models) = channel();
        let root: PathBuf = root.to_path_buf();
        std::thread::spawn(move || {
            while let Ok(first) = events.recv() {
                if !relevant(&first) {
                    continue;
                }
                std::thread::sleep(SETTLE);
                while events.try_recv().is_ok() {}
                let loaded = profile::load(ProfileSource::from_dir(&root));
                let diagnostics = human(&loaded);
                eprint!("{diagnostics}");
                if loaded.model.is_none() {
                    eprintln!("the edited profile has errors: still running the last good one");
                }
                let reloaded = Reloaded {
                    model: loaded.model.clone(),
                    diagnostics,
                };
                if models_tx.send(reloaded).is_err() {
                    return;
                }
            }
        });
        Ok(Watch {
            models,
            _watcher: watcher,
        })
    }

    /// The rebuilds since the last call, oldest first (none: no
    /// allocation).
    pub fn reloads(&self) -> Vec<Reloaded> {
        self.models.try_iter().collect()
    }
}

/// Whether an event can change the profile (not a mere read or an error).
fn relevant(event: &notify::Result<notify::Event>) -> bool {
    match event {
        Ok(e) => !matches!(e.kind, notify::EventKind::Access(_)),
        Err(_) => false,
    }
}
