//! Analyses: each turns a model (and settings) into plain-data results.

pub mod axlebox;
pub mod curving;
pub mod curving_study;
pub mod eigen;
pub mod frame_sweep;
pub mod frame_torsion;
pub mod load_case;
pub mod post;
pub mod programme;
pub mod running;
pub mod slant;
pub mod stability;
pub mod stability_study;
pub mod statics;
pub mod study_file;
pub mod sweep;
pub mod track_statics;
pub mod twist_derailment;

pub use load_case::LoadCase;
