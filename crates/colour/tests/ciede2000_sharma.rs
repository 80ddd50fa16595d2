//! CIEDE2000 against the 34 pairs of Table 1 of Sharma, Wu & Dalal, Color Res. Appl. 30(1),
//! 2005, which straddle every branch of the hue-averaging and rotation terms.

use sharp_colour::{Lab, delta_e_2000};

const TABLE: &str = include_str!("data/sharma2005_table1.csv");

fn pairs() -> Vec<(usize, Lab, Lab, f64)> {
    let mut rows = Vec::new();
    for (i, line) in TABLE.lines().enumerate().skip(1) {
        if line.trim().is_empty() {
            continue;
        }
        let v: Vec<f64> = line
            .split(',')
            .map(|c| {
                c.trim()
                    .parse()
                    .unwrap_or_else(|_| panic!("line {}: bad number", i + 1))
            })
            .collect();
        assert_eq!(
            v.len(),
            8,
            "line {}: want pair,L1,a1,b1,L2,a2,b2,dE00",
            i + 1
        );
        rows.push((
            v[0] as usize,
            Lab::new(v[1], v[2], v[3]),
            Lab::new(v[4], v[5], v[6]),
            v[7],
        ));
    }
    rows
}

#[test]
fn all_34_pairs_match_to_1e_4_in_both_orders() {
    let rows = pairs();
    assert_eq!(rows.len(), 34);
    for (pair, a, b, want) in rows {
        let ab = delta_e_2000(a, b);
        let ba = delta_e_2000(b, a);
        assert!(
            (ab - want).abs() < 1e-4,
            "pair {pair}: {ab} vs published {want}"
        );
        assert!(
            (ba - want).abs() < 1e-4,
            "pair {pair} reversed: {ba} vs published {want}"
        );
    }
}
