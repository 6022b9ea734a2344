//! `run --watch`: rebuild the profile when its files change.
//!
//! The profile's three folders are watched (not the files: an editor's
//! atomic save replaces the file, which ends a watch on it). A background
//! thread waits for changes, lets a burst of events settle, then loads and
//! checks the whole profile: a clean one is handed to the replay loop,
//! which swaps it in between two frames; a broken one is reported on
//! stderr and the running profile stays. Without the `watch` feature
//! `--watch` is refused, naming the feature.

use std::path::Path;
use std::sync::Arc;
use std::sync::mpsc::Receiver;

use super::Status;
use crate::model::Model;
use crate::profile::Origin;

/// One rebuild of the profile after an edit.
pub(super) struct Reloaded {
    /// The new model, if the edited profile is clean.
    pub model: Option<Arc<Model>>,
    /// Its diagnostics as `check` prints them (the errors that kept it out,
    /// or the warnings of a clean one); empty if none. Shown by the
    /// dashboard (stderr has them already).
    #[cfg_attr(not(feature = "serve"), allow(dead_code))]
    pub diagnostics: String,
}

/// A running watch.
pub(super) struct Watch {
    models: Receiver<Reloaded>,
    #[cfg(feature = "watch")]
    _watcher: notify::RecommendedWatcher,
}

/// `--watch` of `run` and `ros`: the watch of the profile's directory if
/// asked for; a usage error for the embedded profile, a folder that cannot
/// be watched, or a build without the `watch` feature.
pub(super) fn start_for(origin: &Origin, wanted: bool) -> Result<Option<Watch>, Status> {
    match (origin, wanted) {
        (_, false) => Ok(None),
        (Origin::Embedded, true) => {
            eprintln!("error: --watch needs a profile directory (--profile DIR, or run inside one)");
            Err(Status::Usage)
        }
        (Origin::Dir(dir), true) => match Watch::start(dir) {
            Ok(w) => Ok(Some(w)),
            Err(e) => {
                eprintln!("error: cannot watch `{}`: {e}", dir.display());
                Err(Status::Usage)
            }
        },
    }
}

impl Watch {
    /// Without the `watch` feature there is no watcher to start.
    #[cfg(not(feature = "watch"))]
    fn start(_: &Path) -> Result<Watch, &'static str> {
        Err("this build has no `watch` feature (cargo install appraise --features watch)")
    }

    /// Watch a profile directory.
    #[cfg(feature = "watch")]
    fn start(root: &Path) -> notify::Result<Watch> {
        use super::human;
        use crate::profile::{self, ProfileFolder, ProfileSource};
        use notify::{RecursiveMode, Watcher};
        use std::sync::mpsc::channel;
        use std::time::Duration;

        /// How long a burst of file events may take before the profile is rebuilt.
        const SETTLE: Duration = Duration::from_millis(100);

        let (events_tx, events) = channel();
        let mut watcher = notify::recommended_watcher(events_tx)?;
        for folder in ProfileFolder::ALL.map(ProfileFolder::name) {
            watcher.watch(&root.join(folder), RecursiveMode::NonRecursive)?;
        }
        let (models_tx, models) = channel();
        let root = root.to_path_buf();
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
    pub(super) fn reloads(&self) -> Vec<Reloaded> {
        self.models.try_iter().collect()
    }
}

/// Whether an event can change the profile (not a mere read or an error).
#[cfg(feature = "watch")]
fn relevant(event: &notify::Result<notify::Event>) -> bool {
    match event {
        Ok(e) => !matches!(e.kind, notify::EventKind::Access(_)),
        Err(_) => false,
    }
}
