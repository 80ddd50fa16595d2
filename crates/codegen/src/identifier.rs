//! Shader identifiers and comments made from spectrum names, which may contain any character.

use std::collections::BTreeSet;

/// Upper-case shader identifier suffix for a spectrum name: ASCII letters and digits kept,
/// every other run of characters becomes one `_` (GLSL reserves identifiers containing `__`).
/// An empty result becomes `UNNAMED`.
pub fn constant_suffix(name: &str) -> String {
    let mut out = String::new();
    for ch in name.chars() {
        if ch.is_ascii_alphanumeric() {
            out.push(ch.to_ascii_uppercase());
        } else if !out.ends_with('_') {
            out.push('_');
        }
    }
    let trimmed = out.trim_matches('_').to_string();
    if trimmed.is_empty() {
        "UNNAMED".to_string()
    } else {
        trimmed
    }
}

/// Unique identifiers `PREFIX_SUFFIX` for a list of names; a later name that would collide with
/// an earlier one gets `_2`, `_3`, ... so every entry stays addressable.
pub fn unique_constants(prefix: &str, names: &[String]) -> Vec<String> {
    let mut used = BTreeSet::new();
    names
        .iter()
        .map(|n| {
            let base = format!("{prefix}_{}", constant_suffix(n));
            let mut candidate = base.clone();
            let mut k = 2;
            while !used.insert(candidate.clone()) {
                candidate = format!("{base}_{k}");
                k += 1;
            }
            candidate
        })
        .collect()
}

/// A name made safe for a `//` comment: control characters (a newline would end the comment
/// and turn the rest of the name into code) are replaced by `?`.
pub fn comment_text(name: &str) -> String {
    name.chars()
        .map(|c| if c.is_control() { '?' } else { c })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suffixes_are_identifier_safe() {
        assert_eq!(constant_suffix("D65"), "D65");
        assert_eq!(constant_suffix("LED-B1"), "LED_B1");
        assert_eq!(constant_suffix("5 YR 6/8"), "5_YR_6_8");
        assert_eq!(constant_suffix("__x__y"), "X_Y");
        assert_eq!(constant_suffix("ß"), "UNNAMED");
    }

    #[test]
    fn collisions_get_numbered() {
        let names = vec!["a-b".to_string(), "a b".to_string(), "A_B".to_string()];
        assert_eq!(
            unique_constants("SHARP_LIGHT", &names),
            vec!["SHARP_LIGHT_A_B", "SHARP_LIGHT_A_B_2", "SHARP_LIGHT_A_B_3"]
        );
    }

    #[test]
    fn comments_cannot_be_escaped() {
        assert_eq!(comment_text("a\nb"), "a?b");
    }
}
