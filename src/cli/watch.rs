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

use super::print_human;
use crate::model::Model;
use crate::profile::{self, ProfileFolder, ProfileSource};

/// How long a burst of file events may take before the profile is rebuilt.
const SETTLE: Duration = Duration::from_millis(100);

/// A running watch.
pub struct Watch {
    models: Receiver<Arc<Model>>,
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
                match &loaded.model {
                    Some(m) => {
                        let (_, warnings) = loaded.counts();
                        if warnings > 0 {
                            print_human(&loaded);
                        }
                        if models_tx.send(Arc::clone(m)).is_err() {
                            return;
                        }
                    }
                    None => {
                        print_human(&loaded);
                        eprintln!("the edited profile has errors: still running the last good one");
                    }
                }
            }
        });
        Ok(Watch {
            models,
            _watcher: watcher,
        })
    }

    /// The newest clean model built since the last call, if any.
    pub fn latest(&self) -> Option<Arc<Model>> {
        let mut newest = None;
        while let Ok(m) = self.models.try_recv() {
            newest = Some(m);
        }
        newest
    }
}

/// Whether an event can change the profile (not a mere read or an error).
fn relevant(event: &notify::Result<notify::Event>) -> bool {
    match event {
        Ok(e) => !matches!(e.kind, notify::EventKind::Access(_)),
        Err(_) => false,
    }
}
