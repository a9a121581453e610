//! Parsing a scene file and, depth first, the files it `include`s: each file is read once per
//! include, its text kept for messages; include cycles and too deep nesting are errors at the
//! `include` entry.

use super::loader::Loader;
use super::source::{read_text, yaml_message, Source};
use super::spec::SceneFile;
use crate::format::LoadError;
use std::path::PathBuf;
use std::sync::Arc;

impl Loader {
    /// Parses a file and, depth first, the files it includes. Returns its source index.
    pub(super) fn parse(
        &mut self,
        text: String,
        path: PathBuf,
        stack: &mut Vec<PathBuf>,
    ) -> Result<usize, LoadError> {
        let index = self.sources.len();
        Arc::make_mut(&mut self.sources).push(Source { path, text });
        let source = &self.sources[index];
        // Scenes are data, not configuration: converted SPD scenes hold millions of nodes. The
        // file is already in memory, so only nesting (which recursion follows) stays limited.
        let options = serde_saphyr::options! {
            budget: serde_saphyr::budget! {
                max_depth: crate::limits::MAX_YAML_DEPTH,
                max_events: usize::MAX,
                max_nodes: usize::MAX,
                max_total_scalar_bytes: usize::MAX,
            },
        };
        let file: SceneFile = if source.text.trim().is_empty() {
            return Err(LoadError::File {
                path: source.path.clone(),
                message: "empty file: expected a scene (camera, lights and objects)".into(),
            });
        } else {
            serde_saphyr::from_str_with_options(&source.text, options).map_err(|e| {
                let (line, column) = e
                    .location()
                    .map_or((1, 1), |l| (l.line() as usize, l.column() as usize));
                source.error(line.max(1), column.max(1), yaml_message(&e))
            })?
        };
        let canonical = source
            .path
            .canonicalize()
            .unwrap_or_else(|_| source.path.clone());
        stack.push(canonical);
        for include in &file.include {
            let source = &self.sources[index];
            let path = source.directory().join(&include.value);
            let canonical = path.canonicalize().unwrap_or_else(|_| path.clone());
            if stack.contains(&canonical) {
                return Err(source.error_at(
                    include,
                    format!(
                        "include cycle: {} includes itself (through {})",
                        path.display(),
                        stack
                            .iter()
                            .map(|p| p.display().to_string())
                            .collect::<Vec<_>>()
                            .join(" -> ")
                    ),
                ));
            }
            if stack.len() >= crate::limits::MAX_INCLUDE_DEPTH {
                return Err(source.error_at(
                    include,
                    format!(
                        "includes nest too deeply: more than MAX_INCLUDE_DEPTH = {} files include one another",
                        crate::limits::MAX_INCLUDE_DEPTH
                    ),
                ));
            }
            let text = read_text(&path, Some((source, include.line, include.column)))?;
            self.parse(text, path, stack)?;
        }
        stack.pop();
        self.files.push((index, file));
        Ok(index)
    }
}
