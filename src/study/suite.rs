//! # Suites: several studies, one report
//!
//! Owns suite files (`analysis.kind = "suite"`, `[suite] studies = [...]`,
//! paths relative to the suite file): which member files to run, into
//! `results/<suite>/<member>/`.

use super::document::Document;
use super::error::{ErrorKind, StudyError};
use super::schema::RawSuiteFile;
use std::path::{Path, PathBuf};

/// A suite: several study files run into one folder with one report.
#[derive(Debug, Clone, PartialEq)]
pub struct Suite {
    /// Suite name (`name`, or the file stem): the output folder.
    pub name: String,
    /// The suite file.
    pub file: String,
    /// The member study files.
    pub studies: Vec<PathBuf>,
}

/// Whether a document declares `analysis.kind = "suite"`.
pub fn is_suite(doc: &Document) -> bool {
    doc.lookup("analysis.kind")
        .and_then(|k| k.as_str())
        .is_some_and(|k| k == "suite")
}

impl Suite {
    /// The suite in `path`, or None when the file is an ordinary study.
    pub fn load(path: &Path) -> Result<Option<Suite>, StudyError> {
        let doc = Document::load(path)?;
        if !is_suite(&doc) {
            return Ok(None);
        }
        Self::from_document(&doc).map(Some)
    }

    /// The suite of a document that declares `analysis.kind = "suite"`.
    pub fn from_document(doc: &Document) -> Result<Suite, StudyError> {
        let raw: RawSuiteFile = doc.section("")?;
        debug_assert_eq!(
            raw.analysis.kind.as_deref(),
            Some("suite"),
            "checked by is_suite"
        );
        let path = Path::new(doc.file());
        let dir = path.parent().unwrap_or(Path::new("."));
        let studies: Vec<PathBuf> = raw.suite.studies.iter().map(|s| dir.join(s)).collect();
        if studies.is_empty() {
            return Err(doc.error(
                "suite.studies",
                ErrorKind::Invalid("the list is empty; name at least one study file".into()),
            ));
        }
        for s in &studies {
            if !s.is_file() {
                return Err(doc.error(
                    "suite.studies",
                    ErrorKind::Invalid(format!("`{}` is not a file", s.display())),
                ));
            }
        }
        let name = raw.name.unwrap_or_else(|| {
            path.file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "suite".into())
        });
        Ok(Suite {
            name,
            file: doc.file().to_string(),
            studies,
        })
    }
}
