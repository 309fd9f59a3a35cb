//! The side panel: energy parameters, generation settings, import and export.

use eframe::egui;
use egui::{ComboBox, DragValue, Response, Slider, Ui, Widget};

use super::super::dialog::DialogKind;
use super::super::settings::{
    ExportSettings, ImportSettings, MethodChoice, ProposalChoice, RunSettings, ScheduleChoice,
    VolumeEnergyChoice,
};
use super::Action;
use crate::mask::{
    Init, ValueMoves, MAX_DIM, MAX_LOCAL_RADIUS, MAX_SIGMA, MAX_THREADS, MAX_VAC_PIXELS,
};

/// Schedule lengths offered, in swap attempts per pixel.
const SCHEDULE_LENGTHS: [f64; 8] = [8.0, 16.0, 32.0, 64.0, 128.0, 256.0, 512.0, 1024.0];

/// The button that switches a d = 1 run to its best measured method.
const FASTEST_D1: &str = "Use the best d = 1 method";

/// The button that switches a d ≥ 2 run to the best method of short runs.
const FASTEST_SHORT: &str = "Use the fastest short-run method";

/// Mask sides offered.
const SIDES: [usize; 7] = [16, 32, 64, 128, 256, 512, 1024];

/// A widget after a label it is tied to (so screen readers and tests find it by the label).
pub fn labelled(ui: &mut Ui, label: &str, widget: impl Widget) -> Response {
    ui.horizontal(|ui| {
        let l = ui.label(label);
        ui.add(widget).labelled_by(l.id)
    })
    .inner
}

/// A text setting committed when its field loses focus (Enter too), so that a half-typed
/// value never restarts the run.
fn committed_text(ui: &mut Ui, label: &str, value: &mut String, hint: &str) {
    let id = ui.scope_id().with(("committed", label));
    let mut text = ui
        .data_mut(|d| d.get_temp::<String>(id))
        .unwrap_or_else(|| value.clone());
    let response = labelled(
        ui,
        label,
        egui::TextEdit::singleline(&mut text).desired_width(110.0),
    )
    .on_hover_text(hint);
    if response.lost_focus() {
        *value = text.trim().to_owned();
        ui.data_mut(|d| d.remove::<String>(id));
    } else if response.has_focus() {
        ui.data_mut(|d| d.insert_temp(id, text));
    }
}

/// A volume's energy: the paper's with σ_t, the filter energy's filters and combination, or the
/// error energy's accumulation filter.
fn volume_energy(ui: &mut Ui, r: &mut RunSettings) {
    ComboBox::from_label("Volume energy")
        .selected_text(r.volume_energy.label())
        .show_ui(ui, |ui| {
            for e in VolumeEnergyChoice::ALL {
                ui.selectable_value(&mut r.volume_energy, e, e.label());
            }
        });
    match r.volume_energy {
        VolumeEnergyChoice::Paper => {
            ui.add(
                Slider::new(&mut r.sigma_time, 0.1..=64.0)
                    .logarithmic(true)
                    .max_decimals(3)
                    .text("σ_t"),
            )
            .on_hover_text("Kernel width over time, in frames (with σ_i and σ_s above)");
        }
        VolumeEnergyChoice::Filter => {
            committed_text(
                ui,
                "Spatial filter",
                &mut r.spatial_filter,
                "gauss:σ, box:n or binomial:n (Enter to apply)",
            );
            committed_text(
                ui,
                "Temporal filter",
                &mut r.temporal_filter,
                "ema:α, gauss:σ, box:n or binomial:n (Enter to apply)",
            );
            committed_text(
                ui,
                "Combine",
                &mut r.combine,
                "separate:w (w·spatial + (1 − w)·temporal) or product (Enter to apply)",
            );
        }
        VolumeEnergyChoice::Error => {
            committed_text(
                ui,
                "Accumulated by",
                &mut r.accumulate_filter,
                "the filter the frames are accumulated with: ema:α (TAA), box:n, gauss:σ or \
                 binomial:n (Enter to apply)",
            );
            ui.small(
                "Every pixel walks a lattice over the frames; the mask is arranged on the \
                 error of the frames at 1 spp under this filter.",
            );
        }
    }
}

/// The energy's σ's (clamped to what the library takes) and sample distance.
fn energy_settings(ui: &mut Ui, r: &mut RunSettings) {
    ui.add(
        Slider::new(&mut r.sigma_image, 0.05..=1000.0)
            .logarithmic(true)
            .max_decimals(4)
            .text("σ_i"),
    )
    .on_hover_text("Image-space kernel width in pixels (paper: 2.1). Type a value in the box.");
    ui.add(
        Slider::new(&mut r.sigma_sample, 1e-4..=1000.0)
            .logarithmic(true)
            .max_decimals(5)
            .text("σ_s"),
    )
    .on_hover_text("Sample-space kernel width (paper: 1). Type a value in the box.");
    r.sigma_image = r.sigma_image.clamp(0.05, MAX_SIGMA);
    r.sigma_sample = r.sigma_sample.clamp(1e-4, MAX_SIGMA);
    ui.checkbox(&mut r.toroidal_samples, "Wrapped sample distance");
    ui.small("Changing σ continues from the current mask.");
}

/// The mask's size, frames (with a volume's energy), d, seed and method (void-and-cluster
/// offered for d = 1 only, `dim` being the next run's d).
fn mask_settings(ui: &mut Ui, r: &mut RunSettings, dim: usize) {
    ComboBox::from_label("Width")
        .selected_text(r.width.to_string())
        .show_ui(ui, |ui| {
            for s in SIDES {
                ui.selectable_value(&mut r.width, s, s.to_string());
            }
        });
    ComboBox::from_label("Height")
        .selected_text(r.height.to_string())
        .show_ui(ui, |ui| {
            for s in SIDES {
                ui.selectable_value(&mut r.height, s, s.to_string());
            }
        });
    labelled(
        ui,
        "Frames (T)",
        DragValue::new(&mut r.frames).range(1..=crate::mask::MAX_FRAMES),
    )
    .on_hover_text(
        "Slices of a spatiotemporal volume, annealed together (1: one 2-D mask). The \
         mask view then shows a frame, the spectrum view the temporal spectrum",
    );
    if r.frames > 1 {
        volume_energy(ui, r);
    }
    ui.checkbox(&mut r.dim_from_scene, "d from the scene");
    if !r.dim_from_scene {
        labelled(ui, "d", DragValue::new(&mut r.dim).range(1..=MAX_DIM));
    }
    labelled(ui, "Seed", DragValue::new(&mut r.seed));
    ComboBox::from_label("Method")
        .selected_text(r.method.label())
        .show_ui(ui, |ui| {
            for m in MethodChoice::ALL {
                // The library's void-and-cluster makes d = 1 masks only.
                let offered = m != MethodChoice::VoidAndCluster || dim == 1;
                ui.add_enabled_ui(offered, |ui| {
                    ui.selectable_value(&mut r.method, m, m.label())
                        .on_disabled_hover_text("void-and-cluster makes d = 1 masks");
                });
            }
        });
}

/// The annealer's settings: proposal (and its radius), value moves, threads, schedule, its
/// length and the start.
fn anneal_settings(ui: &mut Ui, r: &mut RunSettings) {
    ComboBox::from_label("Proposal")
        .selected_text(r.proposal.label())
        .show_ui(ui, |ui| {
            for p in ProposalChoice::ALL {
                ui.selectable_value(&mut r.proposal, p, p.label());
            }
        });
    if r.proposal == ProposalChoice::Local {
        labelled(
            ui,
            "Radius",
            DragValue::new(&mut r.local_radius)
                .range(1..=MAX_LOCAL_RADIUS)
                .suffix(" px"),
        );
    }
    ui.add(Slider::new(&mut r.value_fraction, 0.0..=1.0).text("Value moves"))
        .on_hover_text(
            "Share of swap attempts whose partner holds one of the nearest values, anywhere \
             in the mask (0 = local partners only). Far faster convergence (BENCHMARKS.md).",
        );
    labelled(
        ui,
        "Threads",
        DragValue::new(&mut r.threads).range(1..=MAX_THREADS),
    )
    .on_hover_text(
        "2 (as the CLI) tiles the local swaps; any count ≥ 2 gives the same mask, 1 the \
         sequential annealer's",
    );
    ComboBox::from_label("Schedule")
        .selected_text(r.schedule.label())
        .show_ui(ui, |ui| {
            for s in ScheduleChoice::ALL {
                ui.selectable_value(&mut r.schedule, s, s.label());
            }
        });
    ComboBox::from_label("Schedule length")
        .selected_text(format!("{} swaps / pixel", r.swaps_per_pixel))
        .show_ui(ui, |ui| {
            for n in SCHEDULE_LENGTHS {
                ui.selectable_value(&mut r.swaps_per_pixel, n, format!("{n} swaps / pixel"));
            }
        });
    ComboBox::from_label("Start")
        .selected_text(r.init.to_string())
        .show_ui(ui, |ui| {
            for i in [Init::Stratified, Init::Ordered, Init::White] {
                ui.selectable_value(&mut r.init, i, i.to_string());
            }
        });
}

/// The buttons that switch an annealing run to the best measured method: for d = 1, and for
/// short runs at d ≥ 2 (`dim` being the next run's d); each shown only where the mask fits
/// void-and-cluster's limit and the run does not use that method already.
fn best_method_buttons(ui: &mut Ui, r: &mut RunSettings, dim: usize) {
    let greedy_ordered = (r.init, r.schedule) == (Init::Ordered, ScheduleChoice::Greedy);
    let fits = r.width * r.height <= MAX_VAC_PIXELS;
    let offer_d1 = dim == 1 && fits && !(greedy_ordered && r.value_fraction == 0.0);
    let offer_short = dim >= 2 && fits && !(greedy_ordered && r.value_fraction > 0.0);
    if offer_d1
        && ui
            .button(FASTEST_D1)
            .on_hover_text(
                "Ordered start and 32 greedy local swaps per pixel: in under 0.1 s at \
                 64×64, the energy of an anneal 100× longer with a tenth of its \
                 low-frequency power (BENCHMARKS.md)",
            )
            .clicked()
    {
        r.init = Init::Ordered;
        r.schedule = ScheduleChoice::Greedy;
        r.swaps_per_pixel = 32.0;
        r.value_fraction = 0.0;
    }
    if offer_short
        && ui
            .button(FASTEST_SHORT)
            .on_hover_text(
                "Ordered start, greedy swaps and value moves: the best masks of short runs \
                 (128×128 d = 2 at 64 swaps per pixel: lower energy and less low-frequency \
                 power than annealing, BENCHMARKS.md); annealing keeps improving on long \
                 schedules",
            )
            .clicked()
    {
        r.init = Init::Ordered;
        r.schedule = ScheduleChoice::Greedy;
        if r.value_fraction == 0.0 {
            r.value_fraction = ValueMoves::default().fraction;
        }
    }
}

/// The settings side panel: writes the run, export and import settings; asks for the run to
/// follow a changed run setting, and for exports and imports.
pub struct SidePanel<'a> {
    /// What the annealer builds.
    pub run: &'a mut RunSettings,
    /// Export choices and path.
    pub export: &'a mut ExportSettings,
    /// The import path.
    pub import: &'a mut ImportSettings,
    /// The sample dimension of the next run (the scene's unless set), which decides the
    /// methods offered.
    pub dim: usize,
    /// What the panel asks for.
    pub actions: &'a mut Vec<Action>,
}

impl SidePanel<'_> {
    /// Draws the panel.
    pub fn ui(&mut self, ui: &mut Ui) {
        let before = self.run.clone();
        self.run_settings(ui);
        if *self.run != before {
            self.actions.push(Action::ApplySettings);
        }
        ui.separator();
        self.files_section(ui);
    }

    /// The run's settings, one group after another: the energy, the mask, and the chosen
    /// method's own settings.
    fn run_settings(&mut self, ui: &mut Ui) {
        let dim = self.dim;
        ui.heading("Energy");
        let r = &mut *self.run;
        energy_settings(ui, r);
        ui.separator();
        ui.heading("Mask");
        mask_settings(ui, r, dim);
        match r.method {
            MethodChoice::Anneal => {
                anneal_settings(ui, r);
                best_method_buttons(ui, r, dim);
            }
            MethodChoice::VoidAndCluster => {
                labelled(
                    ui,
                    "Filter σ",
                    DragValue::new(&mut r.vac_sigma)
                        .range(0.5..=8.0)
                        .speed(0.01),
                );
            }
            MethodChoice::White => {}
        }
    }

    fn files_section(&mut self, ui: &mut Ui) {
        ui.heading("Files");
        let e = &mut *self.export;
        ui.horizontal_wrapped(|ui| {
            ui.checkbox(&mut e.npy, ".npy");
            ui.checkbox(&mut e.png16, "PNG 16");
            ui.checkbox(&mut e.png8, "PNG 8");
            ui.checkbox(&mut e.exr, "EXR");
        });
        ui.checkbox(&mut e.overwrite, "Replace existing files");
        let path_label = ui.label("Export path");
        ui.add(egui::TextEdit::singleline(&mut e.path).hint_text("folder/name (no extension)"))
            .labelled_by(path_label.id);
        ui.horizontal(|ui| {
            let path = self.export.path.trim().to_owned();
            if ui
                .add_enabled(!path.is_empty(), egui::Button::new("Export to path"))
                .clicked()
            {
                self.actions.push(Action::Export(path.into()));
            }
            if ui.button("Export…").clicked() {
                self.actions.push(Action::OpenDialog(DialogKind::Export));
            }
        });
        ui.separator();
        let path_label = ui.label("Import path");
        let field = ui
            .add(
                egui::TextEdit::singleline(&mut self.import.path)
                    .hint_text("folder/mask.npy, .png or .exr"),
            )
            .labelled_by(path_label.id)
            .on_hover_text("Type a mask's path and press Enter, or drop the file on the window");
        let entered = field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
        ui.horizontal(|ui| {
            let path = self.import.path.trim().to_owned();
            let clicked = ui
                .add_enabled(!path.is_empty(), egui::Button::new("Import from path"))
                .on_hover_text(".npy, 16/8-bit PNG or EXR, from any tool")
                .clicked();
            if (clicked || entered) && !path.is_empty() {
                self.actions.push(Action::Import(path.into()));
            }
            if ui
                .button("Import mask…")
                .on_hover_text("Choose a file in a dialog (or drop it on the window)")
                .clicked()
            {
                self.actions.push(Action::OpenDialog(DialogKind::Import));
            }
        });
    }
}
