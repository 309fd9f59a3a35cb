//! The explorer's panels: each a function drawing one part of the window from [`Explorer`]
//! state (`super::explorer::Explorer`).

pub mod controls;
pub mod convergence_view;
pub mod keys_view;
pub mod mask_view;
pub mod plots;
pub mod preview_view;
pub mod spectrum_view;
