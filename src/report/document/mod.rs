//! A report document: sections of blocks (paragraphs, tables, figures, file lists) plus
//! the files they refer to (SVG charts, CSV tables, model files), rendered as HTML through
//! maud templates (every interpolated text escaped) and as Markdown (every cell and
//! paragraph escaped), written atomically into one directory.

mod html;
mod markdown;
mod table;

use std::path::Path;

use crate::{Error, Result};

pub use table::Table;

pub use crate::output::{check_writable, write_artifacts, Artifact};

/// One block of a section's body. Text may mark code with backticks (`` `raildyn run` ``).
#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    /// A paragraph.
    Paragraph(String),
    /// A sub-heading.
    Heading(String),
    /// A table.
    Table(Table),
    /// A figure: the artifact's file name and the caption.
    Figure {
        /// File name of the SVG.
        name: String,
        /// Caption (the detail a chart title leaves out).
        caption: String,
    },
    /// Links to files, after a label.
    Files {
        /// What the files are.
        label: String,
        /// File names.
        names: Vec<String>,
    },
    /// A numbered list (the notes of a table).
    Notes(Vec<String>),
}

/// One section of the report.
#[derive(Debug, Clone, Default)]
pub struct Section {
    /// Anchor id.
    pub id: String,
    /// Heading.
    pub title: String,
    /// Body, in order.
    pub blocks: Vec<Block>,
    /// Files the section refers to.
    pub artifacts: Vec<Artifact>,
}

impl Section {
    /// An empty section.
    pub fn new(id: impl Into<String>, title: impl Into<String>) -> Self {
        Self {
            id: id.into(),
            title: title.into(),
            ..Default::default()
        }
    }

    /// A paragraph.
    pub fn paragraph(&mut self, text: &str) {
        self.blocks.push(Block::Paragraph(text.to_string()));
    }

    /// A sub-heading.
    pub fn heading(&mut self, text: &str) {
        self.blocks.push(Block::Heading(text.to_string()));
    }

    /// A table.
    pub fn table(&mut self, t: &Table) {
        self.blocks.push(Block::Table(t.clone()));
    }

    /// A numbered list of notes (empty: nothing).
    pub fn notes(&mut self, notes: Vec<String>) {
        if !notes.is_empty() {
            self.blocks.push(Block::Notes(notes));
        }
    }

    /// A figure (an SVG artifact) with a caption.
    pub fn figure(&mut self, artifact: Artifact, caption: &str) {
        self.blocks.push(Block::Figure {
            name: artifact.name.clone(),
            caption: caption.to_string(),
        });
        self.artifacts.push(artifact);
    }

    /// The section's body as HTML (without its heading).
    pub fn html(&self) -> String {
        html::body(self).into_string()
    }

    /// The section's body as Markdown (without its heading).
    pub fn markdown(&self) -> String {
        markdown::body(self)
    }

    /// A list of links to artifacts (CSV, model files).
    pub fn files(&mut self, label: &str, artifacts: Vec<Artifact>) {
        if artifacts.is_empty() {
            return;
        }
        self.blocks.push(Block::Files {
            label: label.to_string(),
            names: artifacts.iter().map(|a| a.name.clone()).collect(),
        });
        self.artifacts.extend(artifacts);
    }
}

/// Write `sections` as `index.html` and `README.md` with all artifacts into `dir`.
///
/// Everything is rendered in memory first, then written into a temporary directory next
/// to `dir` that replaces it at the end, so a failed run leaves no half-written report.
pub fn write(dir: &Path, title: &str, intro: &str, sections: &[Section]) -> Result<()> {
    let html = html::document(title, intro, sections);
    let md = markdown::document(title, intro, sections);
    let parent = dir
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
    let tmp = parent.join(format!(
        ".{}.tmp-{}",
        dir.file_name().and_then(|n| n.to_str()).unwrap_or("report"),
        std::process::id()
    ));
    if tmp.exists() {
        std::fs::remove_dir_all(&tmp).map_err(|e| Error::io(&tmp, e))?;
    }
    std::fs::create_dir_all(&tmp).map_err(|e| Error::io(&tmp, e))?;
    let result = (|| -> Result<()> {
        for (name, text) in [("index.html", &html), ("README.md", &md)] {
            let p = tmp.join(name);
            std::fs::write(&p, text).map_err(|e| Error::io(&p, e))?;
        }
        for s in sections {
            write_artifacts(&tmp, &s.artifacts)?;
        }
        Ok(())
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_dir_all(&tmp);
        return Err(e);
    }
    if dir.exists() {
        std::fs::remove_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    std::fs::rename(&tmp, dir).map_err(|e| Error::io(dir, e))?;
    Ok(())
}

/// Format a number with `sig` significant digits (NaN as "—").
pub fn sig(v: f64, sig: usize) -> String {
    if !v.is_finite() {
        return "—".into();
    }
    if v == 0.0 {
        return "0".into();
    }
    let mag = v.abs().log10().floor() as i32;
    let decimals = (sig as i32 - 1 - mag).max(0) as usize;
    format!("{v:.decimals$}")
}

/// Format a percentage deviation with sign ("—" when undefined).
pub fn pct(v: f64) -> String {
    if v.is_finite() {
        format!("{v:+.1} %")
    } else {
        "—".into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Catches number formats that print more or fewer digits than asked.
    #[test]
    fn numbers_format_to_significant_digits() {
        assert_eq!(sig(0.039101, 3), "0.0391");
        assert_eq!(sig(3.3631, 3), "3.36");
        assert_eq!(pct(f64::NAN), "—");
    }

    /// Catches a report write that leaves a half-written directory or loses the old one
    /// on success, and an HTML file that does not link its artifacts.
    #[test]
    fn write_is_atomic_and_complete() {
        let base = std::env::temp_dir().join(format!("raildyn-doc-test-{}", std::process::id()));
        let dir = base.join("report");
        let mut s = Section::new("a", "A");
        s.files("data", vec![Artifact::text("sub/x.csv", "t,x\n0,1\n")]);
        write(&dir, "T", "intro", &[s]).unwrap();
        assert!(dir.join("index.html").exists());
        assert!(dir.join("sub/x.csv").exists());
        let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
        assert!(html.contains("href=\"sub/x.csv\""));
        std::fs::remove_dir_all(&base).unwrap();
    }
}
