//! `corral::figures::style`, tested from outside the library (moved from its source file: the
//! library is compiled once for the tests).

use corral::figures::style::*;

#[test]
fn a_line_that_breaks_says_why_in_its_legend() {
    let ok = [(0.0, 1.0), (1.0, 2.0)];
    assert_eq!(gaps_note(&ok, false), "");
    assert_eq!(gaps_note(&ok, true), "");
    assert_eq!(gaps_note(&[(0.0, 1.0), (1.0, f64::NAN)], false), " (undefined where not drawn)");
    assert_eq!(gaps_note(&[(0.0, 1.0), (1.0, f64::INFINITY)], true), " (undefined where not drawn)");
    // a zero on a logarithmic axis is not drawn; on a linear one it is
    assert_eq!(gaps_note(&[(0.0, 1.0), (1.0, 0.0)], true), " (0 where not drawn)");
    assert_eq!(gaps_note(&[(0.0, 1.0), (1.0, 0.0)], false), "");
}

#[test]
fn the_legend_takes_the_rows_its_entries_need() {
    let e = |k: usize| -> Vec<Entry> {
        (0..k).map(|i| Entry { label: format!("agent {i}"), key: Key::Line(color(i), 2) }).collect()
    };
    let (row, _) = legend_metrics(14);
    let w = legend_width(&e(4), 14);
    assert!(w > text_width("agent 3", 14) && text_width("agent 3", 14) > 0);
    // four entries in one row of a wide panel, one per row in a narrow one
    assert_eq!(legend_height(&e(4), 14, 20 + 4 * w), row as u32 + 12);
    assert_eq!(legend_height(&e(4), 14, w), 4 * row as u32 + 12);
    assert_eq!(legend_height(&e(0), 14, 1000), 0);
}
