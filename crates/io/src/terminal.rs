//! Printing strings that came from files without letting them drive the terminal.

use std::borrow::Cow;

/// `s` with every character that a terminal would interpret rather than show replaced by a
/// visible escape: C0 controls (ESC, BEL, CR, backspace, ... but also newline and tab),
/// DEL, C1 controls (U+0080-U+009F, which some terminals take as CSI), and the Unicode
/// bidirectional overrides and isolates (U+202A-U+202E, U+2066-U+2069) that reorder what is
/// shown. Escapes are written `\x1b` for ASCII and `\u{202e}` otherwise. Borrows when
/// nothing needs escaping.
///
/// ```
/// use sharp_io::escape_for_terminal;
/// assert_eq!(escape_for_terminal("sharp 0.1.0"), "sharp 0.1.0");
/// assert_eq!(escape_for_terminal("a\x1b[2Jb"), "a\\x1b[2Jb");
/// assert_eq!(escape_for_terminal("x\u{202e}y"), "x\\u{202e}y");
/// assert_eq!(escape_for_terminal("Grün"), "Grün");
/// ```
pub fn escape_for_terminal(s: &str) -> Cow<'_, str> {
    if !s.chars().any(needs_escape) {
        return Cow::Borrowed(s);
    }
    let mut out = String::with_capacity(s.len() + 8);
    for c in s.chars() {
        if !needs_escape(c) {
            out.push(c);
        } else if (c as u32) < 0x80 {
            out.push_str(&format!("\\x{:02x}", c as u32));
        } else {
            out.push_str(&format!("\\u{{{:x}}}", c as u32));
        }
    }
    Cow::Owned(out)
}

fn needs_escape(c: char) -> bool {
    c.is_control() || matches!(c, '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}')
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn controls_are_escaped_and_printable_text_is_kept() {
        assert_eq!(
            escape_for_terminal("\x07\r\n\t\x7f"),
            "\\x07\\x0d\\x0a\\x09\\x7f"
        );
        assert_eq!(escape_for_terminal("\u{9b}31m"), "\\u{9b}31m");
        assert!(matches!(escape_for_terminal("plain"), Cow::Borrowed(_)));
        let escaped = escape_for_terminal("\x1b]0;title\x07");
        assert!(!escaped.chars().any(|c| c.is_control()), "{escaped}");
    }
}
