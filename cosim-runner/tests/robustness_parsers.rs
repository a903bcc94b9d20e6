//! Robustness of the importer's parsers against hostile input: random bytes
//! and mutated valid model descriptions to `ModelDescription::parse`, random
//! bytes and mutated valid archives to `archive::extract`. Properties: every
//! input gives `Ok` or `Err` (a panic fails the test, naming the seed and
//! the mutation), each call is fast (no hang), and a refused archive leaves
//! nothing behind in the extraction folder. The PRNG is seeded: every failure
//! is reproducible.

// Test code: an unwrap that fails is the test failing (clippy.toml allows it in #[test]
// functions; this covers the helpers).
#![allow(clippy::unwrap_used)]

mod common;

use std::fs;
use std::io::{Cursor, Write};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use cosim_runner::import::archive;
use cosim_runner::import::{ExtractLimits, ModelDescription};

use common::Rng;

/// Longest a single parse or extraction may take.
const SLOW: Duration = Duration::from_secs(2);

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn project_xml() -> Vec<(String, String)> {
    ["FlexibleLink", "FuzzyTSMC"]
        .iter()
        .map(|name| {
            let path = workspace().join(format!("modelDescription/{name}.xml"));
            (
                name.to_string(),
                fs::read_to_string(&path).expect("model description in the repository"),
            )
        })
        .collect()
}

/// One random mutation of `bytes`, described for the failure message.
fn mutate(rng: &mut Rng, bytes: &mut Vec<u8>) -> String {
    let len = bytes.len();
    match rng.below(6) {
        0 => {
            let n = 1 + rng.below(8);
            for _ in 0..n {
                let at = rng.below(len);
                bytes[at] ^= 1 << rng.below(8);
            }
            format!("{n} bit flips")
        }
        1 => {
            let at = rng.below(len);
            bytes.truncate(at);
            format!("truncated at {at}")
        }
        2 => {
            let at = rng.below(len);
            let n = rng.below(64).min(len - at);
            bytes.drain(at..at + n);
            format!("{n} bytes removed at {at}")
        }
        3 => {
            let at = rng.below(len);
            let n = rng.below(256).min(len - at);
            let copy: Vec<u8> = bytes[at..at + n].to_vec();
            let to = rng.below(bytes.len());
            bytes.splice(to..to, copy);
            format!("{n} bytes from {at} duplicated at {to}")
        }
        4 => {
            let at = rng.below(len);
            let n = 1 + rng.below(32);
            let junk: Vec<u8> = (0..n).map(|_| rng.next() as u8).collect();
            bytes.splice(at..at, junk);
            format!("{n} random bytes inserted at {at}")
        }
        _ => {
            let at = rng.below(len);
            bytes[at] = b"<>\"'&=/ \0\xff"[rng.below(10)];
            format!("byte {at} replaced by a markup character")
        }
    }
}

/// Parses, turning a panic into a test failure that names `what`; returns
/// whether the text was accepted.
fn parse_guarded(text: &str, what: &str) -> bool {
    let started = Instant::now();
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        ModelDescription::parse(text, "fuzz.xml")
    }));
    let elapsed = started.elapsed();
    assert!(elapsed < SLOW, "{what}: parse took {elapsed:?}");
    match outcome {
        Ok(result) => result.is_ok(),
        Err(_) => panic!("{what}: ModelDescription::parse panicked"),
    }
}

#[test]
fn model_description_parse_never_panics_on_random_bytes() {
    let mut rng = Rng::new(1);
    for case in 0..2000 {
        let len = rng.below(512);
        // Random bytes, or random sequences of XML-ish tokens (reach deeper).
        let text = if case % 2 == 0 {
            let bytes: Vec<u8> = (0..len).map(|_| rng.next() as u8).collect();
            String::from_utf8_lossy(&bytes).into_owned()
        } else {
            const TOKENS: &[&str] = &[
                "<fmiModelDescription",
                " fmiVersion=\"2.0\"",
                " guid=\"{x}\"",
                ">",
                "/>",
                "</fmiModelDescription>",
                "<ModelVariables>",
                "</ModelVariables>",
                "<ScalarVariable",
                " name=\"x\"",
                " valueReference=\"4294967296\"",
                " causality=\"output\"",
                "<Real",
                " start=\"nan\"",
                "<ModelStructure>",
                "<Outputs>",
                "<Unknown",
                " index=\"0\"",
                " index=\"99999999999\"",
                " dependencies=\"1 2 x\"",
                "<CoSimulation",
                " modelIdentifier=\"m\"",
                "<!--",
                "-->",
                "<![CDATA[",
                "]]>",
                "&amp;",
                "&#0;",
                "&bogus;",
                "\"",
                "=",
            ];
            (0..len / 8)
                .map(|_| TOKENS[rng.below(TOKENS.len())])
                .collect()
        };
        parse_guarded(&text, &format!("random case {case}"));
    }
}

#[test]
fn model_description_parse_never_panics_on_mutated_descriptions() {
    for (name, text) in project_xml() {
        assert!(
            parse_guarded(&text, &name),
            "{name}: the unmutated description must parse"
        );
        let mut rng = Rng::new(2);
        for case in 0..400 {
            let mut bytes = text.clone().into_bytes();
            let mut what = Vec::new();
            for _ in 0..1 + rng.below(3) {
                if !bytes.is_empty() {
                    what.push(mutate(&mut rng, &mut bytes));
                }
            }
            let mutated = String::from_utf8_lossy(&bytes);
            parse_guarded(
                &mutated,
                &format!("{name} case {case}: {}", what.join(", ")),
            );
        }
    }
}

/// A repeated attribute makes the XML not well-formed (XML 1.0 section
/// 3.1): it is refused whether it is the GUID, a value reference or a
/// causality, rather than one of the two values silently winning.
#[test]
fn model_description_duplicate_attributes_are_errors() {
    for (name, text) in project_xml() {
        for (original, duplicated) in [
            ("guid=\"", "guid=\"{dup}\" guid=\""),
            (
                "valueReference=\"",
                "valueReference=\"7\" valueReference=\"",
            ),
            ("causality=\"", "causality=\"input\" causality=\""),
            (
                "modelIdentifier=\"",
                "modelIdentifier=\"Other\" modelIdentifier=\"",
            ),
        ] {
            let mutated = text.replacen(original, duplicated, 1);
            assert_ne!(mutated, text);
            let result = catch_unwind(|| ModelDescription::parse(&mutated, "dup.xml"))
                .unwrap_or_else(|_| panic!("{name}: duplicated {original}: panic"));
            assert!(
                result.is_err(),
                "{name}: a duplicated {original}...\" attribute is accepted"
            );
        }
    }
}

/// A small valid FMU-shaped archive: the model description, a binary and a
/// resource, deflated and stored entries.
fn valid_archive() -> Vec<u8> {
    let (_, xml) = &project_xml()[0];
    let mut zip = zip::ZipWriter::new(Cursor::new(Vec::new()));
    let deflated = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    let stored =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    zip.start_file("modelDescription.xml", deflated).unwrap();
    zip.write_all(xml.as_bytes()).unwrap();
    zip.add_directory("binaries/linux64/", stored).unwrap();
    zip.start_file("binaries/linux64/FlexibleLink.so", stored)
        .unwrap();
    zip.write_all(&[0x7f, b'E', b'L', b'F', 2, 1, 1, 0])
        .unwrap();
    zip.start_file("resources/data.txt", deflated).unwrap();
    zip.write_all(&b"resource ".repeat(200)).unwrap();
    zip.finish().unwrap().into_inner()
}

/// Extracts `bytes` into a fresh folder; panics (naming `what`) on a panic,
/// a slow extraction, anything written outside the folder, or leftovers
/// after a refusal or after the extracted archive is dropped.
fn extract_guarded(sandbox: &Path, bytes: &[u8], what: &str) -> bool {
    let file = sandbox.join("input.fmu");
    let parent = sandbox.join("parent");
    fs::write(&file, bytes).unwrap();
    fs::create_dir_all(&parent).unwrap();
    let limits = ExtractLimits {
        max_entry_bytes: 1 << 20,
        max_total_bytes: 4 << 20,
        max_entries: 100,
    };
    let started = Instant::now();
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        archive::extract(&file, Some(&parent), &limits)
    }));
    let elapsed = started.elapsed();
    assert!(elapsed < SLOW, "{what}: extraction took {elapsed:?}");
    let result = outcome.unwrap_or_else(|_| panic!("{what}: archive::extract panicked"));
    let accepted = match result {
        Ok(extracted) => {
            assert!(
                extracted.dir().starts_with(&parent),
                "{what}: extracted outside the parent folder"
            );
            drop(extracted);
            true
        }
        Err(_) => false,
    };
    let mut sandbox_entries: Vec<_> = fs::read_dir(sandbox)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    sandbox_entries.sort();
    assert_eq!(
        sandbox_entries,
        ["input.fmu", "parent"],
        "{what}: wrote beside the parent"
    );
    let leftovers: Vec<_> = fs::read_dir(&parent).unwrap().collect();
    assert!(
        leftovers.is_empty(),
        "{what}: {} leftovers in the parent",
        leftovers.len()
    );
    accepted
}

#[test]
fn archive_extract_never_panics_on_random_bytes() {
    let sandbox = tempfile::tempdir().unwrap();
    let mut rng = Rng::new(3);
    for case in 0..300 {
        let len = rng.below(2048);
        let mut bytes: Vec<u8> = (0..len).map(|_| rng.next() as u8).collect();
        // Half start like a zip (local header or end-of-central-directory
        // signature) so the reader gets past its first check.
        if case % 2 == 1 && bytes.len() >= 4 {
            let signature: &[u8] = if case % 4 == 1 {
                b"PK\x03\x04"
            } else {
                b"PK\x05\x06"
            };
            bytes[..4].copy_from_slice(signature);
        }
        extract_guarded(sandbox.path(), &bytes, &format!("random case {case}"));
    }
    assert!(!extract_guarded(sandbox.path(), &[], "empty file"));
}

#[test]
fn archive_extract_never_panics_on_mutated_archives() {
    let sandbox = tempfile::tempdir().unwrap();
    let mut originals = vec![("built".to_string(), valid_archive())];
    let dist = workspace().join("dist/FlexibleLink.fmu");
    match fs::read(&dist) {
        Ok(bytes) => originals.push(("dist/FlexibleLink.fmu".into(), bytes)),
        Err(_) => eprintln!(
            "note: {} not built, mutating the built archive only",
            dist.display()
        ),
    }
    for (name, original) in originals {
        assert!(
            extract_guarded(sandbox.path(), &original, &name),
            "{name}: the unmutated archive must extract"
        );
        let mut rng = Rng::new(4);
        let cases = if original.len() > 100_000 { 60 } else { 400 };
        for case in 0..cases {
            let mut bytes = original.clone();
            // The central directory and the end record sit at the end: aim
            // a third of the mutations at the last 512 bytes.
            let what = if case % 3 == 0 {
                let tail_start = bytes.len().saturating_sub(512);
                let mut tail = bytes.split_off(tail_start);
                let what = mutate(&mut rng, &mut tail);
                bytes.extend_from_slice(&tail);
                format!("tail: {what}")
            } else {
                mutate(&mut rng, &mut bytes)
            };
            extract_guarded(
                sandbox.path(),
                &bytes,
                &format!("{name} case {case}: {what}"),
            );
        }
    }
}
