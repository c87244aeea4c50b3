//! Tables of samples read back: what `bake` writes plays the source's numbers at its
//! frames, other times are joined by lines (worked by hand), and every bad table is
//! refused at its line and column.

use animcurve::AnyChannel;
use animcurve_io::registry::{detect, parse, Format, Loaded};
use animcurve_io::samples_csv;

fn testdata(name: &str) -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata")
        .join(name)
}

#[test]
fn a_baked_table_reads_back_as_raw_channels_with_the_sources_numbers() {
    let walker = animcurve_io::registry::load_clip(&testdata("walker.anim")).unwrap();
    let text = animcurve_io::table::baked_csv(&walker, 30.0, 31);
    assert_eq!(detect(text.as_bytes()), Some(Format::Csv));
    let Loaded::Csv(clip) = parse("walker.csv", text.as_bytes()).unwrap() else {
        panic!("not read as a table")
    };
    assert_eq!(clip.names(), walker.names());
    assert_eq!(clip.range(), (0.0, 1.0));
    for (ours, source) in clip.channels().iter().zip(walker.channels()) {
        let AnyChannel::Raw(raw) = ours else {
            panic!("a fixed rate makes raw channels")
        };
        assert!((raw.period() - 1.0 / 30.0).abs() < 1e-15, "{}", raw.period());
        for f in 0..=30 {
            // Printed shortest round trip: the very numbers, at the very times.
            let t = f as f64 / 30.0;
            assert_eq!(ours.evaluate(t), source.evaluate(t), "t={t}");
        }
    }
}

#[test]
fn uneven_times_are_joined_by_lines_and_names_may_be_quoted() {
    let text = "time,\"a,b\",\"say \"\"hi\"\"\"\n0,0,10\n0.5,1,10\n2,4,-5\n";
    let clip = samples_csv::parse("t.csv", text).unwrap();
    assert_eq!(clip.names(), ["a,b", "say \"hi\""]);
    assert_eq!(clip.range(), (0.0, 2.0));
    let (a, b) = (&clip.channels()[0], &clip.channels()[1]);
    assert!(matches!(a, AnyChannel::Keyframe(_)));
    // Halfway from 0.5 to 2 (t = 1.25): halfway from 1 to 4, and from 10 to -5.
    assert!((a.evaluate(1.25) - 2.5).abs() < 1e-15 && (b.evaluate(1.25) - 2.5).abs() < 1e-15);
    assert_eq!((a.evaluate(0.5), b.evaluate(2.0)), (1.0, -5.0));
    // One row is one key.
    let one = samples_csv::parse("one.csv", "time,x\n3,7\n").unwrap();
    assert_eq!((one.range(), one.channels()[0].evaluate(10.0)), ((3.0, 3.0), 7.0));
}

#[test]
fn a_bad_table_is_refused_where_it_goes_wrong() {
    let cases = [
        (
            "time,x,y\n0,1,2\n1,1,oops\n",
            "t.csv:3:5: expected a number for 'y', found 'oops'",
        ),
        (
            "time,x\n0,1\n1,inf\n",
            "t.csv:3:3: expected a number for 'x', found 'inf'",
        ),
        ("time,x\n0,1\n0,2\n", "t.csv:3:1: expected a time after 0, found '0'"),
        (
            "time,x,y\n0,1,2\n1,1\n",
            "t.csv:3:1: expected 3 fields, as the header has, found 2",
        ),
        (
            "time,x\n",
            "t.csv:2:1: expected a row of samples after the header, found the end of the file",
        ),
        (
            "time,x,,y\n0,1,2,3\n",
            "t.csv:1:8: expected a channel name, found an empty name",
        ),
        ("time,x\nnow,1\n", "t.csv:2:1: expected a time, found 'now'"),
    ];
    for (text, want) in cases {
        let e = samples_csv::parse("t.csv", text).unwrap_err().to_string();
        assert!(e.starts_with(want), "{text:?}: {e}");
    }
    // A name twice: the clip's refusal, naming it.
    let e = samples_csv::parse("t.csv", "time,x,x\n0,1,2\n")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("t.csv: ") && e.contains("'x'"), "{e}");
}

#[test]
fn only_a_header_starting_with_time_is_a_table() {
    assert_eq!(detect(b"  time,x\n0,1\n"), Some(Format::Csv));
    assert_eq!(detect(b"\xEF\xBB\xBFTime,x\n0,1\n"), Some(Format::Csv));
    for not in [&b"timex,1\n"[..], b"time\n0\n", b"frame,x\n0,1\n"] {
        assert_ne!(detect(not), Some(Format::Csv), "{}", String::from_utf8_lossy(not));
    }
}
