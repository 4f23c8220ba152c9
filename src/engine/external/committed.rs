//! The committed inputs of every verification case (`liggghts_inputs/NAME/`,
//! `yade_scripts/NAME/` for `verification/cases/NAME.toml`): what `demx gen --update` writes
//! and `demx gen --check` compares with what the generators write now, the same for every
//! engine. A case the engine cannot express, or whose run would not be comparable, has its
//! reasons in the engine's [`Translator::REFUSAL_FILE`].

use std::path::{Path, PathBuf};

use crate::case::Case;
use crate::error::{Error, Result};

use super::{Inputs, Translator};

/// The files `demx gen` writes for the case file `path`: the generator's files and, when its
/// run would not be comparable, the refusal file with one line per reason; or, for a case the
/// engine cannot express, the refusal file alone with the first refusal, the one `demx gen`
/// reports (without the case's path, so the file does not depend on where it is run).
pub fn expected<T: Translator>(t: &T, path: &Path) -> Result<Vec<(String, Vec<u8>)>> {
    let case = Case::load(path)?;
    let unsupported = t.unsupported(&case);
    let (mut files, reasons): (Vec<_>, Vec<String>) = if unsupported.is_empty() {
        let inputs = t.generate(&case, None, super::Purpose::Full)?;
        let reasons = inputs.not_comparable().to_vec();
        (inputs.files().to_vec(), reasons)
    } else {
        (Vec::new(), vec![unsupported[0].to_string()])
    };
    if !reasons.is_empty() {
        let text: String = reasons
            .iter()
            .map(|r| format!("{}{r}\n", T::REFUSAL_PREFIX))
            .collect();
        files.push((T::REFUSAL_FILE.to_string(), text.into_bytes()));
    }
    Ok(files)
}

/// The case files of `cases/`, sorted.
fn case_files(cases: &Path) -> Result<Vec<PathBuf>> {
    let mut tomls: Vec<_> = std::fs::read_dir(cases)
        .map_err(|e| Error::io(cases, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    tomls.sort();
    Ok(tomls)
}

fn stem(path: &Path) -> String {
    path.file_stem()
        .unwrap_or_default()
        .to_string_lossy()
        .to_string()
}

/// Writes `inputs/NAME/` for every `cases/NAME.toml` (what `demx gen --check` expects).
pub fn write<T: Translator>(t: &T, cases: &Path, inputs: &Path) -> Result<()> {
    for case in case_files(cases)? {
        let dir = inputs.join(stem(&case));
        let files = expected(t, &case)?;
        // Start the case's folder afresh, so no stale file of an earlier generator stays behind.
        if dir.exists() {
            std::fs::remove_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        }
        std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        for (f, bytes) in files {
            let p = dir.join(f);
            std::fs::write(&p, bytes).map_err(|e| Error::io(&p, e))?;
        }
    }
    Ok(())
}

/// Compares `inputs/NAME/` with what the generator writes for every `cases/NAME.toml`; one line
/// per difference (empty: all match).
pub fn check<T: Translator>(t: &T, cases: &Path, inputs: &Path) -> Result<Vec<String>> {
    let mut diffs = Vec::new();
    for case in &case_files(cases)? {
        let name = stem(case);
        let dir = inputs.join(&name);
        let files = expected(t, case)?;
        for (f, bytes) in &files {
            match std::fs::read(dir.join(f)) {
                Ok(b) if &b == bytes => {}
                Ok(_) => diffs.push(format!("{name}/{f}: differs")),
                Err(_) => diffs.push(format!("{name}/{f}: missing")),
            }
        }
        if let Ok(rd) = std::fs::read_dir(&dir) {
            for e in rd.flatten() {
                let f = e.file_name().to_string_lossy().to_string();
                if !files.iter().any(|(n, _)| *n == f) {
                    diffs.push(format!("{name}/{f}: not written by the generator"));
                }
            }
        }
    }
    Ok(diffs)
}
