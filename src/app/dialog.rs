//! File dialogs on the `file-dialog` worker thread, and whether this desktop can show one.
//!
//! On Linux and the BSDs, rfd's default backend asks the XDG desktop portal over the session
//! bus and falls back to `zenity`; where neither answers (a plain X11 session, a container,
//! remote X) `pick_file` returns `None` at once, the same answer as "cancelled". So before
//! opening a dialog the thread checks that one can open: a portal that answers for its
//! `FileChooser` interface, or `zenity` on `PATH`. (rfd's GTK backend would need GTK 3's
//! development files on every build machine, which CI does not have; the check needs nothing
//! new: zbus is already built for AccessKit.)

use std::path::PathBuf;

use super::worker::Worker;

/// The status-bar message when no dialog can open, less the hint for the action.
pub const NO_DIALOG: &str = "no file dialog is available on this desktop";

impl DialogKind {
    /// What to do instead when no dialog can open.
    pub fn no_dialog_hint(self) -> &'static str {
        match self {
            DialogKind::Export => "type the folder and name under Export path",
            DialogKind::Import => "drop the mask file on the window or type its path",
        }
    }

    /// The status-bar message when no dialog can open for this action.
    pub fn no_dialog_message(self) -> String {
        format!("{NO_DIALOG}: {}", self.no_dialog_hint())
    }
}

/// Which dialog was asked for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DialogKind {
    /// Choose where to export.
    Export,
    /// Choose a mask to import.
    Import,
}

/// How a dialog ended.
#[derive(Debug, PartialEq, Eq)]
pub enum DialogOutcome {
    /// The user chose this path.
    Chosen(PathBuf),
    /// The user closed the dialog without choosing.
    Cancelled,
    /// No dialog can open on this desktop ([`NO_DIALOG`]).
    Unavailable,
}

/// The answer of a file dialog.
#[derive(Debug)]
pub struct DialogResult {
    /// Which dialog.
    pub kind: DialogKind,
    /// How it ended.
    pub outcome: DialogOutcome,
}

/// Handle of the `file-dialog` thread (it takes no commands and sends one result).
pub type DialogWorker = Worker<(), DialogResult>;

/// The file dialog as the UI sees it: at most one open at a time, with its own poll.
#[derive(Default)]
pub struct FileDialog {
    worker: Option<DialogWorker>,
    /// The kind of the open dialog.
    kind: Option<DialogKind>,
}

impl FileDialog {
    /// Opens a dialog on the `file-dialog` thread (nothing if one is open); `wake` runs when
    /// it has answered.
    pub fn open(
        &mut self,
        kind: DialogKind,
        wake: impl Fn() + Send + Sync + 'static,
    ) -> anyhow::Result<()> {
        if self.worker.is_none() {
            self.worker = Some(spawn(kind, wake)?);
            self.kind = Some(kind);
        }
        Ok(())
    }

    /// The answer once it has come (the thread is then joined), or, with the kind of dialog
    /// that was open, why it closed without one (a panic in the dialog library); `None` while
    /// it is open or none is.
    pub fn poll(&mut self) -> Option<Result<DialogResult, (DialogKind, String)>> {
        let worker = self.worker.as_mut()?;
        let answer = match worker.try_recv() {
            Some(answer) => Ok(answer),
            None => {
                let why = worker.failure()?.to_owned();
                // `kind` is set whenever `worker` is.
                Err((self.kind.unwrap_or(DialogKind::Import), why))
            }
        };
        // Dropping the handle joins the thread, which has answered or ended.
        self.worker = None;
        self.kind = None;
        Some(answer)
    }
}

/// What can show a file dialog here.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DialogBackend {
    /// The XDG desktop portal answered.
    Portal,
    /// `zenity` is on `PATH` (rfd's fallback).
    Zenity,
    /// The platform's own dialog (Windows, macOS): always there.
    #[cfg_attr(all(unix, not(target_os = "macos")), allow(dead_code))]
    Native,
}

/// The interface a portal must answer for.
#[cfg(all(unix, not(target_os = "macos")))]
const FILE_CHOOSER: &str = "org.freedesktop.portal.FileChooser";

/// Whether the portal on the session bus at `address` (`None`: the session bus of this
/// process's environment) answers for its file chooser. Activates the portal if the bus can.
#[cfg(all(unix, not(target_os = "macos")))]
fn portal_answers(address: Option<&str>) -> bool {
    use zbus::names::InterfaceName;
    async_io::block_on(async {
        let builder = match address {
            Some(a) => zbus::connection::Builder::address(a),
            None => zbus::connection::Builder::session(),
        };
        let Ok(connection) = async { builder?.build().await }.await else {
            return false;
        };
        let proxy = async {
            zbus::fdo::PropertiesProxy::builder(&connection)
                .destination("org.freedesktop.portal.Desktop")?
                .path("/org/freedesktop/portal/desktop")?
                .build()
                .await
        };
        let Ok(proxy) = proxy.await else { return false };
        let interface = InterfaceName::from_static_str_unchecked(FILE_CHOOSER);
        proxy.get(interface, "version").await.is_ok()
    })
}

/// Whether an executable `name` is in one of the folders of `path_var` (a `PATH` value).
#[cfg(all(unix, not(target_os = "macos")))]
fn on_path(name: &str, path_var: Option<&std::ffi::OsStr>) -> bool {
    use std::os::unix::fs::PermissionsExt as _;
    let Some(path_var) = path_var else {
        return false;
    };
    std::env::split_paths(path_var).any(|dir| {
        std::fs::metadata(dir.join(name))
            .is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
    })
}

/// What would show a dialog, given the session bus `address` (`None`: this process's) and a
/// `PATH` value; `None` when nothing can.
#[cfg(all(unix, not(target_os = "macos")))]
pub fn probe(address: Option<&str>, path_var: Option<&std::ffi::OsStr>) -> Option<DialogBackend> {
    if portal_answers(address) {
        Some(DialogBackend::Portal)
    } else if on_path("zenity", path_var) {
        Some(DialogBackend::Zenity)
    } else {
        None
    }
}

/// What would show a dialog: always the platform's own here.
#[cfg(not(all(unix, not(target_os = "macos"))))]
pub fn probe(_address: Option<&str>, _path_var: Option<&std::ffi::OsStr>) -> Option<DialogBackend> {
    Some(DialogBackend::Native)
}

/// Checks that a dialog can open and opens it; blocks until it is answered.
fn ask(kind: DialogKind) -> DialogOutcome {
    if probe(None, std::env::var_os("PATH").as_deref()).is_none() {
        return DialogOutcome::Unavailable;
    }
    let dialog = rfd::FileDialog::new();
    let path = match kind {
        DialogKind::Export => dialog.set_file_name("mask.npy").save_file(),
        DialogKind::Import => dialog
            .add_filter("masks and volumes", &["npy", "png", "exr"])
            .pick_file(),
    };
    path.map_or(DialogOutcome::Cancelled, DialogOutcome::Chosen)
}

/// Starts the `file-dialog` thread for one dialog; `wake` runs when it has answered.
pub fn spawn(
    kind: DialogKind,
    wake: impl Fn() + Send + Sync + 'static,
) -> anyhow::Result<DialogWorker> {
    Worker::spawn(
        "file-dialog",
        1,
        1,
        move |_commands, results| {
            let outcome = ask(kind);
            let _ = results.send(DialogResult { kind, outcome });
        },
        wake,
    )
}

#[cfg(all(test, unix, not(target_os = "macos")))]
mod tests {
    use super::*;

    #[test]
    fn without_a_portal_or_zenity_no_dialog_is_available() {
        let dir = tempfile::tempdir().unwrap();
        let bus = format!("unix:path={}", dir.path().join("no-bus").display());
        let empty = dir.path().join("empty");
        std::fs::create_dir(&empty).unwrap();
        assert_eq!(probe(Some(&bus), Some(empty.as_os_str())), None);
        assert_eq!(probe(Some(&bus), None), None);
    }

    #[test]
    fn zenity_on_path_is_a_dialog_and_a_plain_file_is_not() {
        use std::os::unix::fs::PermissionsExt as _;
        let dir = tempfile::tempdir().unwrap();
        let bus = format!("unix:path={}", dir.path().join("no-bus").display());
        let zenity = dir.path().join("zenity");
        std::fs::write(&zenity, "#!/bin/sh\n").unwrap();
        std::fs::set_permissions(&zenity, std::fs::Permissions::from_mode(0o644)).unwrap();
        assert_eq!(probe(Some(&bus), Some(dir.path().as_os_str())), None);
        std::fs::set_permissions(&zenity, std::fs::Permissions::from_mode(0o755)).unwrap();
        assert_eq!(
            probe(Some(&bus), Some(dir.path().as_os_str())),
            Some(DialogBackend::Zenity)
        );
    }
}
