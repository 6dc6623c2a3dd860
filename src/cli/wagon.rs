//! Shared flags of the wagon commands: which model, which seed table.

use std::path::PathBuf;

use crate::analysis::LoadCase;
use crate::error::{InputError, InputErrors};
use crate::model::flexible_frame::Frame;
use crate::model::{self, Model};
use crate::seed::{SlantTable, TABLE_4_1, TABLE_4_2};

/// The seed's slant table of a load case (Table 4.1 tare, Table 4.2 laden).
pub fn seed_table(load: LoadCase) -> &'static SlantTable {
    match load {
        LoadCase::Tare => &TABLE_4_1,
        LoadCase::Laden => &TABLE_4_2,
    }
}

/// Bogie frame of the embedded wagon.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FrameArg {
    /// One rigid body per frame (the default wagon).
    Rigid,
    /// Two side beams joined by the transom's torsion (`docs/wagon.md` §8).
    Flexible,
}

/// The flags shared by the wagon commands.
#[derive(Debug, clap::Args)]
pub struct WagonArgs {
    /// Load case of the embedded wagon, and the seed table compared with (4.1 tare, 4.2
    /// laden). With --model the file's wagon runs: `slant` compares it with this load's
    /// table, `static` with the table its weight matches.
    #[arg(long, value_enum, default_value = "tare")]
    pub load: LoadCase,
    /// Wagon model file instead of the embedded Y25.
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// Bogie frame of the embedded wagon: rigid, or flexible in torsion (two side beams
    /// joined by the transom, docs/wagon.md §8).
    #[arg(long, value_enum, default_value = "rigid")]
    pub frame: FrameArg,
    /// Twist stiffness of the flexible frame about x [N·m/rad] (moment per relative roll of
    /// its ends at the axle-box seats; default the section estimate, 8.59e6).
    #[arg(
        long = "frame-torsion",
        value_name = "N_M_RAD",
        allow_negative_numbers = true
    )]
    pub frame_torsion: Option<f64>,
}

impl WagonArgs {
    /// The model these flags name.
    pub fn load_model(&self) -> Result<Model, InputErrors> {
        if self.model.is_none() {
            return model::flexible_frame::y25(self.load.name(), self.frame());
        }
        if self.frame == FrameArg::Flexible || self.frame_torsion.is_some() {
            return Err(InputErrors(vec![InputError::new(
                "<command line>",
                "--frame",
                "applies to the embedded wagon only: with --model, give a model file whose frames are split (models/y25_tare_flex.toml shows how)",
            )]));
        }
        load_wagon(self.model.as_ref(), self.load)
    }

    /// The frame these flags name (`--frame-torsion` implies the flexible frame).
    pub fn frame(&self) -> Frame {
        match (self.frame, self.frame_torsion) {
            (FrameArg::Rigid, None) => Frame::Rigid,
            (_, k) => Frame::Flexible { twist_stiffness: k },
        }
    }
}

/// The model: a user file, or the embedded Y25 wagon of the load case.
pub fn load_wagon(path: Option<&PathBuf>, load: LoadCase) -> Result<Model, InputErrors> {
    match path {
        Some(p) => {
            let m = model::load(p)?;
            if m.spec.wheelset.is_empty() {
                return Err(InputErrors(vec![InputError::new(
                    &m.source,
                    "wheelset",
                    "the model has no [[wheelset]]: it cannot stand on the rig",
                )]));
            }
            Ok(m)
        }
        None => model::embedded(&format!("y25_{}", load.name())),
    }
}
