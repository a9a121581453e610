//! NFF's dialect of the text readers' tokenizer ([`crate::format::text::lexer`]): words with
//! their line and column, `#` ending a word and starting a comment wherever it stands, and
//! numbers read in place where the fast path applies.

pub(super) use crate::format::text::lexer::Token;
pub(super) use crate::format::text::Tail;

/// The tokenizer over one chunk of NFF text.
pub(super) type Lexer<'a> = crate::format::text::lexer::Lexer<'a, false>;

#[cfg(test)]
mod tests {
    use crate::format::nff::tests::{error, parse_str, VIEW};
    use crate::shape::Shape;
    use glam::Vec3;

    #[test]
    fn numbers_parsed_in_place_equal_the_token_parse() {
        // Every path: the in-place fast path, forms it leaves to the token parser (more digits,
        // big exponents), a comment or a carriage return right after a number, and a number
        // glued to a word, which is an error at the token's column as before.
        let fields = [
            "1",
            "-2.5",
            "+.5",
            "5.",
            "0.998559",
            "-2.55836e-17",
            "1e10",
            "1E+3",
            "16777217",
            "3.14159265358979",
            "1e-30",
            "123456789012345678901",
        ];
        let centres = |text: &str| -> Vec<Vec3> {
            let loaded = parse_str(text).unwrap_or_else(|e| panic!("{text:?}: {e}"));
            loaded
                .scene
                .shapes
                .iter()
                .map(|s| match s {
                    Shape::Sphere(s) => s.center,
                    other => panic!("{other:?}"),
                })
                .collect()
        };
        for field in fields {
            let expected: f32 = field.parse().unwrap();
            for end in [" ", "\r", "#c"] {
                let text =
                    format!("{VIEW}s {field} 0 0 1\ns 0 {field}\n 0 2\ns 0 0 {field}{end}\n1\n");
                let got = centres(&text);
                assert_eq!(got.len(), 3, "{field:?}");
                assert_eq!(got[0].x.to_bits(), expected.to_bits(), "{field:?}");
                assert_eq!(got[1].y.to_bits(), expected.to_bits(), "{field:?}");
                assert_eq!(got[2].z.to_bits(), expected.to_bits(), "{field:?}{end:?}");
            }
        }
        let e = error(&format!("{VIEW}s 0 1.5x 0 1\n"));
        assert!(
            e.starts_with("test.nff:8:5: expected a number (sphere centre y), found '1.5x'"),
            "{e}"
        );
        let e = error(&format!("{VIEW}s 0 0 -\n"));
        assert!(
            e.contains("test.nff:8:7: expected a number (sphere centre z), found '-'"),
            "{e}"
        );
    }
}
