//! Export and import. The actions (`export_to`, `import_from`) take a path and are what the
//! file dialogs, the typed paths, dropped files and the tests call; the dialogs run on the
//! `file-dialog` worker thread ([`super::dialog`]) so the UI never waits on them.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::Context as _;

use super::anneal_worker::RunState;
use super::dialog::{DialogKind, DialogOutcome};
use super::explorer::Explorer;
use super::messages::Topic;
use super::settings::MaskSource;
use super::views::{Imported, MaskViews};
use crate::io::{
    read_mask, read_volume, read_volume_npy, slice_set, volume_paths, write_mask, write_volume,
    Format, RunRecord, Sidecar, VolumeSidecar,
};
use crate::mask::{GenerateSpec, Mask, Volume, VolumeStats};

/// The formats chosen in the settings, with the file name suffix of each. Every file gets its
/// own name (and so its own `.json` sidecar): `name.npy`, `name_16bit.png`, `name_8bit.png`,
/// `name_f32.exr`.
fn chosen_formats(app: &Explorer) -> Vec<(Format, &'static str)> {
    let e = &app.settings.export;
    let mut formats = Vec::new();
    if e.npy {
        formats.push((Format::Npy, ".npy"));
    }
    if e.png16 {
        formats.push((Format::Png16, "_16bit.png"));
    }
    if e.png8 {
        formats.push((Format::Png8, "_8bit.png"));
    }
    if e.exr {
        formats.push((Format::Exr, "_f32.exr"));
    }
    formats
}

impl Explorer {
    /// Writes the selected mask in every chosen format next to `base` (its extension, if
    /// any, is replaced), each with its JSON sidecar. Returns the files written.
    pub fn export_to(&mut self, base: &Path) -> anyhow::Result<Vec<PathBuf>> {
        let mask = self
            .selected_mask()
            .context("there is no mask to export yet")?;
        let formats = chosen_formats(self);
        anyhow::ensure!(!formats.is_empty(), "choose at least one export format");
        let stem = base.with_extension("");
        if let Some(volume) = self.selected_volume() {
            return self.export_volume(&volume, &stem, &formats);
        }
        let sidecar = self.sidecar(&mask)?;
        let mut written = Vec::new();
        for (format, suffix) in formats {
            if format != Format::Npy && mask.dim() > 4 {
                anyhow::bail!(
                    "{suffix} holds at most 4 dimensions; this mask has d = {}; use .npy",
                    mask.dim()
                );
            }
            let mut name = stem.as_os_str().to_owned();
            name.push(suffix);
            let path = PathBuf::from(name);
            write_mask(
                &path,
                &mask,
                format,
                &sidecar,
                self.settings.export.overwrite,
            )
            .map_err(|e| file_error("export to", &path, e))?;
            written.push(path);
        }
        Ok(written)
    }

    /// The volume the views show, if they show one.
    pub fn selected_volume(&self) -> Option<Arc<Volume>> {
        self.masks
            .of(self.settings.view.source)
            .and_then(|v| v.volume.clone())
    }

    /// Writes `volume` in every chosen format next to `stem` with the library's writer: a
    /// .npy of shape (T, H, W, d) as `stem.npy`, PNG slices as `stem_16bit_0.png …` (and
    /// `stem_8bit_…`), each with its volume sidecar; EXR is refused (volumes have no EXR).
    fn export_volume(
        &self,
        volume: &Volume,
        stem: &Path,
        formats: &[(Format, &'static str)],
    ) -> anyhow::Result<Vec<PathBuf>> {
        if formats.iter().any(|(f, _)| *f == Format::Exr) {
            anyhow::bail!(
                "a volume (T = {}) is written as .npy or PNG slices, not EXR: untick EXR",
                volume.frames()
            );
        }
        if volume.dim() > 4 && formats.iter().any(|(f, _)| *f != Format::Npy) {
            anyhow::bail!(
                "PNG slices hold at most 4 dimensions; this volume has d = {}; use .npy",
                volume.dim()
            );
        }
        let sidecar = self.volume_sidecar(volume);
        let mut written = Vec::new();
        for &(format, suffix) in formats {
            let mut name = stem.as_os_str().to_owned();
            name.push(suffix);
            let path = PathBuf::from(name);
            write_volume(
                &path,
                volume,
                format,
                &sidecar,
                self.settings.export.overwrite,
            )
            .map_err(|e| file_error("export to", &path, e))?;
            written.extend(volume_paths(&path, format, volume.frames()));
        }
        Ok(written)
    }

    /// The sidecar of the volume shown: for the annealed one the run's spec (the mask
    /// annealer's or the error volume's, only once its schedule has ended: before, no spec
    /// makes it) and statistics; for an imported one, none.
    fn volume_sidecar(&self, volume: &Volume) -> VolumeSidecar {
        let annealed = self.settings.view.source == MaskSource::Annealed;
        let status = self.anneal.status.as_ref().filter(|_| annealed);
        let ended = status.is_some_and(|s| s.state == RunState::Converged);
        let run = self.anneal.volume_spec.as_ref().filter(|_| ended);
        let stats = status.map(|s| VolumeStats {
            attempts: s.swaps_tried,
            accepted: s.swaps_accepted,
            energy: s.energy,
            temperature: s.temperature,
            progress: s.stats.progress,
            converged: ended,
            drift: s.drift,
        });
        let mut sidecar = VolumeSidecar::for_run(
            volume,
            run.and_then(|r| r.anneal()).copied(),
            stats,
            status.map(|s| s.anneal_seconds),
            "bluenoise explorer",
        );
        if let Some(error) = run.and_then(|r| r.error()) {
            sidecar.error_volume = Some(error.clone());
            sidecar.error_volume_version = Some(crate::sampling::ERROR_VOLUME_VERSION);
        }
        sidecar
    }

    /// Reads a mask written by this or another tool, or a volume (.npy of shape (T, H, W, d),
    /// or the PNG slice set `prefix_0.png …` of the slice given), and selects it in every
    /// view.
    pub fn import_from(&mut self, path: &Path) -> anyhow::Result<()> {
        let (mask, volume) =
            read_mask_or_volume(path).map_err(|e| file_error("import", path, e))?;
        let mut views = MaskViews::default();
        views.set_mask(Arc::new(mask), volume.map(Arc::new));
        self.masks.imported = Some(Imported {
            path: path.to_owned(),
            views,
        });
        self.settings.view.source = MaskSource::Imported;
        self.refresh_preview_mask();
        Ok(())
    }

    /// Runs [`Self::export_to`] and shows the outcome in the UI.
    pub fn export_and_report(&mut self, base: &Path) {
        match self.export_to(base) {
            Ok(files) => {
                let names: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
                self.say(Topic::Export, format!("wrote {}", names.join(", ")), false);
            }
            Err(e) => self.say(Topic::Export, format!("{e:#}"), true),
        }
    }

    /// Runs [`Self::import_from`] and shows its outcome (success or error) in the UI, in place
    /// of what the last import said; true if it imported.
    pub fn import_and_report(&mut self, path: &Path) -> bool {
        match self.import_from(path) {
            Ok(()) => {
                self.say(Topic::Import, format!("imported {}", path.display()), false);
                true
            }
            Err(e) => {
                self.say(Topic::Import, format!("{e:#}"), true);
                false
            }
        }
    }

    /// What the sidecar records. For the annealed mask: the library's sidecar of the run
    /// ([`Sidecar::for_run`], the CLI's too) from its description and statistics, with what
    /// was changed while it ran; for an imported mask, only where it came from.
    fn sidecar(&self, mask: &Mask) -> anyhow::Result<Sidecar> {
        let imported = self.settings.view.source == MaskSource::Imported;
        if let (Some(imported), true) = (&self.masks.imported, imported) {
            let mut sidecar = Sidecar::for_mask(mask);
            if let Some(a) = imported
                .views
                .analysis
                .as_ref()
                .filter(|a| std::ptr::eq(a.mask.as_ref(), mask))
            {
                sidecar.low_frequency_power =
                    a.dims.iter().map(|d| d.low_frequency_power).collect();
            }
            sidecar.extra.insert(
                "imported_from".into(),
                imported.path.display().to_string().into(),
            );
            sidecar
                .extra
                .insert("tool".into(), "bluenoise explorer".into());
            return Ok(sidecar);
        }
        let (Some(spec), Some(status)) = (&self.anneal.spec, &self.anneal.status) else {
            anyhow::bail!("there is no mask to export yet");
        };
        let mut edits = status.edits.clone();
        match status.state {
            RunState::Converged | RunState::Done => {}
            RunState::Running | RunState::Paused => edits.push(format!(
                "exported after {} swap attempts, before the schedule's end",
                status.swaps_tried
            )),
        }
        let run = RunRecord {
            stats: status.stats,
            accepted: status.swaps_accepted,
            seconds: status.anneal_seconds,
            tool: "bluenoise explorer".into(),
            edits,
        };
        let spec = GenerateSpec {
            params: status.params,
            ..*spec
        };
        Ok(Sidecar::for_run(mask, &spec, &run)?)
    }

    /// Opens a file dialog on the `file-dialog` thread; the answer arrives in
    /// `Explorer::poll_dialog`. Does nothing while one is open.
    pub fn open_dialog(&mut self, kind: DialogKind) {
        let ctx = self.ctx.clone();
        if let Err(e) = self.dialog.open(kind, move || ctx.request_repaint()) {
            self.say(
                topic(kind),
                format!("could not open a file dialog: {e:#}"),
                true,
            );
        }
    }

    /// Takes a dialog's answer if it has come.
    pub(super) fn poll_dialog(&mut self) {
        let answer = match self.dialog.poll() {
            None => return,
            Some(Ok(answer)) => answer,
            Some(Err((kind, why))) => {
                self.say(
                    topic(kind),
                    format!("the file dialog closed without an answer: {why}"),
                    true,
                );
                return;
            }
        };
        match (answer.kind, answer.outcome) {
            (_, DialogOutcome::Cancelled) => {}
            (kind, DialogOutcome::Unavailable) => {
                self.say(topic(kind), kind.no_dialog_message(), true)
            }
            (DialogKind::Export, DialogOutcome::Chosen(path)) => {
                self.settings.export.path = path.with_extension("").display().to_string();
                self.export_and_report(&path);
            }
            (DialogKind::Import, DialogOutcome::Chosen(path)) => {
                self.settings.import.path = path.display().to_string();
                self.import_and_report(&path);
            }
        }
    }

    /// Imports the first of the files dropped on the window; the status bar names the rest,
    /// which are ignored (one mask is compared at a time).
    pub fn import_dropped(&mut self, paths: &[PathBuf]) {
        let Some((first, rest)) = paths.split_first() else {
            return;
        };
        if self.import_and_report(first) && !rest.is_empty() {
            let names: Vec<String> = rest
                .iter()
                .map(|p| {
                    p.file_name()
                        .unwrap_or(p.as_os_str())
                        .to_string_lossy()
                        .into_owned()
                })
                .collect();
            let n = rest.len();
            let files = if n == 1 { "file" } else { "files" };
            self.say(
                Topic::Import,
                format!(
                    "imported only {}: {n} more dropped {files} ignored ({})",
                    first.display(),
                    names.join(", ")
                ),
                false,
            );
        }
    }
}

/// A mask, or a volume with its first slice: a .npy that is not a mask is read as a volume
/// (the mask's error is reported if it is neither); any other file that belongs to a slice set
/// of two or more slices (`prefix_<k>.<ext>`) is read as that set.
fn read_mask_or_volume(path: &Path) -> crate::Result<(Mask, Option<Volume>)> {
    let is_npy = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("npy"));
    if is_npy {
        return match read_mask(path) {
            Ok(mask) => Ok((mask, None)),
            Err(mask_error) => match read_volume_npy(path) {
                Ok(v) if v.frames() > 1 => Ok((v.slice(0), Some(v))),
                Ok(v) => Ok((v.slice(0), None)),
                Err(_) => Err(mask_error),
            },
        };
    }
    if slice_set(path, None).is_ok_and(|set| set.len() > 1) {
        let v = read_volume(path, None)?;
        return Ok((v.slice(0), Some(v)));
    }
    Ok((read_mask(path)?, None))
}

/// The topic a dialog's messages belong to.
fn topic(kind: DialogKind) -> Topic {
    match kind {
        DialogKind::Export => Topic::Export,
        DialogKind::Import => Topic::Import,
    }
}

/// A file error worded once: "could not import PATH: problem" (the library's file errors
/// already name their path; other errors get it as context).
fn file_error(action: &str, path: &Path, e: crate::Error) -> anyhow::Error {
    match e {
        crate::Error::File { path: p, problem } if p == path => {
            anyhow::anyhow!("could not {action} {}: {problem}", path.display())
        }
        other => {
            anyhow::Error::new(other).context(format!("could not {action} {}", path.display()))
        }
    }
}
