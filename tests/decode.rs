//! Frames decode through a plain-frame scanner when they can and through
//! serde otherwise (`input::scan`); the scanner must never change what a
//! line means. Generated lines, plain and not, valid and not, are decoded
//! both ways and must give the same time, the same slots bit for bit, the
//! same "set in this line" marks and the same errors.

#![allow(clippy::unwrap_used, clippy::indexing_slicing)] // tests may panic

use std::sync::Arc;

use appraise::engine::Frame;
use appraise::input::Decoder;
use appraise::profile::{self, ProfileSource};

/// SplitMix64: a small deterministic generator.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }

    fn pick<'a>(&mut self, items: &[&'a str]) -> &'a str {
        items.get(self.below(items.len())).copied().unwrap()
    }
}

fn number(rng: &mut Rng) -> String {
    let digits = |rng: &mut Rng, n: usize| {
        (0..n)
            .map(|_| char::from(b'0' + rng.below(10) as u8))
            .collect::<String>()
    };
    match rng.below(8) {
        0 => rng.below(10_000).to_string(),
        1 => {
            let n = 1 + rng.below(20);
            format!("0.{}", digits(rng, n))
        }
        2 => {
            let (whole, n) = (1 + rng.below(99), 1 + rng.below(17));
            format!("{whole}.{}", digits(rng, n))
        }
        3 => format!("{}e{}{}", 1 + rng.below(9), rng.pick(&["", "+", "-"]), rng.below(30)),
        4 => format!("{}.{}E-{}", rng.below(10), digits(rng, 3), rng.below(400)),
        5 => format!("-{}", rng.pick(&["0", "0.5", "3", "1e2"])),
        6 => rng
            .pick(&[
                "01",
                "1.",
                ".5",
                "1e",
                "1e400",
                "123456789012345678901234567890",
                "0.1e1",
            ])
            .to_string(),
        _ => format!("{}", (rng.next() as f64) / 7.0e15),
    }
}

fn value(rng: &mut Rng, symbols: &[&str]) -> String {
    match rng.below(10) {
        0 => "true".into(),
        1 => "false".into(),
        2 => "null".into(),
        3 | 4 => format!("\"{}\"", rng.pick(symbols)),
        5 => rng
            .pick(&[
                r#""x\u0041""#,
                r#""tab\t""#,
                "[1]",
                "{}",
                "tru",
                r#""partner-7""#,
                r#""élan""#,
            ])
            .into(),
        _ => number(rng),
    }
}

fn line(rng: &mut Rng, keys: &[&str], symbols: &[&str]) -> String {
    let n = rng.below(7);
    let chosen: Vec<&str> = (0..n)
        .map(|_| match rng.below(20) {
            0 => "bogus",
            1 => r"hu\u006dan_present",
            _ => rng.pick(keys),
        })
        .collect();
    line_of(rng, &chosen, symbols)
}

/// A line with these keys in this order (a recording's shape), and
/// values at random.
fn line_of(rng: &mut Rng, keys: &[&str], symbols: &[&str]) -> String {
    let ws = |rng: &mut Rng| rng.pick(&["", "", " ", "  ", "\t"]).to_string();
    let mut members = Vec::new();
    for &key in keys {
        members.push(format!(
            "{}\"{key}\"{}:{}{}",
            ws(rng),
            ws(rng),
            ws(rng),
            value(rng, symbols)
        ));
    }
    let mut text = format!("{}{{{}{}}}{}", ws(rng), members.join(","), ws(rng), ws(rng));
    if rng.below(40) == 0 {
        text.push_str(rng.pick(&[",", "x", "}"]));
    }
    text
}

/// The next generated line: half of them keep the keys of a recording-like
/// shape, now and then one byte goes missing.
fn generated(rng: &mut Rng, keys: &[&str], symbols: &[&str]) -> String {
    // Half the lines keep the keys of a recording-like shape, in order, so
    // that the scanner's expected keys are met, and missed by a key one
    // byte longer or shorter, escaped, or another.
    let shapes: [&[&str]; 3] = [
        &[
            "t",
            "human_present",
            "partner",
            "face",
            "distance",
            "skeleton",
            "looking",
        ],
        &["t", "human_present", "distance", "hand_gesture", "agent"],
        &["t", "human_presentx", "human_presen", r"hu\u006dan_present", "t"],
    ];
    let text = match rng.below(4) {
        0 | 1 => {
            let shape = shapes[rng.below(2)];
            line_of(rng, shape, symbols)
        }
        2 if rng.below(3) == 0 => line_of(rng, shapes[2], symbols),
        _ => line(rng, keys, symbols),
    };
    // Now and then a byte goes missing (a quote, a colon, a digit):
    // the line must then decode exactly as serde decodes it, if at all.
    if rng.below(6) == 0 && !text.is_empty() {
        let at = rng.below(text.len());
        let mut bytes = text.into_bytes();
        if bytes[at].is_ascii() {
            bytes.remove(at);
        }
        String::from_utf8(bytes).unwrap_or_default()
    } else {
        text
    }
}

#[test]
fn the_plain_path_decodes_as_serde_does() {
    let loaded = profile::load(ProfileSource::embedded());
    let model = Arc::new(loaded.model.unwrap());
    let decoder = Decoder::new(Arc::clone(&model)).skipping(&["agent".to_string()]);
    let mut keys: Vec<&str> = model.channels().iter().map(|c| c.name.as_str()).collect();
    keys.extend(["t", "t", "agent"]);
    let mut symbols: Vec<&str> = vec!["someone", "nobody"];
    for c in model.channels() {
        if let appraise::model::ChannelKind::Symbol(values) = &c.kind {
            symbols.extend(values.iter().map(String::as_str));
        }
    }
    let mut rng = Rng(7);
    let (mut plain, mut general) = (Frame::new(&model), Frame::new(&model));
    let mut accepted = 0;
    for i in 0..50_000 {
        let text = generated(&mut rng, &keys, &symbols);
        let a = decoder.decode(&text, &mut plain);
        let set_a: Vec<bool> = (0..model.channels().len())
            .map(|c| decoder.set_in_last(appraise::model::ChannelId(c as u16)))
            .collect();
        let b = decoder.decode_general(&text, &mut general);
        let set_b: Vec<bool> = (0..model.channels().len())
            .map(|c| decoder.set_in_last(appraise::model::ChannelId(c as u16)))
            .collect();
        assert_eq!(format!("{a:?}"), format!("{b:?}"), "line {i}: {text}");
        if b.is_ok() {
            accepted += 1;
            assert_eq!(
                format!("{:?}", plain.slots),
                format!("{:?}", general.slots),
                "line {i}: {text}"
            );
            assert_eq!(set_a, set_b, "line {i}: {text}");
        }
    }
    assert!(accepted > 3_000, "enough lines were frames: {accepted}");
}

/// Keys passed over are many, not few: past 65,536 of them, each is still
/// found (entries are not numbered in 16 bits).
#[test]
fn a_decoder_passes_over_any_number_of_keys() {
    let loaded = profile::load(ProfileSource::embedded());
    let model = Arc::new(loaded.model.unwrap());
    // Of many lengths, so that building the table stays quick.
    let keys: Vec<String> = (0..70_000).map(|i| format!("{}{i}", "k".repeat(i % 64))).collect();
    let decoder = Decoder::new(Arc::clone(&model)).skipping(&keys);
    let mut frame = Frame::new(&model);
    for i in [69_999, 0, 65_537] {
        let line = format!(r#"{{"{}": 1, "t": 2}}"#, keys[i]);
        assert_eq!(decoder.decode(&line, &mut frame), Ok(Some(2.0)), "{line}");
    }
}

/// The shipped recordings decode alike both ways, line by line.
#[test]
fn recordings_decode_alike() {
    let loaded = profile::load(ProfileSource::embedded());
    let model = Arc::new(loaded.model.unwrap());
    let decoder = Decoder::new(Arc::clone(&model));
    let (mut plain, mut general) = (Frame::new(&model), Frame::new(&model));
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/examples");
    let mut lines = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|x| x != "jsonl") {
            continue;
        }
        for text in std::fs::read_to_string(&path).unwrap().lines() {
            let a = decoder.decode(text, &mut plain).unwrap();
            let b = decoder.decode_general(text, &mut general).unwrap();
            assert_eq!(
                (a, format!("{:?}", plain.slots)),
                (b, format!("{:?}", general.slots)),
                "{text}"
            );
            lines += 1;
        }
    }
    assert!(lines > 1000, "{lines}");
}

/// Routing a line of a many-agent stream (`run --agents`) goes through the
/// same scanner first: it must find the same agent and `end`, and refuse
/// the same lines with the same words.
#[test]
fn the_plain_path_routes_as_serde_does() {
    use appraise::input::route::{route, route_general};
    let mut keys = vec!["agent", "agent", "end", "t", "human_present", "looking"];
    keys.push("distance");
    let symbols = ["npc1", "npc-2", "", "forward", "away"];
    let mut rng = Rng(11);
    let mut routed = 0;
    for i in 0..50_000 {
        let text = generated(&mut rng, &keys, &symbols);
        for end_key in [Some("end"), None] {
            let a = route(&text, "agent", end_key);
            let b = route_general(&text, "agent", end_key);
            assert_eq!(format!("{a:?}"), format!("{b:?}"), "line {i}: {text}");
            routed += usize::from(b.is_ok());
        }
    }
    assert!(routed > 5_000, "enough lines named an agent: {routed}");
}
