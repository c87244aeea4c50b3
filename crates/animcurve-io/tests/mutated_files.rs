//! Mutated files: every reader refuses them or reads them, and never panics; what it
//! reads then plays, compiles and writes without a panic either. The seeds are this
//! project's fixtures (`testdata/`) and files exported from them here (a `.glb`, a
//! `.gltf`, USD layers of splines and of a skeleton, a baked `.csv`); the mutations are flipped bytes,
//! cuts, numbers replaced by extreme words (`1e308`, `nan`, `4294967296`...), copied
//! stretches and 32-bit fields set to extremes, from a fixed xorshift seed, so a failure
//! is the same on every run. A failing mutant is written to the target folder and named.
//!
//! (Mutants like these found a glTF mesh whose `POSITION` accessor is past the end, which
//! the `gltf` crate's validation indexed unchecked (a panic); a key moved to t = 655360 s,
//! which gave a compiled clip more segments than its grid's cap (a panic); and a NaN
//! rotation tangent, which was accepted and took seconds to compile.)

#[path = "support/exercise.rs"]
mod exercise;

use animcurve_io::gltf::export::{export, ExportOptions};
use animcurve_io::gltf::ExternalBuffers;
use animcurve_io::registry::{parse_rig_with, parse_with};
use exercise::exercise;
use std::path::{Path, PathBuf};

/// Mutants made of each seed.
const MUTANTS: usize = 120;

struct XorShift(u64);

impl XorShift {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

#[rustfmt::skip]
const WORDS: &[&str] = &[
    "1e308", "-1e308", "nan", "NaN", "inf", "-inf", "0", "-0", "-1", "1e-320", "99999999999",
    "4294967296", "18446744073709551617", "2147483648", "1e30", "0.5", "{", "}", "[", "]", "\"",
    ",", ":", "\n", "#", "(", ")", "-", ".", "e", "  ", "null", "true", "\"\"", "-3", "65536",
];

fn mutate(rng: &mut XorShift, seed: &[u8]) -> Vec<u8> {
    let mut b = seed.to_vec();
    for _ in 0..1 + rng.below(2) {
        if b.is_empty() {
            b.push(b'0');
        }
        let i = rng.below(b.len());
        match rng.below(7) {
            0 => b[i] = rng.next() as u8,
            1 => b.truncate(i),
            2 => {
                let word = WORDS[rng.below(WORDS.len())];
                b.splice(i..i, word.bytes());
            }
            3 => {
                // A number (or the byte at `i`) replaced by a word.
                let number = b[i..]
                    .iter()
                    .take_while(|c| c.is_ascii_digit() || matches!(c, b'.' | b'-' | b'e'))
                    .count();
                let word = WORDS[rng.below(WORDS.len())];
                b.splice(i..i + number.max(1), word.bytes());
            }
            4 => {
                let end = (i + rng.below(64)).min(b.len());
                b.drain(i..end);
            }
            5 => {
                let end = (i + rng.below(64)).min(b.len());
                let stretch = b[i..end].to_vec();
                let at = rng.below(b.len());
                b.splice(at..at, stretch);
            }
            _ => {
                if b.len() >= 4 {
                    let at = rng.below(b.len() - 3);
                    let extremes = [u32::MAX, i32::MAX as u32, 1 << 31, 0, 1, 3, 1 << 28];
                    b[at..at + 4].copy_from_slice(&extremes[rng.below(extremes.len())].to_le_bytes());
                }
            }
        }
    }
    b
}

/// Whether the bytes read as a clip or a rig.
fn reads(name: &str, bytes: &[u8], buffers: &[(String, Vec<u8>)]) -> bool {
    parse_with(name, bytes, ExternalBuffers::Given(buffers)).is_ok()
        || parse_rig_with(name, bytes, ExternalBuffers::Given(buffers)).is_ok()
}

fn testdata() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../testdata")
}

/// The fixtures, and files of the other formats exported from them.
fn seeds() -> Vec<(String, Vec<u8>)> {
    let mut seeds: Vec<(String, Vec<u8>)> = std::fs::read_dir(testdata())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e != "bin"))
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    seeds.sort();
    let walker = animcurve_io::registry::load_clip(&testdata().join("walker.anim")).unwrap();
    let skel = animcurve_io::registry::load_rig(&testdata().join("walker.skel")).unwrap();
    let rig = skel.rig_for(&walker);
    let options = ExportOptions {
        name: "walk".into(),
        range: None,
        sample_rate: None,
    };
    let exported = export(&rig, &walker, &options).unwrap();
    seeds.push(("walker.glb".into(), exported.to_glb()));
    seeds.push(("walker_text.gltf".into(), exported.to_gltf().into_bytes()));
    let weighted = animcurve_io::registry::load_clip(&testdata().join("weighted.anim")).unwrap();
    seeds.push((
        "weighted.usda".into(),
        animcurve_io::usda::to_text(&weighted, 24.0).unwrap().0.into_bytes(),
    ));
    seeds.push((
        "walker_skel.usda".into(),
        animcurve_io::usda::skel_text(&rig, &walker, 30.0, 24.0)
            .unwrap()
            .into_bytes(),
    ));
    seeds.push((
        "walker.csv".into(),
        animcurve_io::table::baked_csv(&walker, 30.0, 31).into_bytes(),
    ));
    seeds
}

#[test]
fn mutated_files_are_read_or_refused_never_a_panic() {
    let buffers = vec![(
        "external_buffer.bin".to_string(),
        std::fs::read(testdata().join("external_buffer.bin")).unwrap(),
    )];
    let mut rng = XorShift(0x9e37_79b9_7f4a_7c15);
    let mut read = 0;
    let seeds = seeds();
    for (name, seed) in &seeds {
        // The seed itself reads (unless it is a fixture of a refusal).
        assert_eq!(reads(name, seed, &buffers), !name.starts_with("bad_"), "{name}");
        for k in 0..MUTANTS {
            let mutant = mutate(&mut rng, seed);
            read += usize::from(reads(name, &mutant, &buffers));
            let outcome = std::panic::catch_unwind(|| exercise(name, &mutant, &buffers));
            if let Err(panic) = outcome {
                let kept = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("mutant_{k}_{name}"));
                std::fs::write(&kept, &mutant).unwrap();
                eprintln!("mutant {k} of {name} panicked; its bytes: {}", kept.display());
                std::panic::resume_unwind(panic);
            }
        }
    }
    // Some mutants read (a flipped byte in a value), most are refused: the mutations
    // reach past the first check.
    let total = MUTANTS * seeds.len();
    eprintln!("{read} of {total} mutants read");
    assert!(read > total / 50 && read < total, "{read} of {total} mutants read");
}
