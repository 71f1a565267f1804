//! ISO 525-style wheel designation, e.g. `A46I8V`: abrasive, mesh (FEPA F macrogrit), grade,
//! structure, bond.
//!
//! Input handling: surrounding whitespace is trimmed and ASCII letters are upper-cased
//! (`" a46i8v "` reads as `A46I8V`); anything else (inner whitespace, punctuation, non-ASCII,
//! a manufacturer's prefix or suffix) is an error. Only the vitrified bond `V` is in scope.

use std::fmt;
use std::str::FromStr;

use crate::error::{Error, Result};

/// The FEPA F macrogrit series (FEPA 42-1), coarsest first: the meshes M a designation may
/// carry.
pub const FEPA_F_MACROGRITS: [u32; 26] =
    [4, 5, 6, 7, 8, 10, 12, 14, 16, 20, 22, 24, 30, 36, 40, 46, 54, 60, 70, 80, 90, 100, 120, 150, 180, 220];

/// Softest supported grade letter (the range of the grade table of paper Fig. 12).
pub(crate) const SOFTEST_GRADE: char = 'G';
/// Hardest supported grade letter.
pub(crate) const HARDEST_GRADE: char = 'T';
/// Largest structure number S (Eq. 8 then gives V_g = 32 %).
pub const MAX_STRUCTURE: u32 = 16;

/// Material class of an abrasive, which sets the grain density.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AbrasiveMaterial {
    /// Fused or sintered aluminium oxide (A, WA, PA, RA, SA, MA).
    Alumina,
    /// Alumina-zirconia (ZA).
    AluminaZirconia,
    /// Silicon carbide (C, GC).
    SiliconCarbide,
}

impl AbrasiveMaterial {
    /// Density of the abrasive grain itself [kg/m^3]: alumina 3950, silicon carbide 3210,
    /// alumina-zirconia about 4300 (25 % ZrO2); handbook values.
    pub fn grain_density(self) -> f64 {
        match self {
            AbrasiveMaterial::Alumina => 3950.0,
            AbrasiveMaterial::AluminaZirconia => 4300.0,
            AbrasiveMaterial::SiliconCarbide => 3210.0,
        }
    }
}

/// Supported abrasive codes and their material.
pub(crate) const ABRASIVES: [(&str, AbrasiveMaterial); 9] = [
    ("A", AbrasiveMaterial::Alumina),
    ("WA", AbrasiveMaterial::Alumina),
    ("PA", AbrasiveMaterial::Alumina),
    ("RA", AbrasiveMaterial::Alumina),
    ("SA", AbrasiveMaterial::Alumina),
    ("MA", AbrasiveMaterial::Alumina),
    ("ZA", AbrasiveMaterial::AluminaZirconia),
    ("C", AbrasiveMaterial::SiliconCarbide),
    ("GC", AbrasiveMaterial::SiliconCarbide),
];

/// Bond of the wheel. Only vitrified is in scope.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bond {
    /// Vitrified (ceramic) bond, letter `V`.
    Vitrified,
}

/// A parsed wheel designation.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Designation {
    /// Abrasive code, one of [`ABRASIVES`] (e.g. `A`, `WA`).
    pub abrasive: String,
    /// Mesh (grit number) M, one of [`FEPA_F_MACROGRITS`].
    pub mesh: u32,
    /// Grade letter, [`SOFTEST_GRADE`] ..= [`HARDEST_GRADE`].
    pub grade: char,
    /// Structure number S, 0 ..= [`MAX_STRUCTURE`].
    pub structure: u32,
    /// Bond.
    pub bond: Bond,
}

impl Designation {
    /// Parses a designation such as `A46I8V` (see the module doc for the accepted form).
    pub fn parse(text: &str) -> Result<Self> {
        let err = |field: &'static str, value: &str, allowed: String| Error::Designation {
            designation: text.to_string(),
            field,
            value: value.to_string(),
            allowed,
        };
        let trimmed = text.trim();
        if trimmed.is_empty() {
            return Err(err("designation", "", "an ISO 525 designation such as A46I8V".into()));
        }
        if let Some(bad) = trimmed.chars().find(|c| !c.is_ascii_alphanumeric()) {
            return Err(err(
                "character",
                &bad.to_string(),
                "ASCII letters and digits only, such as A46I8V".into(),
            ));
        }
        // ASCII only from here: byte offsets are character boundaries.
        let norm = trimmed.to_ascii_uppercase();
        let mut rest = norm.as_str();

        let abrasive = take_while(&mut rest, |c| c.is_ascii_alphabetic());
        let material = ABRASIVES.iter().find(|(code, _)| *code == abrasive).map(|(_, m)| *m);
        if material.is_none() {
            return Err(err("abrasive", abrasive, format!("one of {}", abrasive_codes())));
        }

        let mesh_text = take_while(&mut rest, |c| c.is_ascii_digit());
        let mesh = FEPA_F_MACROGRITS.iter().copied().find(|m| m.to_string() == mesh_text);
        let Some(mesh) = mesh else {
            let series: Vec<String> = FEPA_F_MACROGRITS.iter().map(|m| m.to_string()).collect();
            return Err(err("mesh", mesh_text, format!("a FEPA F macrogrit number: {}", series.join(", "))));
        };

        let grade_range = format!(
            "one letter {SOFTEST_GRADE}..{HARDEST_GRADE} (the supported grade range; \
             A..F and U..Z are outside it)"
        );
        let grade = match rest.chars().next() {
            Some(c) if c.is_ascii_alphabetic() => c,
            _ => return Err(err("grade", "", grade_range)),
        };
        rest = &rest[1..];
        if !(SOFTEST_GRADE..=HARDEST_GRADE).contains(&grade) {
            return Err(err("grade", &grade.to_string(), grade_range));
        }

        let structure_text = take_while(&mut rest, |c| c.is_ascii_digit());
        let structure = structure_number(structure_text);
        let Some(structure) = structure else {
            return Err(err(
                "structure",
                structure_text,
                format!("a structure number 0..{MAX_STRUCTURE} without leading zeros"),
            ));
        };

        let bond_text = take_while(&mut rest, |c| c.is_ascii_alphabetic());
        if bond_text != "V" {
            return Err(err(
                "bond",
                bond_text,
                "V (vitrified); resinoid B, rubber R, shellac E, magnesite Mg and other bonds \
                 are not in scope"
                    .into(),
            ));
        }
        if !rest.is_empty() {
            return Err(err("suffix", rest, "nothing after the bond letter V".into()));
        }

        Ok(Self { abrasive: abrasive.to_string(), mesh, grade, structure, bond: Bond::Vitrified })
    }

    /// Material class of the abrasive.
    pub(crate) fn abrasive_material(&self) -> AbrasiveMaterial {
        ABRASIVES
            .iter()
            .find(|(code, _)| *code == self.abrasive)
            .map(|(_, m)| *m)
            // A hand-built Designation may carry an unknown code; alumina is the common case.
            .unwrap_or(AbrasiveMaterial::Alumina)
    }
}

impl FromStr for Designation {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Self::parse(s)
    }
}

impl fmt::Display for Designation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let bond = match self.bond {
            Bond::Vitrified => "V",
        };
        write!(f, "{}{}{}{}{}", self.abrasive, self.mesh, self.grade, self.structure, bond)
    }
}

/// Splits off the longest prefix of `rest` whose bytes satisfy `pred` (ASCII input).
fn take_while<'a>(rest: &mut &'a str, pred: impl Fn(char) -> bool) -> &'a str {
    let end = rest.find(|c: char| !pred(c)).unwrap_or(rest.len());
    let (head, tail) = rest.split_at(end);
    *rest = tail;
    head
}

/// The structure number of a digit string, if it is 0..=MAX_STRUCTURE without leading zeros.
fn structure_number(text: &str) -> Option<u32> {
    if text.is_empty() || text.len() > 2 || (text.len() > 1 && text.starts_with('0')) {
        return None;
    }
    text.parse::<u32>().ok().filter(|s| *s <= MAX_STRUCTURE)
}

fn abrasive_codes() -> String {
    ABRASIVES.iter().map(|(code, _)| *code).collect::<Vec<_>>().join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn field_of(text: &str) -> (&'static str, String) {
        match Designation::parse(text) {
            Err(Error::Designation { field, value, .. }) => (field, value),
            other => panic!("{text:?}: expected a designation error, got {other:?}"),
        }
    }

    #[test]
    fn paper_wheels_parse_into_their_five_parts() {
        let d = Designation::parse("A46I8V").unwrap();
        assert_eq!(
            d,
            Designation { abrasive: "A".into(), mesh: 46, grade: 'I', structure: 8, bond: Bond::Vitrified }
        );
        let d = Designation::parse("A60K7V").unwrap();
        assert_eq!((d.mesh, d.grade, d.structure), (60, 'K', 7));
        let d = Designation::parse("WA120T16V").unwrap();
        assert_eq!((d.abrasive.as_str(), d.mesh, d.grade, d.structure), ("WA", 120, 'T', 16));
        assert_eq!(
            Designation::parse("GC4G0V").unwrap().abrasive_material(),
            AbrasiveMaterial::SiliconCarbide
        );
    }

    #[test]
    fn whitespace_around_and_lowercase_are_normalised() {
        let d = Designation::parse("  a46i8v\n").unwrap();
        assert_eq!(d.to_string(), "A46I8V");
    }

    #[test]
    fn non_vitrified_bond_is_an_error_not_a_default() {
        for bond in ["B", "R", "E", "BF", "MG"] {
            let (field, value) = field_of(&format!("A46I8{bond}"));
            assert_eq!((field, value.as_str()), ("bond", bond));
        }
    }

    #[test]
    fn each_malformed_designation_names_the_wrong_part() {
        let cases = [
            ("A46I8B", "bond", "B"),
            ("A46I8", "bond", ""),
            ("46I8V", "abrasive", ""),
            ("X46I8V", "abrasive", "X"),
            ("A46Z8V", "grade", "Z"),
            ("A46A8V", "grade", "A"),
            ("A46F8V", "grade", "F"),
            ("A46U8V", "grade", "U"),
            ("A46", "grade", ""),
            ("A468V", "mesh", "468"),
            ("A4600I8V", "mesh", "4600"),
            ("A47I8V", "mesh", "47"),
            ("A046I8V", "mesh", "046"),
            ("AI8V", "abrasive", "AI"),
            ("A_46I8V", "character", "_"),
            ("A46I99V", "structure", "99"),
            ("A46I17V", "structure", "17"),
            ("A46I08V", "structure", "08"),
            ("A46IV", "structure", ""),
            ("A46I8V217", "suffix", "217"),
            ("", "designation", ""),
            ("   ", "designation", ""),
            ("A46 I8V", "character", " "),
            ("A46I8V-", "character", "-"),
            ("A46Ï8V", "character", "Ï"),
        ];
        for (text, field, value) in cases {
            assert_eq!(field_of(text), (field, value.to_string()), "{text:?}");
        }
    }

    #[test]
    fn grade_error_names_the_supported_range() {
        let e = Designation::parse("A46Z8V").unwrap_err();
        let message = e.to_string();
        assert!(message.contains("G..T"), "{message}");
        assert!(message.contains("A46Z8V"), "{message}");
    }

    #[test]
    fn every_supported_combination_round_trips_through_display() {
        for (code, _) in ABRASIVES {
            for mesh in FEPA_F_MACROGRITS {
                for grade in SOFTEST_GRADE..=HARDEST_GRADE {
                    for structure in 0..=MAX_STRUCTURE {
                        let text = format!("{code}{mesh}{grade}{structure}V");
                        let d = Designation::parse(&text).unwrap();
                        assert_eq!(d.to_string(), text);
                    }
                }
            }
        }
    }

    #[test]
    fn random_strings_never_panic_and_accepted_ones_round_trip() {
        // Half the strings are spelled by the grammar (valid parts, each letter in either case,
        // whitespace around), half are random characters; one in two then gets one random
        // edit. Random characters alone spell a valid designation too rarely for the round
        // trip to be tested, hence the count of accepted strings asserted at the end.
        let alphabet: Vec<char> = "AWGCVBIKZ0123456789 aiv-.\u{e9}\u{1F600}\t".chars().collect();
        let spaces = ["", "", " ", "\t", "\n ", "\u{3000}"];
        let mut rng = ChaCha8Rng::seed_from_u64(525);
        let mut accepted = 0;
        for _ in 0..20_000 {
            let mut chars: Vec<char> = if rng.random_bool(0.5) {
                let (code, _) = ABRASIVES[rng.random_range(0..ABRASIVES.len())];
                let mesh = FEPA_F_MACROGRITS[rng.random_range(0..FEPA_F_MACROGRITS.len())];
                let grade = char::from(rng.random_range(SOFTEST_GRADE as u8..=HARDEST_GRADE as u8));
                let structure = rng.random_range(0..=MAX_STRUCTURE);
                let before = spaces[rng.random_range(0..spaces.len())];
                let after = spaces[rng.random_range(0..spaces.len())];
                format!("{before}{code}{mesh}{grade}{structure}V{after}")
                    .chars()
                    .map(|c| if rng.random_bool(0.5) { c.to_ascii_lowercase() } else { c })
                    .collect()
            } else {
                let len = rng.random_range(0..12);
                (0..len).map(|_| alphabet[rng.random_range(0..alphabet.len())]).collect()
            };
            if rng.random_bool(0.5) {
                let at = rng.random_range(0..=chars.len());
                let c = alphabet[rng.random_range(0..alphabet.len())];
                match rng.random_range(0..3) {
                    0 => chars.insert(at, c),
                    _ if at == chars.len() => {}
                    1 => chars[at] = c,
                    _ => {
                        chars.remove(at);
                    }
                }
            }
            let text: String = chars.into_iter().collect();
            if let Ok(d) = Designation::parse(&text) {
                accepted += 1;
                assert_eq!(d.to_string(), text.trim().to_ascii_uppercase(), "{text:?}");
            }
        }
        assert!(
            accepted >= 6_000,
            "only {accepted} of 20,000 strings accepted: the round trip is barely tested"
        );
    }

    #[test]
    fn random_part_combinations_are_accepted_exactly_when_every_part_is_valid() {
        let abrasives = ["A", "WA", "GC", "X", "", "AA"];
        let bonds = ["V", "B", "R", "", "VV"];
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        for _ in 0..20_000 {
            let abrasive = abrasives[rng.random_range(0..abrasives.len())];
            let mesh: u32 = rng.random_range(1..300);
            let grade = char::from(b'A' + rng.random_range(0..26u8));
            let structure: u32 = rng.random_range(0..30);
            let bond = bonds[rng.random_range(0..bonds.len())];
            let text = format!("{abrasive}{mesh}{grade}{structure}{bond}");
            let valid = ABRASIVES.iter().any(|(c, _)| *c == abrasive)
                && FEPA_F_MACROGRITS.contains(&mesh)
                && ('G'..='T').contains(&grade)
                && structure <= 16
                && bond == "V";
            assert_eq!(Designation::parse(&text).is_ok(), valid, "{text}");
        }
    }
}
