//! Hostile and broken archives: each is refused with an error naming the
//! archive and the culprit entry, and nothing is written anywhere.

// Test code: an unwrap that fails is the test failing (clippy.toml allows it in #[test]
// functions; this covers the helpers).
#![allow(clippy::unwrap_used)]

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use cosim_runner::import::archive::{extract, ArchiveError, ExtractLimits, RejectReason};
use zip::write::SimpleFileOptions;

const MD: &[u8] = b"<fmiModelDescription fmiVersion=\"2.0\"/>";

enum Entry<'a> {
    File(&'a str, &'a [u8]),
    Symlink(&'a str, &'a str),
    Mode(&'a str, u32),
}

fn build(dir: &Path, name: &str, entries: &[Entry<'_>]) -> PathBuf {
    let path = dir.join(name);
    let mut zip = zip::ZipWriter::new(fs::File::create(&path).unwrap());
    for entry in entries {
        match entry {
            Entry::File(name, data) => {
                zip.start_file(*name, SimpleFileOptions::default()).unwrap();
                zip.write_all(data).unwrap();
            }
            Entry::Symlink(name, target) => {
                zip.add_symlink(*name, *target, SimpleFileOptions::default())
                    .unwrap();
            }
            Entry::Mode(name, mode) => {
                let options = SimpleFileOptions::default().external_attributes(*mode << 16);
                zip.start_file(*name, options).unwrap();
            }
        }
    }
    zip.finish().unwrap();
    path
}

/// A work folder with the archive and an (initially empty) extraction parent.
struct Work {
    dir: tempfile::TempDir,
    parent: PathBuf,
}

fn work() -> Work {
    let dir = tempfile::tempdir().unwrap();
    let parent = dir.path().join("extract");
    fs::create_dir(&parent).unwrap();
    Work { dir, parent }
}

impl Work {
    fn extract(&self, archive: &Path, limits: &ExtractLimits) -> Result<PathBuf, ArchiveError> {
        extract(archive, Some(&self.parent), limits).map(|e| e.dir().to_path_buf())
    }

    /// Every path below the work folder, except the archives themselves.
    fn written(&self) -> Vec<PathBuf> {
        let mut found = Vec::new();
        let mut stack = vec![self.dir.path().to_path_buf()];
        while let Some(dir) = stack.pop() {
            for entry in fs::read_dir(&dir).unwrap() {
                let path = entry.unwrap().path();
                if path.is_dir() {
                    stack.push(path.clone());
                }
                if path.extension().is_none_or(|e| e != "fmu") && path != self.parent {
                    found.push(path);
                }
            }
        }
        found
    }
}

fn assert_rejected(err: ArchiveError, archive: &Path, culprit: &str, expected: RejectReason) {
    let text = err.to_string();
    match err {
        ArchiveError::Rejected {
            archive: a,
            entry,
            reason,
        } => {
            assert_eq!(a, archive);
            assert_eq!(entry, culprit);
            assert_eq!(reason, expected);
        }
        other => panic!("expected a rejected entry, got: {other}"),
    }
    assert!(text.contains(&archive.display().to_string()), "{text}");
    assert!(text.contains(culprit), "{text}");
}

#[test]
fn a_valid_archive_is_extracted_and_removed_on_drop() {
    let w = work();
    let archive = build(
        w.dir.path(),
        "ok.fmu",
        &[
            Entry::File("modelDescription.xml", MD),
            Entry::File("binaries/linux64/m.so", b"\x7fELF"),
            Entry::File("resources/./a//b.txt", b"b"),
        ],
    );
    let extracted = extract(&archive, Some(&w.parent), &ExtractLimits::default()).unwrap();
    assert_eq!(extracted.archive(), archive);
    assert_eq!(
        fs::read(extracted.dir().join("modelDescription.xml")).unwrap(),
        MD
    );
    assert_eq!(
        fs::read(extracted.dir().join("resources/a/b.txt")).unwrap(),
        b"b"
    );
    assert!(extracted.dir().starts_with(&w.parent));
    drop(extracted);
    assert!(w.written().is_empty(), "{:?}", w.written());
}

#[test]
fn parent_traversal_is_rejected() {
    let w = work();
    let archive = build(
        w.dir.path(),
        "dotdot.fmu",
        &[
            Entry::File("modelDescription.xml", MD),
            Entry::File("resources/../../evil", b"x"),
        ],
    );
    let err = w.extract(&archive, &ExtractLimits::default()).unwrap_err();
    assert_rejected(
        err,
        &archive,
        "resources/../../evil",
        RejectReason::ParentComponent,
    );
    assert!(w.written().is_empty(), "{:?}", w.written());
    assert!(!w.dir.path().join("evil").exists());
}

#[test]
fn absolute_paths_are_rejected() {
    let w = work();
    let target = w.dir.path().join("abs-target");
    let name = target.to_str().unwrap().to_owned();
    let archive = build(
        w.dir.path(),
        "abs.fmu",
        &[
            Entry::File("modelDescription.xml", MD),
            Entry::File(&name, b"x"),
        ],
    );
    let err = w.extract(&archive, &ExtractLimits::default()).unwrap_err();
    assert_rejected(err, &archive, &name, RejectReason::AbsolutePath);
    assert!(!target.exists());
    assert!(w.written().is_empty());
}

#[test]
fn backslashes_and_drive_prefixes_are_rejected() {
    let w = work();
    for (name, reason) in [
        ("..\\evil", RejectReason::Backslash),
        ("resources\\x", RejectReason::Backslash),
        ("C:/evil", RejectReason::DrivePrefix),
    ] {
        let archive = build(
            w.dir.path(),
            "tricks.fmu",
            &[
                Entry::File("modelDescription.xml", MD),
                Entry::File(name, b"x"),
            ],
        );
        let err = w.extract(&archive, &ExtractLimits::default()).unwrap_err();
        assert_rejected(err, &archive, name, reason);
    }
    assert!(w.written().is_empty(), "{:?}", w.written());
}

#[test]
fn symlinks_and_special_files_are_rejected() {
    let w = work();
    let archive = build(
        w.dir.path(),
        "link.fmu",
        &[
            Entry::File("modelDescription.xml", MD),
            Entry::Symlink("resources/passwd", "/etc/passwd"),
        ],
    );
    let err = w.extract(&archive, &ExtractLimits::default()).unwrap_err();
    assert_rejected(err, &archive, "resources/passwd", RejectReason::Symlink);

    let archive = build(
        w.dir.path(),
        "fifo.fmu",
        &[
            Entry::File("modelDescription.xml", MD),
            Entry::Mode("resources/pipe", 0o010_644),
        ],
    );
    let err = w.extract(&archive, &ExtractLimits::default()).unwrap_err();
    assert_rejected(
        err,
        &archive,
        "resources/pipe",
        RejectReason::SpecialFile { mode: 0o010_000 },
    );
    assert!(w.written().is_empty(), "{:?}", w.written());
}

#[test]
fn oversized_entries_and_totals_are_rejected_before_writing() {
    let w = work();
    let big = vec![7u8; 4096];
    let archive = build(
        w.dir.path(),
        "big.fmu",
        &[
            Entry::File("modelDescription.xml", MD),
            Entry::File("resources/big.bin", &big),
        ],
    );
    let limits = ExtractLimits {
        max_entry_bytes: 1000,
        ..ExtractLimits::default()
    };
    let err = w.extract(&archive, &limits).unwrap_err();
    assert_rejected(
        err,
        &archive,
        "resources/big.bin",
        RejectReason::EntryTooLarge {
            size: 4096,
            limit: 1000,
        },
    );

    let limits = ExtractLimits {
        max_total_bytes: 4096,
        ..ExtractLimits::default()
    };
    let err = w.extract(&archive, &limits).unwrap_err();
    assert_rejected(
        err,
        &archive,
        "resources/big.bin",
        RejectReason::TotalTooLarge { limit: 4096 },
    );

    let limits = ExtractLimits {
        max_entries: 1,
        ..ExtractLimits::default()
    };
    let err = w.extract(&archive, &limits).unwrap_err();
    assert!(
        matches!(
            err,
            ArchiveError::TooManyEntries {
                count: 2,
                limit: 1,
                ..
            }
        ),
        "{err}"
    );
    assert!(w.written().is_empty(), "{:?}", w.written());
}

#[test]
fn a_forged_declared_size_cannot_hide_a_large_entry() {
    let w = work();
    let archive = build(
        w.dir.path(),
        "forged.fmu",
        &[
            Entry::File("modelDescription.xml", MD),
            Entry::File("resources/big.bin", &[1u8; 3000]),
        ],
    );
    // Patch the central directory's uncompressed size of the second entry
    // (stored, so the data stays readable) down to 10 bytes.
    let mut bytes = fs::read(&archive).unwrap();
    let signature = [0x50, 0x4b, 0x01, 0x02];
    let headers: Vec<usize> = bytes
        .windows(4)
        .enumerate()
        .filter(|(_, w)| *w == signature)
        .map(|(i, _)| i)
        .collect();
    let second = headers[1];
    bytes[second + 24..second + 28].copy_from_slice(&10u32.to_le_bytes());
    fs::write(&archive, &bytes).unwrap();

    let limits = ExtractLimits {
        max_entry_bytes: 100,
        ..ExtractLimits::default()
    };
    let result = w.extract(&archive, &limits);
    match result {
        Err(ArchiveError::Rejected { entry, .. }) | Err(ArchiveError::ReadEntry { entry, .. }) => {
            assert_eq!(entry, "resources/big.bin")
        }
        Err(ArchiveError::WriteEntry { entry, .. }) => assert_eq!(entry, "resources/big.bin"),
        Err(other) => panic!("unexpected error: {other}"),
        Ok(dir) => {
            let written = fs::metadata(dir.join("resources/big.bin")).unwrap().len();
            assert!(written <= 100, "{written} bytes written past the limit");
        }
    }
}

#[test]
fn a_zip_without_model_description_is_not_an_fmu() {
    let w = work();
    let archive = build(
        w.dir.path(),
        "plain.fmu",
        &[Entry::File("resources/modelDescription.xml", MD)],
    );
    let err = w.extract(&archive, &ExtractLimits::default()).unwrap_err();
    assert!(
        matches!(&err, ArchiveError::NotAnFmu { archive: a } if a == &archive),
        "{err}"
    );
    let text = err.to_string();
    assert!(
        text.contains("plain.fmu") && text.contains("not an FMU"),
        "{text}"
    );
    assert!(w.written().is_empty());
}

#[test]
fn random_bytes_are_not_a_zip() {
    let w = work();
    let archive = w.dir.path().join("noise.fmu");
    let noise: Vec<u8> = (0u32..5000)
        .map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8)
        .collect();
    fs::write(&archive, noise).unwrap();
    let err = w.extract(&archive, &ExtractLimits::default()).unwrap_err();
    assert!(matches!(err, ArchiveError::NotZip { .. }), "{err}");
    assert!(err.to_string().contains("noise.fmu"), "{err}");

    let missing = w.dir.path().join("missing.fmu");
    let err = w.extract(&missing, &ExtractLimits::default()).unwrap_err();
    assert!(matches!(err, ArchiveError::Open { .. }), "{err}");
    assert!(w.written().is_empty());
}

#[test]
fn duplicate_entries_are_rejected() {
    let w = work();
    let archive = build(
        w.dir.path(),
        "dup.fmu",
        &[
            Entry::File("modelDescription.xml", MD),
            Entry::File("resources/a", b"1"),
            Entry::File("resources/./a", b"2"),
        ],
    );
    let err = w.extract(&archive, &ExtractLimits::default()).unwrap_err();
    assert_rejected(err, &archive, "resources/./a", RejectReason::Duplicate);
}

#[test]
fn two_entries_of_the_same_name_are_rejected() {
    let w = work();
    // The zip writer refuses a repeated name, so the second name is patched in afterwards (in
    // the local header and the central directory; a name is not part of the CRC).
    let archive = build(
        w.dir.path(),
        "same-name.fmu",
        &[
            Entry::File("modelDescription.xml", MD),
            Entry::File("resources/a", b"first"),
            Entry::File("resources/b", b"second"),
        ],
    );
    let mut bytes = fs::read(&archive).unwrap();
    let mut patched = 0;
    for at in 0..bytes.len() - 11 {
        if &bytes[at..at + 11] == b"resources/b" {
            bytes[at + 10] = b'a';
            patched += 1;
        }
    }
    assert_eq!(
        patched, 2,
        "the name is in the local header and the central directory"
    );
    fs::write(&archive, &bytes).unwrap();
    let zip = zip::ZipArchive::new(fs::File::open(&archive).unwrap()).unwrap();
    assert_eq!(zip.len(), 2, "the zip index lists the repeated name once");
    let err = w.extract(&archive, &ExtractLimits::default()).unwrap_err();
    assert!(matches!(err, ArchiveError::DuplicateNames { .. }), "{err}");
    let message = err.to_string();
    assert!(
        message.contains("same-name.fmu") && message.contains("same name"),
        "{message}"
    );
    assert!(w.written().is_empty(), "{:?}", w.written());
}
