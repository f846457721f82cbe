//! Property test over preset text: random mutations of every bundled
//! preset (lines deleted, duplicated or swapped; numbers made negative,
//! zero, huge, NaN, infinite or strings; keys renamed; values of the wrong
//! kind; text truncated or garbled), each fed in-process to what
//! `biofilm check` runs — [`preset::from_text`], [`models::build`] in plan
//! mode, the stable-step estimate, the plate groups and the TOML echo —
//! inside `catch_unwind`. Every mutation must give either a valid scene or
//! an error that names a key or a line; none may panic.
//!
//! Seeded (ChaCha8), so a failure is reproducible: the report prints the
//! preset, the seed and the mutated text.

use biofilm::models::{self, BuildError, BuildMode};
use biofilm::preset::{self, Origin, PresetError};
use rand::seq::IndexedRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// Mutations per bundled preset.
const PER_PRESET: usize = 200;

/// Mutations of presets whose scene solves the automaton's fields when
/// built (0.1–0.2 s each on 96² and 128² grids, 1.3 s at 512²): fewer, and
/// fewer still in proportion to the grid's area beyond 128² (at least
/// [`MIN_HEAVY`]), to keep the test within a few seconds.
const PER_HEAVY_PRESET: usize = 24;

/// Fewest mutations of a heavy preset.
const MIN_HEAVY: usize = 4;

fn mutations_of(text: &str) -> usize {
    let t: toml::Table = toml::from_str(text).unwrap_or_default();
    let cells = t.get("model").and_then(|m| m.as_str()) == Some("cells")
        || t.get("effects").and_then(|e| e.as_array()).is_some_and(|e| e.iter().any(|x| x.as_str() == Some("cells")));
    let nx = t.get("cells").and_then(|c| c.get("nx")).and_then(|n| n.as_integer()).unwrap_or(0).max(0) as usize;
    if !(cells && nx >= 64) {
        return PER_PRESET;
    }
    (PER_HEAVY_PRESET * 128 * 128 / (nx * nx).max(128 * 128)).max(MIN_HEAVY)
}

/// Replacement values for a number: wrong signs, degenerate, huge, not
/// numbers at all.
const NUMBERS: &[&str] = &[
    "-1",
    "-0.5",
    "0",
    "0.0",
    "1e308",
    "-1e308",
    "1e-320",
    "nan",
    "inf",
    "-inf",
    "18446744073709551615",
    "9223372036854775807",
    "-9223372036854775808",
    "\"7\"",
    "true",
    "[]",
    "{}",
    "1e400",
    "3",
    "2",
];

/// Replacement values for a string.
const STRINGS: &[&str] = &["\"\"", "\"bogus\"", "\"clamped\"", "\"free\"", "\"corner\"", "1", "[\"twist\"]"];

/// Garbage inserted into a line.
const GARBAGE: &[&str] = &["[", "]", "=", "\"", "{", "}", ",", "#", "[[", "\u{feff}", "é", "\\", "."];

fn char_floor(s: &str, mut i: usize) -> usize {
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// Byte ranges of the numeric tokens of `line` (digits with sign, dot,
/// exponent), outside comments.
fn numbers(line: &str) -> Vec<(usize, usize)> {
    let code = line.split('#').next().unwrap_or("");
    let b = code.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit() || (b[i] == b'-' && i + 1 < b.len() && b[i + 1].is_ascii_digit());
        let after_ident = i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_');
        if starts && !after_ident {
            let s = i;
            i += 1;
            while i < b.len() && (b[i].is_ascii_digit() || matches!(b[i], b'.' | b'e' | b'E' | b'-' | b'+')) {
                i += 1;
            }
            out.push((s, i));
        } else {
            i += 1;
        }
    }
    out
}

fn mutate(text: &str, rng: &mut ChaCha8Rng) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    let rounds = rng.random_range(1..=3);
    for _ in 0..rounds {
        if lines.is_empty() {
            lines.push(String::new());
        }
        let k = rng.random_range(0..lines.len());
        match rng.random_range(0..10) {
            0 => {
                lines.remove(k);
            }
            1 => {
                let l = lines[k].clone();
                lines.insert(k, l);
            }
            2 => {
                let j = rng.random_range(0..lines.len());
                lines.swap(k, j);
            }
            3..=5 => {
                // A number replaced (the most common way to get a bad value through the parser).
                let candidates: Vec<usize> = (0..lines.len()).filter(|&i| !numbers(&lines[i]).is_empty()).collect();
                if let Some(&i) = candidates.choose(rng) {
                    let spans = numbers(&lines[i]);
                    let (s, e) = *spans.choose(rng).unwrap();
                    let v = NUMBERS.choose(rng).unwrap();
                    lines[i].replace_range(s..e, v);
                }
            }
            6 => {
                // A key renamed.
                if let Some(eq) = lines[k].find('=') {
                    let key = lines[k][..eq].trim_end().to_owned();
                    if !key.is_empty() {
                        let new = match rng.random_range(0..3) {
                            0 => format!("{key}x"),
                            1 => key.chars().rev().collect(),
                            _ => format!("rod.{key}"),
                        };
                        lines[k] = format!("{new} {}", &lines[k][eq..]);
                    }
                }
            }
            7 => {
                // A string value replaced.
                if let (Some(a), Some(b)) = (lines[k].find('"'), lines[k].rfind('"'))
                    && b > a
                {
                    let v = STRINGS.choose(rng).unwrap();
                    lines[k].replace_range(a..=b, v);
                }
            }
            8 => {
                let l = &lines[k];
                let at = char_floor(l, rng.random_range(0..=l.len()));
                let g = GARBAGE.choose(rng).unwrap();
                lines[k].insert_str(at, g);
            }
            _ => {
                // Truncation of the whole text.
                let joined = lines.join("\n");
                let at = char_floor(&joined, rng.random_range(0..=joined.len()));
                lines = joined[..at].lines().map(str::to_owned).collect();
            }
        }
    }
    lines.join("\n") + "\n"
}

/// What `biofilm check` does with a preset, in-process. `Ok(true)` for a
/// valid scene, `Ok(false)` for a clean error naming a key or line,
/// `Err(message)` for an error that names neither.
fn check(name: &str, text: &str) -> Result<bool, String> {
    let scene = preset::from_text(name, &format!("bundled:{name}"), text, Vec::new()).map_err(|e| {
        let named = matches!(e.origin, Origin::Line { .. } | Origin::CommandLine(_)) || e.key.is_some();
        if named { Ok(e) } else { Err(e) }
    });
    let scene = match scene {
        Ok(s) => s,
        Err(Ok(_)) => return Ok(false),
        Err(Err(e @ PresetError { .. })) => return Err(format!("preset error naming no key or line: {e}")),
    };
    let _ = models::rod::stable_step(&scene);
    if let Some(pl) = &scene.preset.plate {
        let _ = pl.groups(0.0);
    }
    let _ = scene.to_toml();
    match models::build(&scene, BuildMode::Plan) {
        Ok(model) => {
            let _ = model.stages();
            Ok(true)
        }
        Err(BuildError::Input(m) | BuildError::Setup(m)) => {
            // A build error must point at what to change.
            let names_key = m.split(|c: char| c.is_whitespace() || c == ':' || c == ',').any(|w| {
                let w = w.trim_matches(|c: char| c == '`' || c == '(' || c == ')' || c == '=');
                w.contains('.')
                    && w.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || "_.[]".contains(c))
                    && w.len() > 2
            });
            if names_key { Ok(false) } else { Err(format!("build error naming no key: {m}")) }
        }
    }
}

#[test]
fn mutated_presets_never_panic_and_errors_name_a_key_or_line() {
    let start = std::time::Instant::now();
    let mut failures = Vec::new();
    let (mut valid, mut total) = (0usize, 0usize);
    // Keep the panic messages of a failing case quiet in the output; they are collected below.
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    for (p, (name, text)) in preset::BUNDLED.iter().enumerate() {
        // The unmutated preset is valid.
        assert_eq!(check(name, text), Ok(true), "bundled preset {name}");
        for k in 0..mutations_of(text) {
            let seed = (p * PER_PRESET + k) as u64;
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mutated = mutate(text, &mut rng);
            total += 1;
            match catch_unwind(AssertUnwindSafe(|| check(name, &mutated))) {
                Ok(Ok(true)) => valid += 1,
                Ok(Ok(false)) => {}
                Ok(Err(m)) => failures.push(format!("{name}, seed {seed}: {m}\n--- text ---\n{mutated}")),
                Err(panic) => {
                    let msg = panic
                        .downcast_ref::<String>()
                        .cloned()
                        .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                        .unwrap_or_default();
                    failures.push(format!("{name}, seed {seed}: PANIC {msg}\n--- text ---\n{mutated}"));
                }
            }
        }
    }
    std::panic::set_hook(hook);
    eprintln!(
        "{total} mutations of {} presets in {:.2} s: {valid} valid scenes, the rest clean errors",
        preset::BUNDLED.len(),
        start.elapsed().as_secs_f64()
    );
    assert!(total >= 2000, "only {total} mutations");
    let heads: Vec<&str> = failures.iter().filter_map(|f| f.lines().next()).collect();
    assert!(
        failures.is_empty(),
        "{} of {total} mutations failed:\n{}\n\nfirst in full:\n{}",
        failures.len(),
        heads.join("\n"),
        failures.first().map_or("", String::as_str)
    );
}

#[test]
fn the_mutator_changes_the_text_and_finds_numbers() {
    assert_eq!(numbers("n = 100  # 7 nodes"), vec![(4, 7)]);
    assert_eq!(numbers("g = [0.0, -1e-4, 0.0]"), vec![(5, 8), (10, 15), (17, 20)]);
    assert!(numbers("x2 = a1").is_empty());
    let text = preset::bundled("cantilever").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let changed = (0..50).filter(|_| mutate(text, &mut rng) != text).count();
    assert!(changed >= 45, "{changed} of 50 mutations changed the text");
}
