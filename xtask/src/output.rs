//! Atomic file output: every file is written to a temporary file in its own directory and then
//! renamed over the target, so a reader never sees a truncated file.

use std::fs::{self, File};
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::Error;

/// The temporary sibling of `path`: `.{stem}.tmp{pid}.{ext}` in the same directory (the extension
/// is kept because the PNG encoder chooses the format from it).
fn temp_path(path: &Path) -> PathBuf {
    let stem = path
        .file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    let ext = path
        .extension()
        .map_or_else(String::new, |e| format!(".{}", e.to_string_lossy()));
    path.with_file_name(format!(".{stem}.tmp{}{ext}", std::process::id()))
}

/// Lets `write` create the file at a temporary path next to `path`, then renames it to `path`.
/// On failure the temporary file is removed and `path` is left as it was.
pub(crate) fn replace_with(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), Error>,
) -> Result<(), Error> {
    let tmp = temp_path(path);
    let result = write(&tmp).and_then(|()| fs::rename(&tmp, path).map_err(|e| Error::io(path, e)));
    if result.is_err() {
        // Best effort: the temporary file may not exist if `write` failed early.
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Writes `bytes` to `path` atomically.
pub(crate) fn write_bytes(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    replace_with(path, |tmp| {
        let mut file = File::create(tmp).map_err(|e| Error::io(tmp, e))?;
        file.write_all(bytes).map_err(|e| Error::io(tmp, e))?;
        file.sync_all().map_err(|e| Error::io(tmp, e))
    })
}

/// Creates `dir` and its parents if needed.
pub(crate) fn create_dir(dir: &Path) -> Result<(), Error> {
    fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))
}

/// A CSV document built in memory with the given header, written atomically by [`Csv::write`].
/// Floats are formatted with `{}` (the shortest representation that reads back to the same f64).
#[derive(Debug)]
pub(crate) struct Csv {
    writer: csv::Writer<Vec<u8>>,
}

impl Csv {
    /// A CSV document that starts with `header`.
    pub(crate) fn new(header: &[&str]) -> Result<Self, csv::Error> {
        let mut writer = csv::Writer::from_writer(Vec::new());
        writer.write_record(header)?;
        Ok(Self { writer })
    }

    /// Appends one record.
    pub(crate) fn row<I, T>(&mut self, fields: I) -> Result<(), csv::Error>
    where
        I: IntoIterator<Item = T>,
        T: AsRef<[u8]>,
    {
        self.writer.write_record(fields)
    }

    /// The encoded document.
    pub(crate) fn into_bytes(self) -> Result<Vec<u8>, csv::Error> {
        self.writer
            .into_inner()
            .map_err(|e| csv::Error::from(e.into_error()))
    }

    /// Writes the document to `path` atomically.
    pub(crate) fn write(self, path: &Path) -> Result<(), Error> {
        let bytes = self.into_bytes().map_err(|e| Error::Encode {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        write_bytes(path, &bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("xtask-output-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn temp_path_keeps_directory_and_extension() {
        let tmp = temp_path(Path::new("/a/b/fig09_tracking.png"));
        assert_eq!(tmp.parent(), Some(Path::new("/a/b")));
        assert_eq!(tmp.extension().unwrap(), "png");
        assert!(
            tmp.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with(".fig09_tracking.tmp")
        );
    }

    #[test]
    fn a_failed_write_leaves_the_old_file_and_no_temporary() {
        let dir = scratch("fail");
        let target = dir.join("data.csv");
        write_bytes(&target, b"old\n").unwrap();
        let err = replace_with(&target, |tmp| {
            fs::write(tmp, b"half").unwrap();
            Err(Error::Data("boom".into()))
        })
        .unwrap_err();
        assert_eq!(err.to_string(), "bad figure data: boom");
        assert_eq!(fs::read(&target).unwrap(), b"old\n");
        let names: Vec<_> = fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("data.csv")]);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn csv_formats_floats_with_full_precision() {
        let mut csv = Csv::new(&["a", "b"]).unwrap();
        let x = 0.1_f64 + 0.2;
        csv.row([format!("{x}"), String::new()]).unwrap();
        let text = String::from_utf8(csv.into_bytes().unwrap()).unwrap();
        assert_eq!(text, "a,b\n0.30000000000000004,\n");
        let back: f64 = text
            .lines()
            .nth(1)
            .unwrap()
            .split(',')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert_eq!(back.to_bits(), x.to_bits());
    }
}
